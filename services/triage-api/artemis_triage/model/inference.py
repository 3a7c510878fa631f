"""The ONNX model in memory: one onnxruntime session, created once, on one intra-op thread.

One thread because a triage request is a few dozen multiply-adds: threading costs more than it
saves (stack-notes: one intra-op thread is as fast as two), and the second core stays free for the
HTTP server.
"""

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import onnxruntime as ort

from artemis_triage.model.metadata import LEVELS, ModelMetadata


class InferenceError(RuntimeError):
    """The model ran but returned something unusable (wrong shape, NaN)."""


def open_session(model_file: Path) -> ort.InferenceSession:
    options = ort.SessionOptions()
    options.intra_op_num_threads = 1
    options.inter_op_num_threads = 1
    options.execution_mode = ort.ExecutionMode.ORT_SEQUENTIAL
    options.graph_optimization_level = ort.GraphOptimizationLevel.ORT_ENABLE_ALL
    return ort.InferenceSession(str(model_file), sess_options=options, providers=["CPUExecutionProvider"])


def _softmax(logits: npt.NDArray[Any]) -> npt.NDArray[Any]:
    shifted = np.exp(logits - logits.max(axis=1, keepdims=True))
    probabilities: npt.NDArray[np.float64] = shifted / shifted.sum(axis=1, keepdims=True)
    return probabilities


@dataclass(frozen=True)
class OnnxModel:
    session: ort.InferenceSession
    metadata: ModelMetadata
    input_name: str

    @classmethod
    def load(cls, model_file: Path, metadata: ModelMetadata) -> "OnnxModel":
        session = open_session(model_file)
        inputs = session.get_inputs()
        if len(inputs) != 1:
            raise InferenceError(f"the model has {len(inputs)} inputs; one feature matrix is expected")
        width = inputs[0].shape[-1]
        if isinstance(width, int) and width != len(metadata.feature_names):
            raise InferenceError(
                f"the model takes {width} features, model.json lists {len(metadata.feature_names)}"
            )
        return cls(session, metadata, inputs[0].name)

    def probabilities(self, matrix: npt.NDArray[Any]) -> npt.NDArray[Any]:
        """(n, 5) float64 probabilities of levels 1..5, each row summing to 1."""
        (output, *_) = self.session.run(None, {self.input_name: matrix})
        scores = np.asarray(output, dtype=np.float64)
        if scores.shape != (matrix.shape[0], len(LEVELS)) or not np.isfinite(scores).all():
            raise InferenceError(
                f"the model returned {scores.shape} scores (finite: {np.isfinite(scores).all()})"
            )
        if self.metadata.output == "logits":
            return _softmax(scores)
        normalised: npt.NDArray[np.float64] = scores / scores.sum(axis=1, keepdims=True)
        return normalised

    def levels(self, probabilities: npt.NDArray[Any]) -> npt.NDArray[Any]:
        """The model's own level per row (before the safety rules): the most probable one."""
        return np.asarray(probabilities.argmax(axis=1) + LEVELS[0], dtype=np.int64)
