"""The API answers what onnxruntime itself computes, on 100 real KTAS rows (``../shared/data/ktas``).

The direct path uses nothing of the service: training's loader (``training.ktas``), ``features``'
row encoder, a fresh onnxruntime session and ``features.decide``. The API must give the same
probabilities and, after the safety floors, the same level.
"""

from pathlib import Path
from typing import Any

import numpy as np
import onnxruntime as ort
import pytest
from fastapi.testclient import TestClient

from artemis_shared.triage import TriageRequest
from artemis_triage import features
from artemis_triage.config import DEFAULT_MODEL_DIR, TriageSettings
from artemis_triage.main import create_app
from artemis_triage.model.metadata import read_metadata
from artemis_triage.rules import esi

ROWS = 100


@pytest.fixture(scope="module")
def ktas_rows() -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    """The first 100 usable rows twice: as the loader gives them (NaN for missing), and as JSON bodies."""
    ktas = pytest.importorskip("artemis_triage.training.ktas")
    frame = ktas.load()
    # The contract refuses diastolic above systolic (a few KTAS typos); the API would answer 422.
    usable = frame[ktas.contract_rows(frame)].head(ROWS)
    return usable[list(ktas.REQUEST_COLUMNS)].to_dict("records"), ktas.request_bodies(usable)


def direct(model_dir: Path, rows: list[dict[str, Any]]) -> tuple[np.ndarray, np.ndarray]:
    metadata = read_metadata(model_dir / "model.json")
    session = ort.InferenceSession(str(model_dir / "model.onnx"), providers=["CPUExecutionProvider"])
    matrix = features.encode_rows(rows, metadata.preprocessing)
    (probabilities,) = session.run([metadata.onnx.output], {metadata.onnx.input: matrix})
    return probabilities, features.decide(probabilities, metadata.decision.model_dump())


@pytest.fixture(params=["fixture", "shipped"])
def served_dir(request: pytest.FixtureRequest, model_dir: Path) -> Path:
    if request.param == "fixture":
        return model_dir
    if not (DEFAULT_MODEL_DIR / "model.onnx").is_file():
        pytest.skip("no shipped model in services/triage-api/models yet (issue #3)")
    return DEFAULT_MODEL_DIR


def test_api_equals_direct_onnxruntime_on_real_ktas_rows(
    served_dir: Path, ktas_rows: tuple[list[dict[str, Any]], list[dict[str, Any]]]
) -> None:
    raw, bodies = ktas_rows
    assert len(raw) == len(bodies) == ROWS
    probabilities, levels = direct(served_dir, raw)
    with TestClient(create_app(TriageSettings(model_dir=served_dir))) as client:
        assert client.get("/readyz").json()["ready"]
        batch = client.post("/v1/triage/batch", json={"items": bodies}).json()["results"]
        singles = [client.post("/v1/triage", json=b).json() for b in bodies]
    assert batch == singles
    for answer, p, level, body in zip(singles, probabilities, levels, bodies, strict=True):
        served = np.array([answer["probabilities"][str(k)] for k in range(1, 6)])
        np.testing.assert_allclose(served, p / p.sum(), rtol=0, atol=1e-6)
        assert answer["acuity"] == min(int(level), esi.floor(TriageRequest(**body))[0])
