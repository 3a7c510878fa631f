"""Which model is served. Until a verified model is on disk the service says so (503), never guesses."""

from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

from artemis_shared.triage import TriageRequest, TriageResponse


class Predictor(Protocol):
    def predict(self, request: TriageRequest) -> TriageResponse: ...


@dataclass(frozen=True)
class ModelState:
    predictor: Predictor | None
    reason: str  # why there is no predictor, or what is loaded

    @property
    def ready(self) -> bool:
        return self.predictor is not None


def load_model(model_dir: Path) -> ModelState:
    model_file, metadata_file = model_dir / "model.onnx", model_dir / "model.json"
    missing = [p.name for p in (model_file, metadata_file) if not p.is_file()]
    if missing:
        return ModelState(None, f"model not loaded: {', '.join(missing)} missing in {model_dir}")
    return ModelState(None, "model not loaded: serving of ONNX models arrives with issue #4")
