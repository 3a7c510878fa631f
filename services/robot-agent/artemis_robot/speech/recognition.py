"""What a speech recogniser heard: the one result type every engine returns."""

from dataclasses import dataclass


@dataclass(frozen=True)
class Recognition:
    text: str | None  # None: no speech was heard
    confidence: float | None  # 0..1 when the engine gives one
    engine: str

    @property
    def spoke(self) -> bool:
        return bool(self.text)
