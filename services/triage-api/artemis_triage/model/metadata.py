"""``model.json``: what the served ONNX file is and how to feed it, as written by training (#3).

Only the fields serving needs are checked here; the file may carry more (training details,
figures), which ``/v1/model`` passes on in its metrics summary.
"""

import json
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, StringConstraints, ValidationError, field_validator

from artemis_triage import features

LEVELS = (1, 2, 3, 4, 5)


class MetadataError(ValueError):
    """model.json is missing, unreadable or does not describe a model this service can serve."""


class ModelMetadata(BaseModel):
    model_config = ConfigDict(extra="allow", frozen=True, protected_namespaces=())

    name: str
    version: str
    sha256: Annotated[str, StringConstraints(pattern=r"^[0-9a-f]{64}$")]  # of model.onnx
    classes: list[int]
    preprocessing: dict[str, Any]
    output: Literal["logits", "probabilities"] = "logits"
    metrics: dict[str, Any] = Field(default_factory=dict)

    @field_validator("classes")
    @classmethod
    def _five_levels(cls, classes: list[int]) -> list[int]:
        if tuple(classes) != LEVELS:
            raise ValueError(f"classes must be {list(LEVELS)} in that order, got {classes}")
        return classes

    @field_validator("preprocessing")
    @classmethod
    def _same_features_as_this_code(cls, spec: dict[str, Any]) -> dict[str, Any]:
        # The vector this service builds must be the one the model was trained on, name for name.
        try:
            built = features.feature_names(spec)
        except (KeyError, TypeError) as exc:
            raise ValueError(f"preprocessing block is incomplete: {exc!r}") from exc
        if spec.get("feature_names") != built:
            raise ValueError("preprocessing.feature_names differ from what features.py builds")
        if spec.get("version") != features.SPEC_VERSION:
            raise ValueError(
                f"preprocessing version {spec.get('version')} != features.py {features.SPEC_VERSION}"
            )
        return spec

    @property
    def feature_names(self) -> list[str]:
        names: list[str] = self.preprocessing["feature_names"]
        return names


def read_metadata(path: Path) -> ModelMetadata:
    try:
        return ModelMetadata.model_validate(json.loads(path.read_text(encoding="utf-8")))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise MetadataError(f"{path.name} is unreadable: {exc}") from exc
    except ValidationError as exc:
        problems = "; ".join(f"{'.'.join(map(str, e['loc']))}: {e['msg']}" for e in exc.errors())
        raise MetadataError(f"{path.name} is not valid model metadata: {problems}") from exc
