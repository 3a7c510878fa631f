"""The real ``artemis-triage`` process on 127.0.0.1: serves the fixture model, and with no model
stays up and answers 503 (what the hub reads as "no model yet")."""

import json
import subprocess
import sys
import urllib.error
import urllib.request
from pathlib import Path

import pytest
from helpers.processes import Processes, free_port, get_json, wait_until


def post(url: str, body: dict) -> tuple[int, dict]:
    request = urllib.request.Request(url, json.dumps(body).encode(), {"content-type": "application/json"})
    try:
        with urllib.request.urlopen(request, timeout=5) as response:
            return response.status, json.load(response)
    except urllib.error.HTTPError as error:
        return error.code, json.load(error)


@pytest.mark.e2e
def test_process_serves_a_verified_model(tmp_path: Path, model_dir: Path) -> None:
    processes, port = Processes(tmp_path), free_port()
    try:
        processes.start("triage", "artemis-triage", ["--port", str(port), "--model-dir", str(model_dir)], {})
        base = f"http://127.0.0.1:{port}"
        wait_until(lambda: get_json(base + "/readyz")["ready"], 30, "triage-api ready")
        status, answer = post(base + "/v1/triage", {"spo2_pct": 85, "age_years": 40})
        assert status == 200 and answer["acuity"] == 1 and answer["mci_category"] == "immediate"
        status, error = post(base + "/v1/triage", {"spo2_pct": 185})
        assert status == 422 and error["detail"][0]["field"] == "spo2_pct"
    finally:
        processes.stop_all()


@pytest.mark.e2e
def test_process_without_model_answers_503(tmp_path: Path) -> None:
    processes, port = Processes(tmp_path), free_port()
    try:
        processes.start("triage", "artemis-triage", ["--port", str(port), "--model-dir", str(tmp_path)], {})
        base = f"http://127.0.0.1:{port}"
        wait_until(lambda: get_json(base + "/healthz")["status"] == "ok", 30, "triage-api alive")
        status, body = post(base + "/v1/triage", {"heart_rate_bpm": 80})
        assert status == 503 and "model not loaded" in body["detail"]
    finally:
        processes.stop_all()


def test_serving_imports_no_training_stack(model_dir: Path) -> None:
    code = (
        "import sys; from pathlib import Path; from artemis_triage.main import create_app; "
        "from artemis_triage.config import TriageSettings; "
        f"app = create_app(TriageSettings(model_dir=Path({str(model_dir)!r}))); "
        "assert app.state.model.ready, app.state.model.reason; "
        "print(sorted(m for m in ('torch', 'sklearn', 'pandas', 'onnx') if m in sys.modules))"
    )
    result = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=60, check=True
    )
    assert result.stdout.strip() == "[]"
