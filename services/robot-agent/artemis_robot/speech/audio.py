"""Audio clips as the robot's microphone gives them: WAV in and out, level, and voice activity.

Voice activity is judged by energy against the clip's own noise floor, so a silent victim in a
noisy street is still "no speech", and Whisper never sees a clip without a voice in it (on pure
noise it invents polite phrases such as "Thank you.").
"""

import io
import wave
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from artemis_robot.backend.base import AudioClip

FRAME_S = 0.03


def clip_from_wav(data: bytes) -> AudioClip:
    """Decode a mono 16-bit PCM WAV; ValueError names what is wrong with it."""
    with wave.open(io.BytesIO(data), "rb") as wav:
        if wav.getsampwidth() != 2:
            raise ValueError(f"wav: sample width must be 16 bit, got {8 * wav.getsampwidth()}")
        if wav.getnchannels() != 1:
            raise ValueError(f"wav: must be mono, got {wav.getnchannels()} channels")
        frames = wav.readframes(wav.getnframes())
        return AudioClip(wav.getframerate(), np.frombuffer(frames, dtype="<i2").astype(np.int16))


def clip_to_wav(clip: AudioClip) -> bytes:
    out = io.BytesIO()
    with wave.open(out, "wb") as wav:
        wav.setnchannels(1)
        wav.setsampwidth(2)
        wav.setframerate(clip.sample_rate_hz)
        wav.writeframes(clip.samples.astype("<i2").tobytes())
    return out.getvalue()


def silence(seconds: float, sample_rate_hz: int = 16_000) -> AudioClip:
    return AudioClip(sample_rate_hz, np.zeros(round(seconds * sample_rate_hz), dtype=np.int16))


def frame_levels_db(clip: AudioClip) -> npt.NDArray[np.float64]:
    """RMS level of each 30 ms frame in dB relative to full scale (digital silence is -120 dB)."""
    size = max(1, round(FRAME_S * clip.sample_rate_hz))
    usable = len(clip.samples) // size * size
    if usable == 0:
        return np.zeros(0)
    frames = clip.samples[:usable].astype(np.float64).reshape(-1, size) / 32768.0
    rms = np.sqrt(np.mean(frames**2, axis=1))
    return np.asarray(20 * np.log10(np.maximum(rms, 1e-6)), dtype=np.float64)


@dataclass(frozen=True)
class VoiceActivity:
    voiced_s: float  # how long the level stood clearly above the noise floor
    floor_db: float
    peak_db: float

    @property
    def speech(self) -> bool:
        return self.voiced_s >= MIN_VOICED_S


MIN_VOICED_S = 0.25  # a spoken "yes" lasts about 0.3 s
ABOVE_FLOOR_DB = 12.0  # speech peaks stand this far above steady background noise
QUIETEST_VOICE_DB = -50.0  # below this a frame is not a voice within the robot's reach


def voice_activity(clip: AudioClip) -> VoiceActivity:
    levels = frame_levels_db(clip)
    if levels.size == 0:
        return VoiceActivity(0.0, -120.0, -120.0)
    floor = float(np.percentile(levels, 20))
    voiced = (levels >= floor + ABOVE_FLOOR_DB) & (levels >= QUIETEST_VOICE_DB)
    return VoiceActivity(float(voiced.sum()) * FRAME_S, floor, float(levels.max()))
