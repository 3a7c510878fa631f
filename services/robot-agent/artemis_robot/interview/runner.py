"""Drive an Interview through a robot body: speak, wait out the speech, listen, recognise, watch."""

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from artemis_robot.backend.base import CameraFrame, CameraLostError, RobotBackend
from artemis_robot.interview.dialogue import Exchange, Interview, InterviewOutcome
from artemis_robot.interview.responsiveness import arm_raised
from artemis_robot.interview.script import AnswerKind
from artemis_robot.speech.stt import SpeechRecognizer
from artemis_shared.messages import Landmark

PoseProbe = Callable[[CameraFrame], Sequence[Landmark] | None]  # BlazePose on one frame
Clock = Callable[[], float]
Sleep = Callable[[float], None]


@dataclass(frozen=True)
class Pacing:
    """How the runner meets time: real seconds on a robot, scaled ones in a fast simulation."""

    clock: Clock = time.monotonic
    sleep: Sleep = time.sleep


REAL_TIME = Pacing()  # a real robot: wait out its own speech in wall-clock seconds


def world_pacing(world_time: Clock, step: Sleep) -> Pacing:
    """A lock-step simulator: time is the world's, and waiting steps the world."""
    return Pacing(clock=world_time, sleep=step)


def scaled_pacing(time_scale: float) -> Pacing:
    """A simulator running ``time_scale`` times faster than the wall clock."""
    if time_scale <= 0:
        raise ValueError(f"time_scale must be positive, got {time_scale}")
    return Pacing(clock=lambda: time.monotonic() * time_scale, sleep=lambda s: time.sleep(s / time_scale))


def run_interview(
    backend: RobotBackend,
    recognizer: SpeechRecognizer,
    interview: Interview,
    *,
    pose_probe: PoseProbe | None = None,
    on_exchange: Callable[[Exchange], None] = lambda _e: None,
    pacing: Pacing = REAL_TIME,
    stopping: Callable[[], bool] = lambda: False,
) -> InterviewOutcome:
    """Ask until the script ends, its time budget runs out or ``stopping()`` (checked before each
    question, so a robot being shut down leaves within one exchange, not the whole budget)."""
    started = pacing.clock()
    while (prompt := interview.prompt(pacing.clock() - started)) is not None:
        if stopping():
            interview.cut_short()
            break
        command = prompt.question.kind is AnswerKind.COMMAND
        before = _look(backend, pose_probe) if command else None
        _say(backend, prompt.wording, pacing)
        context = prompt.question.text if prompt.question.context_for_engine else None
        heard = recognizer.recognise(backend.listen(prompt.question.listen_s), context=context)
        interview.hear(heard)
        on_exchange(interview.outcome.exchanges[-1])
        if command:
            interview.observe_command(arm_raised(before, _look(backend, pose_probe)))
    return interview.outcome


def _say(backend: RobotBackend, text: str, pacing: Pacing) -> None:
    """Speak and wait until the speech is over, so the microphone never records the robot itself."""
    began = pacing.clock()
    duration = backend.speak(text)
    remaining = duration - (pacing.clock() - began)
    if remaining > 0:
        pacing.sleep(remaining)


def _look(backend: RobotBackend, pose_probe: PoseProbe | None) -> Sequence[Landmark] | None:
    """What BlazePose sees; None (the camera cannot tell) when there is no frame, so a camera
    glitch leaves the command unjudged rather than ending the interview."""
    if pose_probe is None:
        return None
    try:
        return pose_probe(backend.camera())
    except CameraLostError:
        return None
