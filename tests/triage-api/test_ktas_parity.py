"""The API answers what onnxruntime itself computes, on 100 real KTAS rows (``../shared/data/ktas``).

The direct path uses nothing of the service: training's loader (``training.ktas``), ``features``'
row encoder, a fresh onnxruntime session and ``features.decide``. The API must give the same
probabilities and, after the safety floors, the same level.
"""

import math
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

INPUTS = [
    "age_years",
    "sex",
    "heart_rate_bpm",
    "resp_rate_per_min",
    "spo2_pct",
    "systolic_bp_mmhg",
    "diastolic_bp_mmhg",
    "temperature_c",
    "pain_0_10",
    "mental_status",
    "injury",
    "chief_complaint",
]
ROWS = 100


def json_body(row: dict[str, Any]) -> dict[str, Any]:
    body = {k: v for k, v in row.items() if not (v is None or (isinstance(v, float) and math.isnan(v)))}
    if "injury" in body:
        body["injury"] = bool(body["injury"])
    if "pain_0_10" in body:
        body["pain_0_10"] = int(body["pain_0_10"])
    return body


@pytest.fixture(scope="module")
def ktas_rows() -> list[dict[str, Any]]:
    ktas = pytest.importorskip("artemis_triage.training.ktas")
    rows = ktas.load()[INPUTS].to_dict("records")
    # The contract refuses diastolic above systolic (a few KTAS typos); the API would answer 422.
    usable = [r for r in rows if not r["diastolic_bp_mmhg"] > r["systolic_bp_mmhg"]]
    return usable[:ROWS]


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
    served_dir: Path, ktas_rows: list[dict[str, Any]]
) -> None:
    assert len(ktas_rows) == ROWS
    probabilities, levels = direct(served_dir, ktas_rows)
    bodies = [json_body(r) for r in ktas_rows]
    with TestClient(create_app(TriageSettings(model_dir=served_dir))) as client:
        assert client.get("/readyz").json()["ready"]
        batch = client.post("/v1/triage/batch", json={"items": bodies}).json()["results"]
        singles = [client.post("/v1/triage", json=b).json() for b in bodies]
    assert batch == singles
    for answer, p, level, body in zip(singles, probabilities, levels, bodies, strict=True):
        served = np.array([answer["probabilities"][str(k)] for k in range(1, 6)])
        np.testing.assert_allclose(served, p / p.sum(), rtol=0, atol=1e-6)
        assert answer["acuity"] == min(int(level), esi.floor(TriageRequest(**body))[0])
