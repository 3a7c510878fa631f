"""What a speech recogniser heard: the one result type every engine returns."""

from dataclasses import dataclass


@dataclass(frozen=True)
class Recognition:
    text: str | None  # None: no words were recognised
    confidence: float | None  # 0..1 when the engine gives one
    engine: str
    error: str | None = None  # a voice was heard but the engine failed on it

    @property
    def spoke(self) -> bool:
        """The person answered: words, or a voice the engine could not turn into words."""
        return bool(self.text) or self.error is not None
