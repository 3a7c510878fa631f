"""Which model is served. Until a verified model is on disk the service says so (503), never guesses.

Loading checks, in order, and stops at the first failure with a reason that ``/readyz`` and every
503 show: both files exist; ``model.json`` is valid and describes the feature vector this code
builds; the SHA-256 of ``model.onnx`` equals the one in ``model.json`` (a half-copied or swapped
file is refused); onnxruntime opens it; and on a fixed set of probe requests the batch encoder
agrees exactly with ``features.encode`` and the model returns a finite distribution.
"""

import hashlib
import logging
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from artemis_shared.triage import ModelRef, TriageRequest
from artemis_triage.model.encoding import encode_batch, encode_one
from artemis_triage.model.inference import InferenceError, OnnxModel
from artemis_triage.model.metadata import MetadataError, read_metadata

log = logging.getLogger(__name__)
MODEL_FILE, METADATA_FILE = "model.onnx", "model.json"

# Edge cases for the load-time self-check: nothing but a complaint, every field, extreme and
# zero vitals, an infant, clipping on both sides.
PROBES = (
    TriageRequest(chief_complaint="chest pain"),
    TriageRequest(age_years=0.1, heart_rate_bpm=190, resp_rate_per_min=55, temperature_c=38.5),
    TriageRequest(
        age_years=44,
        sex="male",
        heart_rate_bpm=0,
        resp_rate_per_min=0,
        spo2_pct=0,
        systolic_bp_mmhg=0,
        diastolic_bp_mmhg=0,
        temperature_c=10,
        pain_0_10=10,
        mental_status="unresponsive",
        injury=True,
    ),
    TriageRequest(
        age_years=125,
        sex="female",
        heart_rate_bpm=350,
        resp_rate_per_min=150,
        spo2_pct=100,
        systolic_bp_mmhg=300,
        diastolic_bp_mmhg=250,
        temperature_c=47,
        pain_0_10=0,
        mental_status="alert",
        injury=False,
        chief_complaint="fell off a ladder, my left ankle hurts",
    ),
    TriageRequest(sex="unknown", mental_status="verbal", ambulatory=True),
)


@dataclass(frozen=True)
class ModelState:
    model: OnnxModel | None
    reason: str  # why there is no model, or which one is loaded

    @property
    def ready(self) -> bool:
        return self.model is not None


def sha256_of(path: Path) -> str:
    digest = hashlib.sha256()
    with path.open("rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def model_ref(model: OnnxModel) -> ModelRef:
    return model.ref


def _self_check(model: OnnxModel) -> None:
    spec = model.metadata.preprocessing
    batch = encode_batch(PROBES, spec)
    one_by_one = np.vstack([encode_one(probe, spec) for probe in PROBES])
    if not np.array_equal(batch, one_by_one):
        raise InferenceError("the batch encoder disagrees with features.encode on the probe requests")
    probabilities = model.probabilities(batch)
    if not np.allclose(probabilities.sum(axis=1), 1.0, atol=1e-4) or (probabilities < 0).any():
        raise InferenceError("the model's outputs on the probe requests are not probability distributions")


def _open(model_dir: Path) -> OnnxModel:
    model_file, metadata_file = model_dir / MODEL_FILE, model_dir / METADATA_FILE
    missing = [p.name for p in (model_file, metadata_file) if not p.is_file()]
    if missing:
        raise MetadataError(f"{', '.join(missing)} missing in {model_dir}")
    metadata = read_metadata(metadata_file)
    actual = sha256_of(model_file)
    if actual != metadata.sha256:  # a half-copied, retrained or swapped file
        raise MetadataError(
            f"{MODEL_FILE} sha256 {actual} does not match {METADATA_FILE} ({metadata.sha256})"
        )
    model = OnnxModel.load(model_file, metadata)
    _self_check(model)
    return model


def load_model(model_dir: Path) -> ModelState:
    try:
        model = _open(model_dir)
    except (MetadataError, InferenceError) as exc:
        reason = f"model not loaded: {exc}"
    except Exception as exc:  # onnxruntime raises its own types for a corrupt or foreign file
        reason = f"model not loaded: onnxruntime could not use {model_dir / MODEL_FILE}: {exc}"
    else:
        reason = f"{model.metadata.name} {model.metadata.version} (sha256 {model.metadata.sha256[:12]}…)"
        log.info("serving %s", reason)
        return ModelState(model, reason)
    log.error("%s", reason)
    return ModelState(None, reason)
