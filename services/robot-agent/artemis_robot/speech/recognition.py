"""What a speech recogniser heard: the one result type every engine returns."""

from dataclasses import dataclass


@dataclass(frozen=True)
class HeardWord:
    text: str  # as the engine wrote it, with its punctuation ("10," "8/10")
    probability: float  # the engine's own 0..1 belief in this word


@dataclass(frozen=True)
class Recognition:
    text: str | None  # None: no words were recognised
    confidence: float | None  # 0..1 when the engine gives one
    engine: str
    error: str | None = None  # a voice was heard but the engine failed on it
    words: tuple[HeardWord, ...] = ()  # word by word, when the engine gives them

    @property
    def spoke(self) -> bool:
        """The person answered: words, or a voice the engine could not turn into words."""
        return bool(self.text) or self.error is not None
