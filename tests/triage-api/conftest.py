"""Fixtures for triage-api: a tiny ONNX model written from numpy weights, and apps that serve it.

The model here is a TEST FIXTURE, never shipped: a two-layer perceptron with seeded random weights
over the real feature vector (``features.py``), so every serving step (metadata checks, sha256,
onnxruntime, encoding, rules) runs for real without waiting for the trained model of issue #3.
"""

import hashlib
import json
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
import onnx
import pytest
from fastapi.testclient import TestClient
from onnx import TensorProto, helper, numpy_helper

from artemis_triage import features
from artemis_triage.config import TriageSettings
from artemis_triage.main import create_app

SYNTHETIC_ROWS = [
    {
        "age_years": 30 + 5 * i,
        "heart_rate_bpm": 60 + 7 * i,
        "resp_rate_per_min": 12 + i,
        "spo2_pct": 99 - i,
        "systolic_bp_mmhg": 100 + 6 * i,
        "diastolic_bp_mmhg": 60 + 3 * i,
        "temperature_c": 36.5 + 0.2 * i,
        "pain_0_10": i % 11,
    }
    for i in range(12)
]  # only to fit the scaling spec (means, medians); invented numbers, no patient data


def fixture_spec() -> dict[str, Any]:
    return features.fit(SYNTHETIC_ROWS)


def onnx_mlp(weights: list[tuple[np.ndarray, np.ndarray]], width: int) -> bytes:
    """Dense layers, ReLU between them, softmax at the end: features (n, width) -> probabilities (n, 5)."""
    nodes, initializers, current = [], [], "features"
    for index, (w, b) in enumerate(weights):
        initializers += [
            numpy_helper.from_array(w.astype(np.float32), f"w{index}"),
            numpy_helper.from_array(b.astype(np.float32), f"b{index}"),
        ]
        nodes += [
            helper.make_node("MatMul", [current, f"w{index}"], [f"m{index}"]),
            helper.make_node("Add", [f"m{index}", f"b{index}"], [f"a{index}"]),
        ]
        current = f"a{index}"
        if index < len(weights) - 1:
            nodes.append(helper.make_node("Relu", [current], [f"r{index}"]))
            current = f"r{index}"
    nodes.append(helper.make_node("Softmax", [current], ["probabilities"], axis=1))
    graph = helper.make_graph(
        nodes,
        "triage_fixture",
        [helper.make_tensor_value_info("features", TensorProto.FLOAT, ["n", width])],
        [helper.make_tensor_value_info("probabilities", TensorProto.FLOAT, ["n", 5])],
        initializers,
    )
    model = helper.make_model(
        graph, opset_imports=[helper.make_opsetid("", 17)], producer_name="artemis-tests"
    )
    model.ir_version = 8
    onnx.checker.check_model(model)
    return model.SerializeToString()


def random_weights(width: int, seed: int = 0) -> list[tuple[np.ndarray, np.ndarray]]:
    rng = np.random.default_rng(seed)
    return [
        (rng.normal(0, 0.5, (width, 16)), rng.normal(0, 0.1, 16)),
        (rng.normal(0, 0.5, (16, 5)), rng.normal(0, 0.1, 5)),
    ]


def constant_weights(width: int, level: int) -> list[tuple[np.ndarray, np.ndarray]]:
    """A model that ignores its input and always says ``level``: rules alone decide the changes."""
    bias = np.full(5, -4.0)
    bias[level - 1] = 4.0
    return [(np.zeros((width, 5)), bias)]


def write_model(folder: Path, onnx_bytes: bytes, spec: dict[str, Any], **overrides: Any) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "model.onnx").write_bytes(onnx_bytes)
    metadata = {
        "name": "test-fixture-mlp",
        "version": "0.0-test",
        "classes": [1, 2, 3, 4, 5],
        "onnx": {
            "file": "model.onnx",
            "sha256": hashlib.sha256(onnx_bytes).hexdigest(),
            "input": "features",
            "output": "probabilities",
            "n_features": len(spec["feature_names"]),
        },
        "preprocessing": spec,
        "decision": {"alpha": 0.5, "critical": 1.01},
        "metrics": {"test": {"accuracy": 0.5, "confusion": [[1, 2], [3, 4]]}, "note": "fixture"},
    } | overrides
    (folder / "model.json").write_text(json.dumps(metadata))
    return folder


@pytest.fixture(scope="session")
def spec() -> dict[str, Any]:
    return fixture_spec()


@pytest.fixture(scope="session")
def model_dir(tmp_path_factory: pytest.TempPathFactory, spec: dict[str, Any]) -> Path:
    width = len(spec["feature_names"])
    return write_model(tmp_path_factory.mktemp("model"), onnx_mlp(random_weights(width), width), spec)


@pytest.fixture(scope="session")
def constant_model_dir(
    tmp_path_factory: pytest.TempPathFactory, spec: dict[str, Any]
) -> Callable[[int], Path]:
    width = len(spec["feature_names"])

    def make(level: int) -> Path:
        folder = tmp_path_factory.mktemp(f"constant{level}")
        return write_model(folder, onnx_mlp(constant_weights(width, level), width), spec)

    return make


@pytest.fixture
def client(model_dir: Path) -> Iterator[TestClient]:
    with TestClient(create_app(TriageSettings(model_dir=model_dir))) as test_client:
        yield test_client


class ModelFactory:
    """The builders above, handed to tests as a fixture (test modules cannot import a conftest)."""

    onnx_mlp = staticmethod(onnx_mlp)
    random_weights = staticmethod(random_weights)
    constant_weights = staticmethod(constant_weights)
    write_model = staticmethod(write_model)


@pytest.fixture(scope="session")
def factory() -> ModelFactory:
    return ModelFactory()
