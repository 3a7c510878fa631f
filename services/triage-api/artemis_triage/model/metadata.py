"""``model.json``: what the served ONNX file is and how to feed it, as written by training (#3,
``training/export.py``).

Only the fields serving needs are checked here; the file carries more (calibration, data hashes,
training split), which stays in the file. ``/v1/model`` shows the headline of ``metrics``.
"""

import json
from pathlib import Path
from typing import Annotated, Any

from pydantic import BaseModel, ConfigDict, Field, StringConstraints, ValidationError, field_validator

from artemis_triage import features

LEVELS = (1, 2, 3, 4, 5)


class MetadataError(ValueError):
    """model.json is missing, unreadable or does not describe a model this service can serve."""


class _Lenient(BaseModel):
    model_config = ConfigDict(extra="allow", frozen=True, protected_namespaces=())


class OnnxFile(_Lenient):
    file: str = "model.onnx"
    sha256: Annotated[str, StringConstraints(pattern=r"^[0-9a-f]{64}$")]
    input: str  # name of the (n, n_features) float32 input
    output: str  # name of the (n, 5) output: calibrated probabilities of levels 1..5
    n_features: int


class DecisionThresholds(_Lenient):
    """``features.decide``'s parameters: an ordinal quantile and a level-1/2 guard."""

    alpha: Annotated[float, Field(gt=0, lt=1)]
    critical: Annotated[float, Field(gt=0)]


class ModelMetadata(_Lenient):
    name: str
    version: str
    classes: list[int]
    onnx: OnnxFile
    preprocessing: dict[str, Any]
    decision: DecisionThresholds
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
        if spec.get("version") != features.SPEC_VERSION:
            raise ValueError(f"version {spec.get('version')} is not features.py's {features.SPEC_VERSION}")
        try:
            built = features.feature_names(spec)
        except (KeyError, TypeError) as exc:
            raise ValueError(f"incomplete: {exc!r} missing") from exc
        if spec.get("feature_names") != built:
            raise ValueError("feature_names differ from the vector features.py builds")
        # The names above are built from the file's own categories, so they cannot catch a renamed
        # one: a request naming it would have been encoded as no complaint at all.
        differing = [key for key, ours in features.vocabulary().items() if spec.get(key) != ours]
        if differing:
            raise ValueError(f"{', '.join(differing)} differ from what features.py encodes")
        return spec

    @property
    def feature_names(self) -> list[str]:
        names: list[str] = self.preprocessing["feature_names"]
        return names

    @property
    def sha256(self) -> str:
        return self.onnx.sha256


def read_metadata(path: Path) -> ModelMetadata:
    try:
        return ModelMetadata.model_validate(json.loads(path.read_text(encoding="utf-8")))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise MetadataError(f"{path.name} is unreadable: {exc}") from exc
    except ValidationError as exc:
        problems = "; ".join(f"{'.'.join(map(str, e['loc']))}: {e['msg']}" for e in exc.errors())
        raise MetadataError(f"{path.name} is not valid model metadata: {problems}") from exc
