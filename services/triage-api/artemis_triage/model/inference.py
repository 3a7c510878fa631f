"""The ONNX model in memory: one onnxruntime session, created once, on one intra-op thread.

One thread because a triage request is a few thousand multiply-adds: threading costs more than
it saves (stack-notes: one intra-op thread is as fast as two), and the second core stays free for
the HTTP server. The graph already holds the calibration and outputs probabilities; the level is
chosen from them by ``features.decide`` with ``model.json``'s thresholds, the same function that
chose them in training.
"""

from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypedDict

import numpy as np
import numpy.typing as npt
import onnxruntime as ort

from artemis_shared.triage import ModelRef
from artemis_triage import features
from artemis_triage.model.metadata import LEVELS, ModelMetadata

PROBABILITY_TOLERANCE = 1e-3  # float32 rounding; TriageResponse allows the same


class InferenceError(RuntimeError):
    """The model does not fit its metadata, or returned something unusable (wrong shape, NaN)."""


def open_session(model_file: Path) -> ort.InferenceSession:
    options = ort.SessionOptions()
    options.intra_op_num_threads = 1
    options.inter_op_num_threads = 1
    options.execution_mode = ort.ExecutionMode.ORT_SEQUENTIAL
    options.graph_optimization_level = ort.GraphOptimizationLevel.ORT_ENABLE_ALL
    return ort.InferenceSession(str(model_file), sess_options=options, providers=["CPUExecutionProvider"])


def _check_signature(session: ort.InferenceSession, metadata: ModelMetadata) -> None:
    inputs = {i.name: i for i in session.get_inputs()}
    outputs = {o.name for o in session.get_outputs()}
    declared = metadata.onnx
    if set(inputs) != {declared.input} or declared.output not in outputs:
        raise InferenceError(
            f"the graph's inputs {sorted(inputs)} / outputs {sorted(outputs)} are not model.json's"
        )
    if declared.n_features != len(metadata.feature_names):
        raise InferenceError(
            f"model.json: n_features {declared.n_features} != {len(metadata.feature_names)} names"
        )
    width = inputs[declared.input].shape[-1]  # an int, or a name when the graph leaves it free
    if isinstance(width, int) and width != declared.n_features:
        raise InferenceError(f"the graph takes {width} features; model.json lists {declared.n_features}")


class ModelFields(TypedDict):
    """``ModelRef``'s fields, as every answer carries them."""

    name: str
    version: str
    sha256: str


@dataclass(frozen=True)
class OnnxModel:
    session: ort.InferenceSession
    metadata: ModelMetadata
    ref: ModelRef  # built once: every answer names the model
    fields: ModelFields  # the same, as the plain mapping the answers hold
    decision: dict[str, Any]  # features.decide's thresholds, as a plain mapping

    @classmethod
    def load(cls, model_file: Path, metadata: ModelMetadata) -> "OnnxModel":
        session = open_session(model_file)
        _check_signature(session, metadata)
        ref = ModelRef(name=metadata.name, version=metadata.version, sha256=metadata.sha256)
        fields = ModelFields(name=ref.name, version=ref.version, sha256=ref.sha256)
        return cls(session, metadata, ref, fields, metadata.decision.model_dump())

    def probabilities(self, matrix: npt.NDArray[np.float32]) -> npt.NDArray[np.float64]:
        """(n, 5) probabilities of levels 1..5, each row summing to 1."""
        (output,) = self.session.run([self.metadata.onnx.output], {self.metadata.onnx.input: matrix})
        scores = np.asarray(output, dtype=np.float64)
        if scores.shape != (matrix.shape[0], len(LEVELS)) or not np.isfinite(scores).all():
            raise InferenceError(f"the model returned scores of shape {scores.shape}, or non-finite ones")
        totals = scores.sum(axis=1, keepdims=True)
        if (scores < 0).any() or (np.abs(totals - 1.0) > PROBABILITY_TOLERANCE).any():
            raise InferenceError("the model's output rows are not probability distributions")
        normalised: npt.NDArray[np.float64] = scores / totals
        return normalised

    def levels(self, probabilities: npt.NDArray[Any]) -> npt.NDArray[np.int64]:
        """The model's own level per row, before the safety rules."""
        levels: npt.NDArray[np.int64] = features.decide(probabilities, self.decision)
        return levels
