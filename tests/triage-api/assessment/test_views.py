"""POST /v1/triage and /v1/triage/batch: answers, 422 naming field and range, 413, and metrics."""

import json
from typing import Any

import pytest
from fastapi import Response
from fastapi.testclient import TestClient

from artemis_shared.triage import MAX_BATCH_ITEMS, TriageBatchResponse, TriageResponse
from artemis_triage.assessment import views

SICK = {
    "age_years": 67,
    "sex": "male",
    "heart_rate_bpm": 128,
    "resp_rate_per_min": 26,
    "spo2_pct": 88,
    "systolic_bp_mmhg": 92,
    "diastolic_bp_mmhg": 60,
    "temperature_c": 38.4,
    "pain_0_10": 8,
    "mental_status": "verbal",
    "chief_complaint": "chest pain and short of breath",
    "injury": False,
}


def test_one_patient(client: TestClient) -> None:
    response = client.post("/v1/triage", json=SICK)
    assert response.status_code == 200
    answer = TriageResponse.model_validate(response.json())
    assert answer.acuity == 1  # SpO2 88 < 90: decision point A, whatever the model said
    assert {"esi_a_spo2_below_90", "esi_b_responds_to_voice_only", "esi_d_danger_heart_rate"} <= set(
        answer.rules_fired
    )
    assert answer.mci_category == "immediate"
    assert answer.model.name == "test-fixture-mlp"


def test_missing_vitals_are_allowed(client: TestClient) -> None:
    for body in ({"chief_complaint": "my ankle hurts"}, {"age_years": 4}, {"ambulatory": True}):
        assert client.post("/v1/triage", json=body).status_code == 200, body


@pytest.mark.parametrize(
    ("field", "value", "allowed"),
    [
        ("heart_rate_bpm", 351, "0-350 beats/min"),
        ("resp_rate_per_min", -1, "0-150 breaths/min"),
        ("spo2_pct", 100.5, "0-100 %"),
        ("systolic_bp_mmhg", 301, "0-300 mmHg"),
        ("diastolic_bp_mmhg", 251, "0-250 mmHg"),
        ("temperature_c", 9.9, "10-47 degC"),
        ("age_years", 126, "125"),
        ("pain_0_10", 11, "10"),
    ],
)
def test_impossible_value_is_422_naming_field_and_range(
    client: TestClient, field: str, value: float, allowed: str
) -> None:
    response = client.post("/v1/triage", json={field: value})
    assert response.status_code == 422
    (error,) = response.json()["detail"]
    assert error["field"] == field
    assert error["loc"] == ["body", field]
    assert allowed in error["msg"]


@pytest.mark.parametrize("body", [{}, {"heart_rate_bpm": None, "sex": None}])
def test_no_usable_field_is_422(client: TestClient, body: dict[str, Any]) -> None:
    response = client.post("/v1/triage", json=body)
    assert response.status_code == 422
    assert "no usable field" in response.json()["detail"][0]["msg"]


@pytest.mark.parametrize(
    ("raw", "field"),
    [
        (b'{"spo2_pct": NaN}', "spo2_pct"),
        (b'{"heart_rate_bpm": Infinity}', "heart_rate_bpm"),
        (b'{"heart_rate_bpm": "fast"}', "heart_rate_bpm"),
        (b'{"heart_rate_bpm": true}', "heart_rate_bpm"),  # lax pydantic: a heart rate of 1
        (b'{"age_years": true, "heart_rate_bpm": 150}', "age_years"),
        (b'{"pulse": 80}', "pulse"),  # unknown fields are errors, not silently dropped
        (b'{"mental_status": "drowsy"}', "mental_status"),
        (b'{"systolic_bp_mmhg": 80, "diastolic_bp_mmhg": 90}', "body"),
        (b"[1, 2]", "body"),
        (b"{not json", "body"),
    ],
)
def test_malformed_bodies_are_422(client: TestClient, raw: bytes, field: str) -> None:
    response = client.post("/v1/triage", content=raw, headers={"content-type": "application/json"})
    assert response.status_code == 422
    assert field in {e["field"] for e in response.json()["detail"]}


def test_batch_keeps_order_and_matches_single_answers(client: TestClient) -> None:
    items = [SICK, {"chief_complaint": "cough"}, {"age_years": 3, "resp_rate_per_min": 50}]
    response = client.post("/v1/triage/batch", json={"items": items})
    assert response.status_code == 200
    batch = TriageBatchResponse.model_validate(response.json())
    singles = [TriageResponse.model_validate(client.post("/v1/triage", json=i).json()) for i in items]
    assert batch.results == singles
    assert batch.model == singles[0].model


def test_batch_fast_path_answers_what_fastapis_own_path_answers(
    client: TestClient, monkeypatch: pytest.MonkeyPatch
) -> None:
    # Only "application/json" exactly takes the raw-bytes path; a charset parameter goes through
    # FastAPI's body parsing. Both must give the same answer.
    fast_calls: list[tuple[bytes, bool]] = []
    fast_batch = views._fast_batch

    def recorded(body: bytes, *rest: Any) -> Response | None:
        answered = fast_batch(body, *rest)
        fast_calls.append((body, answered is not None))
        return answered

    monkeypatch.setattr(views, "_fast_batch", recorded)
    raw = json.dumps({"items": [SICK, {"chief_complaint": "cough"}, {"age_years": 3}]}).encode()
    fast = client.post("/v1/triage/batch", content=raw, headers={"content-type": "application/json"})
    framework = client.post(
        "/v1/triage/batch", content=raw, headers={"content-type": "application/json; charset=utf-8"}
    )
    assert fast_calls == [(raw, True)]  # the fast path answered it
    assert fast.status_code == framework.status_code == 200
    assert fast.content == framework.content


def test_batch_refusals_are_fastapis_whichever_path(client: TestClient) -> None:
    bad = json.dumps({"items": [{"spo2_pct": 95}, {"spo2_pct": 120}, {}]}).encode()
    answers = [
        client.post("/v1/triage/batch", content=bad, headers={"content-type": content_type})
        for content_type in ("application/json", "application/json; charset=utf-8")
    ]
    assert answers[0].status_code == answers[1].status_code == 422
    assert answers[0].json() == answers[1].json()
    assert [e["field"] for e in answers[0].json()["detail"]] == ["items.1.spo2_pct", "items.2"]
    for raw in (b"", b"{not json", b'{"items": [{"spo2_pct": 95}]} trailing'):
        response = client.post("/v1/triage/batch", content=raw, headers={"content-type": "application/json"})
        assert response.status_code == 422, raw
        assert response.json()["detail"][0]["field"] == "body", raw


def test_batch_of_the_maximum_size(client: TestClient) -> None:
    response = client.post("/v1/triage/batch", json={"items": [{"spo2_pct": 95}] * MAX_BATCH_ITEMS})
    assert response.status_code == 200
    assert len(response.json()["results"]) == MAX_BATCH_ITEMS


def test_oversize_batch_is_413(client: TestClient) -> None:
    response = client.post("/v1/triage/batch", json={"items": [{"spo2_pct": 95}] * (MAX_BATCH_ITEMS + 1)})
    assert response.status_code == 413
    assert str(MAX_BATCH_ITEMS) in response.json()["detail"]


def test_oversize_body_is_413_declared_or_chunked(client: TestClient) -> None:
    huge = b'{"items": [' + b",".join([b'{"spo2_pct": 95}'] * 300_000) + b"]}"  # ~5 MB > 4 MiB
    declared = client.post("/v1/triage/batch", content=huge, headers={"content-type": "application/json"})
    assert declared.status_code == 413
    chunks = (huge[i : i + 65536] for i in range(0, len(huge), 65536))  # no Content-Length
    chunked = client.post("/v1/triage/batch", content=chunks, headers={"content-type": "application/json"})
    assert chunked.status_code == 413
    assert "request body over" in chunked.json()["detail"]


def test_batch_item_errors_name_the_item(client: TestClient) -> None:
    response = client.post("/v1/triage/batch", json={"items": [{"spo2_pct": 95}, {"spo2_pct": 120}]})
    assert response.status_code == 422
    assert response.json()["detail"][0]["field"] == "items.1.spo2_pct"
    assert client.post("/v1/triage/batch", json={"items": []}).status_code == 422


def test_a_boolean_for_a_number_in_a_batch_is_422_naming_the_item(client: TestClient) -> None:
    response = client.post(
        "/v1/triage/batch", json={"items": [{"spo2_pct": 95}, {"resp_rate_per_min": False}]}
    )
    assert response.status_code == 422
    assert [e["field"] for e in response.json()["detail"]] == ["items.1.resp_rate_per_min"]


def test_model_info(client: TestClient, spec: dict[str, Any]) -> None:
    info = client.get("/v1/model").json()
    assert info["model"]["name"] == "test-fixture-mlp" and len(info["model"]["sha256"]) == 64
    assert info["features"] == spec["feature_names"]
    assert info["classes"] == [1, 2, 3, 4, 5]
    assert info["metrics"] == {"test.accuracy": 0.5, "note": "fixture"}  # arrays stay in the file
    assert "esi_a_spo2_below_90" in info["rules"] and "start_walking" in info["rules"]


def test_health_readiness_and_docs(client: TestClient) -> None:
    assert client.get("/healthz").json() == {"status": "ok"}
    assert client.get("/readyz").json()["ready"] is True
    assert client.get("/docs").status_code == 200
    paths = client.get("/openapi.json").json()["paths"]
    assert {"/v1/triage", "/v1/triage/batch", "/v1/model", "/healthz", "/readyz", "/metrics"} <= set(paths)


def test_metrics_count_requests_levels_and_rules(client: TestClient) -> None:
    client.post("/v1/triage", json={"spo2_pct": 85})
    client.post("/v1/triage", json={"spo2_pct": 120})
    client.post("/v1/triage/batch", json={"items": [{"spo2_pct": 85}, {"spo2_pct": 85}]})
    text = client.get("/metrics").text
    assert 'artemis_triage_http_requests_total{method="POST",route="/v1/triage",status="200"} 1.0' in text
    assert 'artemis_triage_http_requests_total{method="POST",route="/v1/triage",status="422"} 1.0' in text
    assert 'artemis_triage_predictions_total{level="1"} 3.0' in text
    assert 'artemis_triage_rules_fired_total{rule="esi_a_spo2_below_90"} 3.0' in text
    assert 'artemis_triage_http_request_duration_seconds_bucket{le="0.005",route="/v1/triage"}' in text
    assert "artemis_triage_model_ready 1.0" in text


def test_unknown_paths_share_one_metrics_label(client: TestClient) -> None:
    for path in ("/a", "/b", "/c"):
        assert client.get(path).status_code == 404
    text = client.get("/metrics").text
    assert 'route="unmatched",status="404"} 3.0' in text
