"""Fixtures for the robot at the victim's side (issue #7): the real recogniser, a talking backend.

``TalkingBackend`` stands in for the robot body the way the simulator does: what the robot says
reaches a victim, whose spoken reply (espeak-ng audio, generated here) is what the microphone
returns. The robot's real recogniser must turn that audio back into words.
"""

from collections.abc import Callable, Iterator
from dataclasses import dataclass, field

import numpy as np
import pytest

from artemis_robot.backend.base import (
    AudioClip,
    CameraFrame,
    ControllerSilentError,
    ImuReading,
    RangeReading,
    VelocityCommand,
)
from artemis_robot.interview.runner import Pacing
from artemis_robot.speech.recognition import Recognition
from artemis_robot.speech.stt import SpeechRecognizer, SttSettings, VoiceGate, WhisperRecognizer
from artemis_shared.messages import Landmark
from artemis_sim.voice import SpokenAudio, VictimVoice, question_topic, speak

Reply = Callable[[str], SpokenAudio | None]


def scripted_replies(texts: list[str | None], voice: str = "en-gb+f3") -> Reply:
    """Replies in order, one per robot utterance; None is silence."""
    queue = list(texts)

    def reply(_question: str) -> SpokenAudio | None:
        text = queue.pop(0) if queue else None
        return None if text is None else speak(text, voice)

    return reply


def victim_replies(voice: VictimVoice) -> Reply:
    return voice.reply


def _landmarks(wrist_y: float) -> list[Landmark]:
    points = [Landmark(x=0.5, y=0.5, z=0.0, visibility=0.9) for _ in range(33)]
    for index, (x, y) in {11: (0.45, 0.3), 12: (0.55, 0.3), 23: (0.46, 0.6), 24: (0.54, 0.6)}.items():
        points[index] = Landmark(x=x, y=y, z=0.0, visibility=0.9)
    points[15] = Landmark(x=0.4, y=wrist_y, z=0.0, visibility=0.9)
    points[16] = Landmark(x=0.6, y=0.55, z=0.0, visibility=0.9)
    return points


ARM_DOWN = _landmarks(0.55)
ARM_UP = _landmarks(0.1)


@dataclass
class TalkingBackend:
    reply: Reply
    robot_id: str = "r1"
    noise_rms: float = 0.0  # background noise added to every microphone clip (int16 units)
    obeys: bool = True  # whether the victim's arm goes up on "raise your arm"
    said: list[str] = field(default_factory=list)
    arm_up: bool = False
    _queue: list[SpokenAudio] = field(default_factory=list)
    _rng: np.random.Generator = field(default_factory=lambda: np.random.default_rng(7))

    def speak(self, text: str) -> float:
        self.said.append(text)
        self.arm_up = self.obeys and question_topic(text) == "arm"
        answer = self.reply(text)
        if answer is not None:
            self._queue.append(answer)
        return 0.3 + len(text.split()) / 2.5

    def listen(self, seconds: float) -> AudioClip:
        rate = self._queue[0].sample_rate_hz if self._queue else 16_000
        audio = np.zeros(round(seconds * rate), dtype=np.float64)
        if self._queue:
            spoken = self._queue.pop(0).samples[: audio.size]
            audio[: spoken.size] += spoken
        if self.noise_rms:
            audio += self._rng.normal(0.0, self.noise_rms, audio.size)
        return AudioClip(rate, np.clip(audio, -32768, 32767).astype(np.int16))

    def camera(self) -> CameraFrame:
        return CameraFrame(t=0.0, rgb=np.zeros((4, 4, 3), dtype=np.uint8), horizontal_fov_rad=1.2)

    def range(self) -> RangeReading:
        return RangeReading(t=0.0, range_m=1.0, max_range_m=4.0)

    def imu(self) -> ImuReading:
        return ImuReading(t=0.0, gyro_rad_s=(0.0, 0.0, 0.0), accel_m_s2=(0.0, 0.0, 9.81))

    def controller_silence(self) -> ControllerSilentError | None:
        return None

    def command(self, cmd: VelocityCommand) -> None:
        pass

    def close(self) -> None:
        pass

    def pose_probe(self, _frame: CameraFrame) -> list[Landmark]:
        """What BlazePose would see: the victim's arm up or down."""
        return ARM_UP if self.arm_up else ARM_DOWN


class CountingEngine:
    """The real engine, counting the clips that reach it (the voice gate must spare it silence)."""

    def __init__(self, engine: SpeechRecognizer) -> None:
        self.engine, self.calls, self.name = engine, 0, engine.name
        self.contexts: list[str | None] = []

    def recognise(self, clip: AudioClip, context: str | None = None) -> Recognition:
        self.calls += 1
        self.contexts.append(context)
        return self.engine.recognise(clip, context)


class GatedWhisper(VoiceGate):
    def __init__(self, engine: CountingEngine) -> None:
        super().__init__(engine)
        self.counter = engine

    @property
    def engine_calls(self) -> int:
        return self.counter.calls


class FakeClock:
    """Interview time without waiting: sleeping advances the clock."""

    def __init__(self) -> None:
        self.now = 0.0

    def clock(self) -> float:
        return self.now

    def sleep(self, seconds: float) -> None:
        self.now += seconds


@pytest.fixture(scope="session")
def whisper_engine() -> Iterator[WhisperRecognizer]:
    """Whisper base from the registry packages, loaded once for the session (about 1-3 s)."""
    yield WhisperRecognizer(SttSettings())


@pytest.fixture
def whisper(whisper_engine: WhisperRecognizer) -> GatedWhisper:
    """The real engine behind the real voice gate (as make_recognizer builds it), counting calls."""
    return GatedWhisper(CountingEngine(whisper_engine))


@pytest.fixture
def pacing() -> Pacing:
    fake = FakeClock()
    return Pacing(clock=fake.clock, sleep=fake.sleep)


@pytest.fixture
def talking_backend() -> type[TalkingBackend]:
    """The class, so a test builds one with its own victim (importing from conftest is not possible)."""
    return TalkingBackend


@pytest.fixture
def replies() -> Callable[..., Reply]:
    return scripted_replies
