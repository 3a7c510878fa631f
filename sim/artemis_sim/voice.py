"""Simulated victims talk back: the question a victim hears becomes spoken audio, or silence.

The world passes the robot's words (``World.on_speech``); ``answer_text`` decides what this victim
says from its scene record, and ``VictimVoice`` speaks it with espeak-ng in a voice of its own
(never the robot's), as the audio the robot's microphone then records. The robot must recognise
that audio with its own speech recogniser: no text is handed over.

What victims say:
- unresponsive victims say nothing, to anything;
- "can you hear me" -> "Yes, I can hear you. Please help me.";
- "what happened / where does it hurt" -> "It is <the record's complaint>, please help me." (or the
  complaint itself when it is already a sentence: "My leg is broken, please help me.")
  (shorthand spelled out: "abd pain" -> "abdominal pain"); "I am hurt." when the record has none;
- "how bad is the pain" -> "Eight out of ten." Records carry no pain score, so the simulator derives one
  from the record's acuity (1 -> 9 ... 5 -> 2): a simulator assumption, not data;
- "how old" -> the record's age; "you said N years old, is that right?" -> yes if N is that age, else
  "No. I am <age> years old.";
- "raise your arm" -> "Okay." and the arm goes up in the world (``World.set_arm_raised``);
- "can you walk" -> yes or no from the scene's ``walks``.

Asked the same thing again at once (the robot did not understand), a victim says the same words more
slowly, as people do (``REPEAT_SLOWER_WPM``): the same audio again would only be misheard the same
way, and the robot's re-asking would be tested against a person who cannot be understood twice.
The pace is a simulator assumption, not data.
"""

import hashlib
import io
import re
import shutil
import subprocess
import wave
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from artemis_shared.complaints import normalise
from artemis_sim.scene import SceneVictim

if TYPE_CHECKING:
    from artemis_sim.world import MicAudio, World

ROBOT_VOICE = "en-us"
# espeak-ng voices with variants that sound unlike the robot's plain en-us voice. The Scottish and
# RP variants are left out: Whisper base understands almost nothing of them (bench/bench_speech.py
# still measures them), and a simulated victim nobody could understand tests nothing.
VICTIM_VOICES: tuple[str, ...] = (
    "en-gb+f3", "en-us+m3", "en-029+m4", "en-us+f2", "en-gb-x-gbclan+m2", "en-us+m7",
)  # fmt: skip
PAIN_BY_ACUITY = {1: 9, 2: 8, 3: 6, 4: 4, 5: 2}
REPEAT_SLOWER_WPM = 25  # each time a question comes again at once, the answer is this much slower
SLOWEST_WPM = 100
_WORDS = ("zero", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten")


class VoiceError(RuntimeError):
    pass


@dataclass(frozen=True)
class SpokenAudio:
    sample_rate_hz: int
    samples: npt.NDArray[np.int16]  # mono


_QUESTION_RULES: tuple[tuple[str, str], ...] = (
    ("age_check", r"you said .*years old"),
    ("arm", r"raise your arm|move your arm|lift your arm|try again"),
    ("walk", r"can you walk|able to walk|stand up"),
    ("pain", r"how bad|pain.*(0|zero).*10|scale"),
    ("age", r"how old|your age"),
    ("complaint", r"what happened|where does it hurt|what hurts"),
    ("hear", r"hear me|hello|answer if you can"),
)


def question_topic(question: str) -> str | None:
    """What the robot asked about, from its words (the victim only hears the words)."""
    said = question.lower()
    return next((topic for topic, pattern in _QUESTION_RULES if re.search(pattern, said)), None)


def answer_text(victim: SceneVictim, question: str) -> str | None:
    """What this victim says in reply, or None for silence."""
    if not victim.responsive:
        return None
    record = victim.record
    topic = question_topic(question)
    if topic == "hear":
        return "Yes, I can hear you. Please help me."
    if topic == "complaint":
        complaint = normalise(record.complaint) if record and record.complaint else ""
        return _complaint_sentence(complaint) if complaint else "I am hurt."
    if topic == "pain":
        pain = PAIN_BY_ACUITY[record.acuity] if record else 5
        return f"{_WORDS[pain].capitalize()} out of ten."
    if topic == "age":
        return (
            f"I am {round(record.age_years)} years old." if record and record.age_years else "I don't know."
        )
    if topic == "age_check":
        return age_check_reply(question, record.age_years if record else None)
    if topic == "arm":
        return "Okay."
    if topic == "walk":
        return "Yes, I can walk." if victim.walks else "No, I can't walk."
    return "I don't understand."


def age_check_reply(question: str, age_years: float | None) -> str:
    """ "You said 8 years old. Is that right?": yes if that is this victim's age, else a correction."""
    asked = re.search(r"\d+", question)
    if age_years is None:
        return "I don't know."
    if asked is not None and int(asked.group()) == round(age_years):
        return "Yes, that is right."
    return f"No. I am {round(age_years)} years old."


def _complaint_sentence(complaint: str) -> str:
    """A whole sentence, not a bare "chest pain": Whisper hears two words alone far worse."""
    if re.match(r"(my|i|i m|im|it|there|someone|something) ", complaint):
        return f"{complaint.capitalize()}, please help me."  # already a sentence: "my leg is broken"
    return f"It is {complaint}, please help me."


def voice_for(victim_id: str) -> str:
    """A stable voice per victim, chosen by a hash so it never depends on scene order."""
    digest = hashlib.sha256(victim_id.encode()).digest()
    return VICTIM_VOICES[digest[0] % len(VICTIM_VOICES)]


def speak(text: str, voice: str, words_per_minute: int = 150) -> SpokenAudio:
    """espeak-ng into 22.05 kHz mono samples; an empty result is an error, never silence."""
    command = shutil.which("espeak-ng")
    if command is None:
        raise VoiceError("espeak-ng is not installed (apt-get install espeak-ng)")
    args = [command, "-v", voice, "-s", str(words_per_minute), "--stdout", text]
    done = subprocess.run(args, capture_output=True, timeout=30, check=False)
    if done.returncode != 0 or len(done.stdout) <= 44:
        raise VoiceError(f"espeak-ng gave no audio for {text!r} ({voice}): {done.stderr.decode()[:200]}")
    return _parse_wav(done.stdout)


def _parse_wav(data: bytes) -> SpokenAudio:
    with wave.open(io.BytesIO(data), "rb") as wav:
        samples = np.frombuffer(wav.readframes(wav.getnframes()), dtype="<i2").astype(np.int16)
        return SpokenAudio(wav.getframerate(), samples)


class VictimVoice:
    """One victim's voice: a reply to a question as audio, or None for silence."""

    def __init__(self, victim: SceneVictim, words_per_minute: int = 150, lead_in_s: float = 0.4) -> None:
        self.victim = victim
        self.voice = voice_for(victim.victim_id)
        self._wpm = words_per_minute
        self._lead_in_s = lead_in_s  # people pause before they answer; the robot must wait for it
        self._last_topic: str | None = None
        self._repeats = 0  # how often in a row the last question came again

    def reply(self, question: str) -> SpokenAudio | None:
        topic = question_topic(question)
        self._repeats = self._repeats + 1 if topic == self._last_topic else 0
        self._last_topic = topic
        text = answer_text(self.victim, question)
        if text is None:
            return None
        spoken = speak(text, self.voice, max(SLOWEST_WPM, self._wpm - REPEAT_SLOWER_WPM * self._repeats))
        pause = np.zeros(round(self._lead_in_s * spoken.sample_rate_hz), dtype=np.int16)
        return SpokenAudio(spoken.sample_rate_hz, np.concatenate([pause, spoken.samples]))


class VictimResponder:
    """``World.speech_responder``: the victim in front of the robot hears it and answers."""

    def __init__(self) -> None:
        self._voices: dict[str, VictimVoice] = {}

    def __call__(self, world: "World", robot_id: str, text: str) -> "MicAudio | None":
        from artemis_sim.world import MicAudio

        victim = world.victim_in_front(robot_id)
        if victim is None:
            return None
        if victim.responsive:  # the arm goes up on the command and back down on anything else
            world.set_arm_raised(victim.victim_id, question_topic(text) == "arm")
        voice = self._voices.setdefault(victim.victim_id, VictimVoice(victim))
        reply = voice.reply(text)
        return None if reply is None else MicAudio(reply.sample_rate_hz, reply.samples)
