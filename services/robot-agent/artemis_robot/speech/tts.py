"""Text to speech with espeak-ng, the offline synthesiser the robot speaks with.

We call the ``espeak-ng`` command rather than pyttsx3: the command writes the same WAV for the
same text every time, while pyttsx3's queue sometimes writes nothing (stack-notes). Every result
is checked, so an empty file is an error here and never a silent robot.
"""

import shutil
import subprocess
from dataclasses import dataclass

from artemis_robot.backend.base import AudioClip
from artemis_robot.speech.audio import clip_from_wav

ROBOT_VOICE = "en-us"  # the victims in the simulator speak with other voices (artemis_sim.voice)


class SpeechSynthesisError(RuntimeError):
    pass


@dataclass(frozen=True)
class Voice:
    name: str = ROBOT_VOICE  # an espeak-ng voice, optionally with a variant: "en-gb+f3"
    words_per_minute: int = 150
    amplitude: int = 100  # espeak-ng's 0-200 scale

    def __post_init__(self) -> None:
        if not 80 <= self.words_per_minute <= 450:
            raise ValueError(f"words_per_minute must be 80-450, got {self.words_per_minute}")
        if not 0 <= self.amplitude <= 200:
            raise ValueError(f"amplitude must be 0-200, got {self.amplitude}")


def espeak_command() -> str:
    found = shutil.which("espeak-ng")
    if found is None:
        raise SpeechSynthesisError("espeak-ng is not installed (apt-get install espeak-ng)")
    return found


def synthesize(text: str, voice: Voice = Voice()) -> AudioClip:
    """Speak text into a clip (22.05 kHz mono, espeak-ng's native format)."""
    if not text.strip():
        raise ValueError("text: nothing to say")
    args = [espeak_command(), "-v", voice.name, "-s", str(voice.words_per_minute)]
    args += ["-a", str(voice.amplitude), "--stdout", text]
    done = subprocess.run(args, capture_output=True, timeout=30, check=False)
    if done.returncode != 0:
        raise SpeechSynthesisError(f"espeak-ng failed ({done.returncode}): {done.stderr.decode()[:300]}")
    clip = clip_from_wav(done.stdout)
    if len(clip.samples) == 0:
        raise SpeechSynthesisError(f"espeak-ng wrote no audio for {text!r} with voice {voice.name!r}")
    return clip
