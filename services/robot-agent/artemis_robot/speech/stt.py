"""Speech to text through SpeechRecognition, with an engine chosen in settings.

``faster-whisper`` (the default) runs Whisper base offline from the registry-packaged model; it
is the only engine that understands espeak-like voices well (stack-notes: about 77% word accuracy,
PocketSphinx about 6.5%). ``sphinx`` is offline too but nearly useless here; ``google`` sends the
audio to a web service and is refused unless ``allow_online`` is set, because the incident site
has no internet and the victim's words are health data.

Every engine sits behind a voice gate: a clip with no voice in it is "no response" without asking
the engine, which would otherwise hallucinate words into silence.
"""

import logging
import math
import os
import threading
from pathlib import Path
from typing import Any, Literal, Protocol

import speech_recognition as sr
from pydantic import Field
from pydantic_settings import BaseSettings, SettingsConfigDict

from artemis_robot.backend.base import AudioClip
from artemis_robot.speech.audio import voice_activity
from artemis_robot.speech.echo import without_echo
from artemis_robot.speech.models import SPLIT_MODELS, model_dir
from artemis_robot.speech.recognition import HeardWord, Recognition

log = logging.getLogger(__name__)

Engine = Literal["faster-whisper", "sphinx", "google"]
ONLINE_ENGINES: frozenset[str] = frozenset({"google"})
# Whisper's own rule for "this segment is not speech" (openai/whisper transcribe.py defaults).
NO_SPEECH_PROB = 0.6
LOW_LOGPROB = -1.0


class SttSettings(BaseSettings):
    """ARTEMIS_ROBOT_STT_ENGINE, _MODEL, _LANGUAGE, _BEAM_SIZE, _ALLOW_ONLINE, _CPU_THREADS."""

    model_config = SettingsConfigDict(env_prefix="ARTEMIS_ROBOT_STT_", env_file=".env", extra="ignore")

    engine: Engine = "faster-whisper"
    model: str = Field(default="whisper-base", description="a packaged model name or a local model folder")
    language: str = "en"
    beam_size: int = Field(default=1, ge=1, le=10)
    allow_online: bool = Field(default=False, description="permit engines that send audio off the robot")
    cpu_threads: int = Field(default=2, ge=1, le=64)


class SpeechRecognizer(Protocol):
    name: str

    def recognise(self, clip: AudioClip, context: str | None = None) -> Recognition:
        """What was said in ``clip``; ``context`` is what was said just before it (the question)."""
        ...


class OnlineEngineRefusedError(ValueError):
    pass


def audio_data(clip: AudioClip) -> Any:
    """The clip as SpeechRecognition's AudioData (16-bit mono PCM)."""
    return sr.AudioData(clip.samples.astype("<i2").tobytes(), clip.sample_rate_hz, 2)


class WhisperRecognizer:
    """faster-whisper through SpeechRecognition's Whisper front end, the model loaded once."""

    def __init__(self, settings: SttSettings) -> None:
        from faster_whisper import WhisperModel
        from speech_recognition.recognizers.whisper_local.base import WhisperCompatibleRecognizer
        from speech_recognition.recognizers.whisper_local.faster_whisper import TranscribableAdapter

        os.environ.setdefault("HF_HUB_OFFLINE", "1")  # a model name must never turn into a download
        folder = resolve_model_folder(settings.model)
        model = WhisperModel(str(folder), device="cpu", compute_type="int8", cpu_threads=settings.cpu_threads)
        self._whisper = WhisperCompatibleRecognizer(TranscribableAdapter(model))
        # Word timestamps bring each word's probability, which the interview needs to tell a
        # number Whisper heard from one it guessed (interview.answers.without_unsure_numbers).
        self._options = {
            "language": settings.language,
            "beam_size": settings.beam_size,
            "word_timestamps": True,
        }
        self._lock = threading.Lock()  # one CTranslate2 model, one transcription at a time
        self.name = f"faster-whisper:{folder.name}"

    def recognise(self, clip: AudioClip, context: str | None = None) -> Recognition:
        # The question goes in as Whisper's prompt, the text its decoder takes as what came before,
        # so words that answer it become likelier (which questions get it: script.py). Only what
        # the robot really said, never a vocabulary, which Whisper would copy.
        prompt = {"initial_prompt": context} if context else {}
        with self._lock:
            result = self._whisper.recognize(
                audio_data(clip), show_dict=True, condition_on_previous_text=False, **self._options, **prompt
            )
        spoken = [s for s in result["segments"] if not _is_non_speech(s)]
        words = tuple(
            HeardWord(w.word.strip(), round(w.probability, 3)) for s in spoken for w in s.words or ()
        )
        kept = without_echo(words, context) if context else words
        text = " ".join(w.text for w in kept).strip()
        if not text:  # nothing, or only the question written back: no answer was understood
            return Recognition(None, None, self.name)
        mean_logprob = sum(s.avg_logprob for s in spoken) / len(spoken)
        return Recognition(text, round(math.exp(mean_logprob), 3), self.name, words=kept)


def _is_non_speech(segment: Any) -> bool:
    return bool(segment.no_speech_prob > NO_SPEECH_PROB and segment.avg_logprob < LOW_LOGPROB)


def resolve_model_folder(model: str) -> Path:
    if model in SPLIT_MODELS:
        return model_dir(SPLIT_MODELS[model])
    folder = Path(model)
    if not (folder / "model.bin").is_file():
        known = ", ".join(sorted(SPLIT_MODELS))
        raise ValueError(
            f"model: {model!r} is neither a packaged model ({known}) nor a folder with model.bin"
        )
    return folder


class SpeechRecognitionEngine:
    """A SpeechRecognition ``recognize_*`` engine that returns text only (sphinx, google)."""

    def __init__(self, engine: Engine, language: str) -> None:
        self._recognizer = sr.Recognizer()
        self._engine = engine
        self._language = "en-US" if language == "en" else language
        self.name: str = engine

    def recognise(self, clip: AudioClip, context: str | None = None) -> Recognition:
        method = getattr(self._recognizer, f"recognize_{self._engine}")
        try:
            text = method(audio_data(clip), language=self._language)
        except sr.UnknownValueError:
            return Recognition(None, None, self.name)
        return Recognition(str(text).strip() or None, None, self.name)


class VoiceGate:
    """No voice in the clip, no engine call: silence and steady noise are "no response"."""

    def __init__(self, inner: SpeechRecognizer) -> None:
        self._inner = inner
        self.name = inner.name

    def recognise(self, clip: AudioClip, context: str | None = None) -> Recognition:
        if not voice_activity(clip).speech:
            return Recognition(None, None, self.name)
        try:
            return self._inner.recognise(clip, context)
        except Exception as exc:  # a voice was there: never let a broken engine pass for silence
            log.exception("speech engine %s failed", self.name)
            return Recognition(None, None, self.name, error=f"{type(exc).__name__}: {exc}"[:300])


def make_recognizer(settings: SttSettings) -> SpeechRecognizer:
    if settings.engine in ONLINE_ENGINES and not settings.allow_online:
        raise OnlineEngineRefusedError(
            f"engine: {settings.engine!r} sends audio off the robot; set allow_online to choose it"
        )
    if settings.engine == "faster-whisper":
        return VoiceGate(WhisperRecognizer(settings))
    if settings.engine == "sphinx":
        _require("pocketsphinx", "pip install pocketsphinx")
    return VoiceGate(SpeechRecognitionEngine(settings.engine, settings.language))


def _require(module: str, hint: str) -> None:
    import importlib.util

    if importlib.util.find_spec(module) is None:
        raise ValueError(f"engine: needs the {module} package ({hint})")
