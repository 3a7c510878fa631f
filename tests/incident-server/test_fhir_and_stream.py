"""EMS interop (FHIR R4 validated with fhir.resources R4B) and the websocket change stream."""

import queue
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import pytest
from fastapi.testclient import TestClient
from fhir.resources.R4B.bundle import Bundle
from helpers.hub import ADMIN, EMS, RESPONDER, bearer, detection, report
from helpers.hub_app import hub_client
from starlette.websockets import WebSocketDisconnect

from artemis_shared.messages import Measurement, RobotMessage, VitalsReading


@pytest.fixture
def client(tmp_path: Path) -> Iterator[TestClient]:
    with _hub(tmp_path / "hub.db") as test_client:
        yield test_client


@contextmanager
def _hub(database: Path) -> Iterator[TestClient]:
    with hub_client(f"sqlite:///{database}") as test_client:
        yield test_client


def ingest(client: TestClient, *messages: RobotMessage) -> None:
    body = "[" + ",".join(m.model_dump_json() for m in messages) + "]"
    response = client.post(
        "/api/v1/ingest", content=body, headers=bearer(ADMIN) | {"content-type": "application/json"}
    )
    assert response.status_code == 200, response.text


def _victim_with_vitals(client: TestClient) -> None:
    reading = VitalsReading(
        incident_id="inc",
        robot_id="r1",
        encounter_id="r1-a",
        seq=2,
        sensor="radar",
        heart_rate_bpm=Measurement(value=128, quality=0.8),
        resp_rate_per_min=Measurement(value=31),
        spo2_pct=Measurement(absent_reason="error"),
        systolic_bp_mmhg=Measurement(value=85),
        diastolic_bp_mmhg=Measurement(value=50),
        temperature_c=Measurement(value=35.2),
    )
    ingest(client, detection("r1", "a", 1, 4, 7), reading, report("r1", "a", 3, 4, 7, age_years=70))
    client.post(
        "/api/v1/victims/1/override",
        headers=bearer(RESPONDER),
        json={"acuity": 1, "mci_category": "immediate", "reason": "RR over 30"},
    )


def _resources(bundle: dict[str, Any]) -> dict[str, list[dict[str, Any]]]:
    by_type: dict[str, list[dict[str, Any]]] = {}
    for entry in bundle["entry"]:
        by_type.setdefault(entry["resource"]["resourceType"], []).append(entry["resource"])
    return by_type


def test_victim_bundle_is_valid_fhir_r4_with_loinc_vitals_and_nemsis_colour(client: TestClient) -> None:
    _victim_with_vitals(client)
    bundle = client.get("/api/v1/victims/1/fhir", headers=bearer(EMS)).json()
    Bundle.model_validate(bundle)  # raises on any invalid resource
    resources = _resources(bundle)
    vitals = {
        r["code"]["coding"][0]["code"]: r
        for r in resources["Observation"]
        if r.get("category", [{}])[0].get("coding", [{}])[0].get("code") == "vital-signs"
    }
    assert vitals["8867-4"]["valueQuantity"] == {
        "value": 128,
        "unit": "/min",
        "system": "http://unitsofmeasure.org",
        "code": "/min",
    }
    assert vitals["59408-5"]["dataAbsentReason"]["coding"][0]["code"] == "error"
    assert {c["code"]["coding"][0]["code"] for c in vitals["85354-9"]["component"]} == {"8480-6", "8462-4"}
    (flag,) = resources["Flag"]
    assert flag["code"]["coding"][0] == {
        "system": "urn:nemsis:v3.5:eScene.08",
        "code": "2708001",
        "display": "Red - Immediate",
    }
    assert resources["Patient"][0]["id"] == "victim-1" and resources["Location"]


def test_a_victim_found_dead_is_flagged_black_not_by_its_triage_colour(client: TestClient) -> None:
    _victim_with_vitals(client)  # triaged red (immediate) by a responder
    ingest(client, detection("r1", "b", 4, 20, 20))  # victim 2: never triaged
    for victim_id in (1, 2):
        marked = client.post(
            f"/api/v1/victims/{victim_id}/state", json={"state": "deceased"}, headers=bearer(RESPONDER)
        )
        assert marked.status_code == 200, marked.text
    bundle = client.get("/api/v1/incidents/inc/fhir", headers=bearer(EMS)).json()
    Bundle.model_validate(bundle)
    flags = {f["subject"]["reference"]: f["code"]["coding"] for f in _resources(bundle)["Flag"]}
    black = [{"system": "urn:nemsis:v3.5:eScene.08", "code": "2708009", "display": "Black - Deceased"}]
    assert flags == {"Patient/victim-1": black, "Patient/victim-2": black}  # as the casualty count has it


def _interview(bundle: dict[str, Any], victim_id: int) -> dict[str, dict[str, Any]]:
    by_code = {}
    for r in _resources(bundle)["Observation"]:
        coding = r["code"]["coding"][0]
        if (
            coding["system"] == "urn:artemis:interview"
            and r["subject"]["reference"] == f"Patient/victim-{victim_id}"
        ):
            by_code[coding["code"]] = r
    return by_code


def test_the_bundle_carries_what_the_interview_learned_or_why_it_did_not(client: TestClient) -> None:
    talked = report(
        "r1", "a", 1, 4, 7, complaint="my chest hurts", mental_status="alert", interview="completed"
    )
    stopped = report("r1", "b", 2, 20, 20, complaint="my arm", interview="cut_short")
    ingest(client, talked, stopped, report("r1", "c", 3, 30, 2))  # the third: a robot without the field
    bundle = client.get("/api/v1/incidents/inc/fhir", headers=bearer(EMS)).json()
    Bundle.model_validate(bundle)
    first = _interview(bundle, 1)
    assert first["chief-complaint"]["valueCodeableConcept"]["text"] == "my chest hurts"
    assert first["avpu"]["valueCodeableConcept"]["coding"][0]["code"] == "alert"
    assert first["avpu"]["note"] == [{"text": "interview: completed"}]
    second = _interview(bundle, 2)
    assert second["avpu"]["dataAbsentReason"]["coding"][0]["code"] == "not-performed"  # never judged
    assert "valueCodeableConcept" not in second["avpu"]
    assert _interview(bundle, 3) == {}  # nothing was learned, nothing is claimed


def test_incident_bundle_holds_every_victim_and_validates(client: TestClient) -> None:
    _victim_with_vitals(client)
    ingest(client, detection("r1", "b", 4, 20, 20))
    bundle = client.get("/api/v1/incidents/inc/fhir", headers=bearer(EMS)).json()
    Bundle.model_validate(bundle)
    assert len(_resources(bundle)["Patient"]) == 2


def _receive_until(ws: Any, predicate: Any, limit: int = 50) -> dict[str, Any]:
    for _ in range(limit):
        message: dict[str, Any] = ws.receive_json()
        if predicate(message):
            return message
    raise AssertionError("the expected event never came")


def test_the_stream_pushes_changes_and_resumes_without_missing_any(client: TestClient) -> None:
    with client.websocket_connect(f"/api/v1/stream?token={RESPONDER}") as ws:
        hello = ws.receive_json()
        assert hello["kind"] == "hello"
        ingest(client, detection("r1", "a", 1, 3, 3))
        first = _receive_until(ws, lambda m: m.get("kind") == "victim")
        assert first["payload"]["x_m"] == 3 and first["seq"] > hello["last_seq"]
    ingest(client, detection("r1", "b", 2, 9, 9))  # happens while the tablet is disconnected
    client.post("/api/v1/victims/1/state", json={"state": "reached"}, headers=bearer(RESPONDER))
    with client.websocket_connect(f"/api/v1/stream?after={first['seq']}&token={RESPONDER}") as ws:
        ws.receive_json()  # hello
        missed = [ws.receive_json(), ws.receive_json()]
    assert [m["seq"] for m in missed] == sorted(m["seq"] for m in missed)
    assert [(m["payload"]["id"], m["payload"]["state"]) for m in missed] == [
        (2, "unassessed"),
        (1, "reached"),
    ]


def test_a_tablet_resuming_past_the_hubs_last_seq_follows_from_now(client: TestClient) -> None:
    ingest(client, detection("r1", "a", 1, 3, 3))
    # the tablet had seen seq 1000 of this hub before its database was replaced
    with client.websocket_connect(f"/api/v1/stream?after=1000&token={RESPONDER}") as ws:
        hello = ws.receive_json()
        received: queue.Queue[dict[str, Any]] = queue.Queue()
        threading.Thread(target=lambda: received.put(ws.receive_json()), daemon=True).start()
        ingest(client, detection("r1", "b", 2, 30, 30))  # a new victim, live
        event = received.get(timeout=5)  # without a bound, a test that fails would hang here
    assert event["kind"] == "victim" and event["seq"] > hello["last_seq"]


def test_the_greeting_names_the_event_log_so_a_tablet_can_tell_a_replaced_database(tmp_path: Path) -> None:
    # A database replaced by a longer one: the tablet's seq is in range, only the log's name differs.
    logs = []
    for name in ("hub.db", "replacement.db"):
        with _hub(tmp_path / name) as client:
            assert _greeting(client)["log_id"] is None  # no event yet: nothing to name
            ingest(client, detection("r1", "a", 1, 3, 3))
            named = _greeting(client)["log_id"]
            ingest(client, detection("r1", "b", 2, 9, 9))
            assert isinstance(named, str) and _greeting(client)["log_id"] == named  # the same log, longer
            logs.append(named)
    assert logs[0] != logs[1]


def _greeting(client: TestClient) -> dict[str, Any]:
    with client.websocket_connect(f"/api/v1/stream?token={RESPONDER}") as ws:
        hello: dict[str, Any] = ws.receive_json()
    assert hello["kind"] == "hello"
    return hello


def test_the_stream_refuses_a_missing_or_robot_token(client: TestClient) -> None:
    for query in ("", "?token=robot-r1-token-0123456789"):
        with pytest.raises(WebSocketDisconnect), client.websocket_connect(f"/api/v1/stream{query}") as ws:
            ws.receive_json()
