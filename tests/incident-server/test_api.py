"""The hub's REST API on both databases: roles, responder actions, history, audit, FHIR, route."""

import json
from collections.abc import Iterator
from contextlib import contextmanager
from datetime import UTC, datetime, timedelta
from typing import Any

import pytest
from fastapi.testclient import TestClient
from helpers.hub import ADMIN, EMS, JPEG, POSE, RESPONDER, ROBOT, TOKENS, bearer, detection, report, vitals
from helpers.hub_app import hub_client
from sqlalchemy import select

from artemis_hub.event.models import AuditEntry
from artemis_hub.victim.models import Merge
from artemis_shared.messages import RobotMessage, RobotStatus, Snapshot
from artemis_shared.timeutil import utc_now


@contextmanager
def _hub(database_url: str, tokens: str = TOKENS) -> Iterator[TestClient]:
    with hub_client(database_url, tokens=tokens) as test_client:
        yield test_client


@pytest.fixture
def client(database_url: str) -> Iterator[TestClient]:
    with _hub(database_url) as test_client:
        yield test_client


def ingest(client: TestClient, *messages: RobotMessage, token: str = ADMIN) -> Any:
    body = "[" + ",".join(m.model_dump_json() for m in messages) + "]"
    response = client.post(
        "/api/v1/ingest", content=body, headers=bearer(token) | {"content-type": "application/json"}
    )
    assert response.status_code == 200, response.text
    return response.json()


def seed(client: TestClient) -> list[dict[str, Any]]:
    ingest(
        client,
        detection("r1", "a", 1, 5, 5, snapshot=Snapshot(jpeg=JPEG)),
        vitals("r1", "a", 2, heart_rate_bpm=130),
        report("r1", "a", 3, 5, 5, complaint="chest pain", age_years=60),
        detection("r1", "b", 4, 30, 30),
        report("r1", "b", 5, 30, 30),
        detection("r1", "c", 6, 15, 2),
        token=ROBOT,
    )
    victims: list[dict[str, Any]] = client.get("/api/v1/victims", headers=bearer(RESPONDER)).json()["items"]
    return victims


PATIENT_ROUTES = [
    "/api/v1/victims",
    "/api/v1/victims/1",
    "/api/v1/victims/1/fhir",
    "/api/v1/robots",
    "/api/v1/incidents/inc/fhir",
    "/api/v1/events",
    "/api/v1/detections/1/snapshot.jpg",
]


@pytest.mark.parametrize("path", PATIENT_ROUTES)
def test_no_patient_data_without_a_token_of_a_reading_role(client: TestClient, path: str) -> None:
    assert client.get(path).status_code == 401
    assert client.get(path, headers=bearer("not-a-configured-token-123")).status_code == 401
    assert client.get(path, headers=bearer(ROBOT)).status_code == 403


def test_roles_limit_what_each_token_may_do(client: TestClient) -> None:
    seed(client)
    override = {"acuity": 1, "mci_category": "immediate", "reason": "agonal breathing on arrival"}
    assert client.post("/api/v1/victims/1/override", json=override, headers=bearer(EMS)).status_code == 403
    assert client.post("/api/v1/victims/1/override", json=override, headers=bearer(ROBOT)).status_code == 403
    assert client.post("/api/v1/ingest", content="[]", headers=bearer(RESPONDER)).status_code == 403
    site = {"width_m": 40, "height_m": 40, "obstacles": []}
    assert client.put("/api/v1/incidents/inc/site", json=site, headers=bearer(RESPONDER)).status_code == 403
    assert client.put("/api/v1/incidents/inc/site", json=site, headers=bearer(ADMIN)).status_code == 200
    assert client.get("/api/v1/victims/1", headers=bearer(EMS)).status_code == 200


def test_a_robot_token_may_not_speak_for_another_robot(client: TestClient) -> None:
    body = "[" + detection("r2", "a", 1, 1, 1).model_dump_json() + "]"
    response = client.post(
        "/api/v1/ingest", content=body, headers=bearer(ROBOT) | {"content-type": "application/json"}
    )
    assert response.status_code == 403


def test_a_report_whose_bundled_part_shares_its_seq_is_refused_not_acked(client: TestClient) -> None:
    sighting = json.loads(detection("r1", "a", 7, 5, 5).model_dump_json())
    message = json.loads(report("r1", "a", 8, 5, 5, age_years=40).model_dump_json())
    message |= {"seq": 7, "message_id": "r1:7", "detection": sighting}  # stored in place of the report
    response = client.post("/api/v1/ingest", json=[message], headers=bearer(ROBOT))
    assert response.status_code == 422 and "detection.seq" in response.text
    assert client.get("/api/v1/victims", headers=bearer(RESPONDER)).json()["items"] == []


def test_a_time_out_of_range_once_in_utc_is_refused_naming_the_field(client: TestClient) -> None:
    message = json.loads(detection("r1", "a", 1, 3, 3).model_dump_json())
    message["created_at"] = "0001-01-01T00:00:00+01:00"  # before datetime.min in UTC
    response = client.post("/api/v1/ingest", json=[message], headers=bearer(ADMIN))
    assert response.status_code == 422 and "created_at" in response.text


def test_a_report_ingested_over_http_asks_triage_at_once_as_over_zenoh(
    client: TestClient, monkeypatch: pytest.MonkeyPatch
) -> None:
    asked: list[list[str]] = []
    hook = client.app.state.after_store  # type: ignore[attr-defined]

    def spy(fresh: list[RobotMessage]) -> None:
        asked.append([m.kind for m in fresh])
        hook(fresh)

    monkeypatch.setattr(client.app.state, "after_store", spy)  # type: ignore[attr-defined]
    ingest(client, report("r1", "a", 1, 5, 5, age_years=40), token=ROBOT)
    ingest(client, report("r1", "a", 1, 5, 5, age_years=40), token=ROBOT)  # sent again: nothing new
    assert asked == [["report"]]  # the hook that tells tablets and pokes triage, once: HTTP waited 5 s


def test_a_batch_over_the_ingest_limit_is_413_not_the_batch_echoed_back(client: TestClient) -> None:
    body = (
        "[" + ",".join(detection("r1", f"e{seq}", seq, 3, 3).model_dump_json() for seq in range(1001)) + "]"
    )
    response = client.post(
        "/api/v1/ingest", content=body, headers=bearer(ROBOT) | {"content-type": "application/json"}
    )
    assert response.status_code == 413  # as the API documents; FastAPI's 422 quoted all 1001 messages
    assert response.json() == {"detail": "a request holds at most 1000 messages"}
    assert client.get("/api/v1/victims", headers=bearer(RESPONDER)).json()["items"] == []


def test_a_refusal_names_the_field_and_does_not_echo_the_request(client: TestClient) -> None:
    seed(client)
    note = "x" * 501
    response = client.post(
        "/api/v1/victims/2/state", json={"state": "reached", "note": note}, headers=bearer(RESPONDER)
    )
    assert response.status_code == 422
    (error,) = response.json()["detail"]
    assert (error["field"], error["loc"], error["type"]) == ("note", ["body", "note"], "string_too_long")
    assert note not in response.text


def test_the_newest_report_is_found_by_time_not_by_the_text_of_its_time(client: TestClient) -> None:
    # "12:00:00Z" sorts after "12:00:00.500000Z" as text: the older report's answers were shown
    whole_second = datetime(2026, 12, 22, 12, 0, 0, tzinfo=UTC)
    older = report("r1", "a", 1, 5, 5, pain_0_10=3, created_at=whole_second)
    newer = report("r2", "a", 1, 5.5, 5, pain_0_10=7, created_at=whole_second + timedelta(milliseconds=500))
    ingest(client, older)
    ingest(client, newer)
    (victim,) = client.get("/api/v1/victims", headers=bearer(RESPONDER)).json()["items"]
    assert client.get(f"/api/v1/victims/{victim['id']}", headers=bearer(RESPONDER)).json()["pain_0_10"] == 7


def test_victims_are_listed_most_urgent_first_then_by_time(client: TestClient) -> None:
    first, second, third = seed(client)
    assert [v["id"] for v in (first, second, third)] == [1, 2, 3]  # nobody triaged yet: time found
    headers = bearer(RESPONDER)
    client.post(
        "/api/v1/victims/3/override",
        json={"acuity": 1, "mci_category": "immediate", "reason": "no pulse"},
        headers=headers,
    )
    client.post(
        "/api/v1/victims/2/override",
        json={"acuity": 3, "mci_category": "delayed", "reason": "stable"},
        headers=headers,
    )
    listed = client.get("/api/v1/victims", headers=headers).json()
    assert [v["id"] for v in listed["items"]] == [3, 2, 1] and listed["total"] == 3
    page = client.get("/api/v1/victims?limit=1&offset=1", headers=headers).json()
    assert [v["id"] for v in page["items"]] == [2]


def test_an_override_needs_a_reason_and_lands_in_the_history(client: TestClient) -> None:
    seed(client)
    headers = bearer(RESPONDER)
    refused = client.post(
        "/api/v1/victims/1/override", json={"acuity": 2, "mci_category": "immediate"}, headers=headers
    )
    assert refused.status_code == 422 and "reason" in refused.text
    done = client.post(
        "/api/v1/victims/1/override",
        json={"acuity": 2, "mci_category": "immediate", "reason": "pale, sweating"},
        headers=headers,
    )
    assert done.status_code == 200
    detail = done.json()
    assert (detail["acuity"], detail["acuity_source"], detail["state"]) == (2, "responder", "triaged")
    (row,) = detail["assessments"]
    assert (row["source"], row["actor"], row["reason"]) == ("responder-override", "medic-1", "pale, sweating")
    confirm = client.post("/api/v1/victims/1/confirm", json={}, headers=headers).json()
    assert [a["source"] for a in confirm["assessments"]] == ["responder-override", "responder-confirm"]


def test_a_confirmation_of_a_level_no_longer_the_victims_is_refused(client: TestClient) -> None:
    """A new triage just before the tap must not be recorded as confirmed by someone who never saw it."""
    seed(client)
    headers = bearer(RESPONDER)
    client.post(
        "/api/v1/victims/1/override",
        json={"acuity": 2, "mci_category": "immediate", "reason": "pale"},
        headers=headers,
    )
    stale = client.post("/api/v1/victims/1/confirm", json={"acuity": 3}, headers=headers)
    assert stale.status_code == 409 and "ESI 2" in stale.text
    assert (
        len(client.get("/api/v1/victims/1", headers=headers).json()["assessments"]) == 1
    )  # nothing recorded
    seen = client.post("/api/v1/victims/1/confirm", json={"acuity": 2}, headers=headers)
    assert seen.status_code == 200 and seen.json()["assessments"][-1]["source"] == "responder-confirm"


def test_responder_states_and_filters(client: TestClient) -> None:
    seed(client)
    headers = bearer(RESPONDER)
    assert (
        client.post("/api/v1/victims/2/state", json={"state": "reached"}, headers=headers).status_code == 200
    )
    assert (
        client.post("/api/v1/victims/2/state", json={"state": "triaged"}, headers=headers).status_code == 422
    )  # not a responder's mark: a malformed request, whatever the victim's state
    reached = client.get("/api/v1/victims?state=reached", headers=headers).json()["items"]
    assert [v["id"] for v in reached] == [2]


def test_a_place_where_a_responder_found_no_one_leaves_the_route_and_takes_no_new_find(
    client: TestClient,
) -> None:
    seed(client)  # victim 1 at (5, 5), 2 at (30, 30), 3 at (15, 2)
    headers = bearer(RESPONDER)
    response = client.post("/api/v1/victims/1/state", json={"state": "not_found"}, headers=headers)
    assert response.status_code == 200 and response.json()["state"] == "not_found"
    route = client.get("/api/v1/incidents/inc/route?from=0,0", headers=headers).json()
    assert 1 not in [s["victim_id"] for s in route["stops"]]
    # Another robot finds someone at that very place: a new victim, not folded into the empty place.
    ingest(client, detection("r2", "later", 1, 5.3, 5.1))
    victims = client.get("/api/v1/victims", headers=headers).json()["items"]
    assert len(victims) == 4 and {v["id"]: v["state"] for v in victims}[1] == "not_found"
    (later,) = [v for v in victims if v["robots"] == ["r2"]]
    assert later["state"] in ("unassessed", "awaiting_triage") and later["merged_into_id"] is None
    # EMS get no patient for a place where no one was; the victim's own record says so.
    bundle = client.get("/api/v1/incidents/inc/fhir", headers=bearer(EMS)).json()
    patients = [e["resource"]["id"] for e in bundle["entry"] if e["resource"]["resourceType"] == "Patient"]
    assert "victim-1" not in patients and len(patients) == 3
    (patient,) = [
        e["resource"]
        for e in client.get("/api/v1/victims/1/fhir", headers=bearer(EMS)).json()["entry"]
        if e["resource"]["resourceType"] == "Patient"
    ]
    assert patient["active"] is False and patient["deceasedBoolean"] is False


def test_someone_found_where_a_victim_was_taken_away_is_someone_new(client: TestClient) -> None:
    """Merged into the transported victim, the new find would vanish from the board and the route."""
    seed(client)  # victim 1 at (5, 5)
    headers = bearer(RESPONDER)
    response = client.post("/api/v1/victims/1/state", json={"state": "transported"}, headers=headers)
    assert response.status_code == 200 and response.json()["state"] == "transported"
    ingest(client, detection("r2", "later", 1, 5.3, 5.1))
    (later,) = [
        v for v in client.get("/api/v1/victims", headers=headers).json()["items"] if v["robots"] == ["r2"]
    ]
    assert later["id"] != 1 and later["merged_into_id"] is None


def test_a_responder_mark_can_be_undone_and_the_victim_waits_again(client: TestClient) -> None:
    seed(client)
    headers = bearer(RESPONDER)
    assert client.post("/api/v1/victims/2/reopen", headers=headers).status_code == 409  # nothing marked
    client.post(
        "/api/v1/victims/2/override",
        json={"acuity": 2, "mci_category": "immediate", "reason": "pale, fast pulse"},
        headers=headers,
    )
    client.post("/api/v1/victims/2/state", json={"state": "not_found"}, headers=headers)
    assert client.post("/api/v1/victims/2/reopen", headers=bearer(EMS)).status_code == 403
    response = client.post("/api/v1/victims/2/reopen", headers=headers)
    assert response.status_code == 200 and response.json()["state"] == "triaged"
    route = client.get("/api/v1/incidents/inc/route?from=0,0", headers=headers).json()
    assert route["stops"][0]["victim_id"] == 2  # back on the route, first as the most urgent
    client.post("/api/v1/victims/3/state", json={"state": "deceased"}, headers=headers)
    reopened = client.post("/api/v1/victims/3/reopen", headers=headers).json()
    assert reopened["state"] == "unassessed" and reopened["acuity"] is None  # never triaged


def test_every_responder_mark_and_undo_is_kept_with_who_when_and_the_note(client: TestClient) -> None:
    seed(client)
    headers = bearer(RESPONDER)
    waiting = client.post("/api/v1/victims/2/state", json={"state": "reached"}, headers=headers).json()[
        "state_changes"
    ][0]["from_state"]
    assert waiting in ("unassessed", "awaiting_triage")  # whatever triage left it in
    marked = client.post(
        "/api/v1/victims/2/state", json={"state": "deceased", "note": "  no pulse, 14:02  "}, headers=headers
    )
    assert marked.status_code == 200
    undone = client.post("/api/v1/victims/2/reopen", json={"note": "pulse after all"}, headers=headers)
    log = [(c["from_state"], c["to_state"], c["actor"], c["note"]) for c in undone.json()["state_changes"]]
    assert log == [
        (waiting, "reached", "medic-1", None),
        ("reached", "deceased", "medic-1", "no pulse, 14:02"),  # trimmed
        ("deceased", "unassessed", "medic-1", "pulse after all"),
    ]


def test_a_refused_mark_names_the_field_and_leaves_no_trace(client: TestClient) -> None:
    seed(client)
    headers = bearer(RESPONDER)
    too_long = client.post(
        "/api/v1/victims/2/state", json={"state": "reached", "note": "x" * 501}, headers=headers
    )
    assert too_long.status_code == 422 and "note" in too_long.text
    by_triage = client.post(
        "/api/v1/victims/2/state", json={"state": "triaged", "note": "?"}, headers=headers
    )
    assert by_triage.status_code == 422 and "set by triage" in by_triage.text
    assert by_triage.json()["detail"][0]["loc"] == ["body", "state"]
    detail = client.get("/api/v1/victims/2", headers=headers).json()
    assert detail["state_changes"] == [] and detail["state"] != "reached"


def test_detail_shows_what_the_robot_learned(client: TestClient) -> None:
    seed(client)
    detail = client.get("/api/v1/victims/1", headers=bearer(RESPONDER)).json()
    assert detail["complaint"] == "chest pain" and detail["age_years"] == 60
    assert [v["heart_rate_bpm"] for v in detail["vitals"]] == [130]
    snapshot = client.get(detail["snapshot_url"], headers=bearer(RESPONDER))
    assert snapshot.headers["content-type"] == "image/jpeg" and snapshot.content == JPEG


def _merge_ids(client: TestClient) -> list[int]:
    with client.app.state.session_factory() as session:  # type: ignore[attr-defined]
        return list(session.scalars(select(Merge.id).order_by(Merge.id)))


def test_a_responder_merges_a_person_reported_twice_and_can_undo_it(client: TestClient) -> None:
    seed(client)
    headers = bearer(RESPONDER)
    merged = client.post(
        "/api/v1/victims/1/merge",
        json={"other_victim_id": 3, "reason": "same person, moved"},
        headers=headers,
    )
    assert merged.status_code == 200
    assert {o["encounter_id"] for o in merged.json()["observations"]} == {"r1-a", "r1-c"}
    assert client.get("/api/v1/victims", headers=headers).json()["total"] == 2
    assert client.get("/api/v1/victims/3", headers=headers).json()["merged_into_id"] == 1
    (merge_id,) = _merge_ids(client)
    split = client.post(
        "/api/v1/victims/1/split",
        json={"merge_id": merge_id, "reason": "two people after all"},
        headers=headers,
    )
    assert split.status_code == 200
    assert client.get("/api/v1/victims", headers=headers).json()["total"] == 3
    again = client.post(
        "/api/v1/victims/1/split", json={"merge_id": merge_id, "reason": "twice"}, headers=headers
    )
    assert again.status_code == 409


def test_an_automatic_merge_undone_by_a_responder_is_not_redone(client: TestClient) -> None:
    seed(client)
    headers = bearer(RESPONDER)
    ingest(client, detection("r2", "x", 1, 5.5, 5.2))  # r2 sees victim 1: merged automatically
    assert client.get("/api/v1/victims", headers=headers).json()["total"] == 3
    detail = client.get("/api/v1/victims/1", headers=headers).json()
    assert {o["robot_id"] for o in detail["observations"]} == {"r1", "r2"}
    (merge_id,) = _merge_ids(client)
    client.post(
        "/api/v1/victims/1/split", json={"merge_id": merge_id, "reason": "two people"}, headers=headers
    )
    assert client.get("/api/v1/victims", headers=headers).json()["total"] == 4
    ingest(client, vitals("r2", "x", 2, heart_rate_bpm=80), report("r2", "x", 3, 5.5, 5.2))
    assert client.get("/api/v1/victims", headers=headers).json()["total"] == 4


def test_a_victims_position_carries_the_robots_own_uncertainty_combined_over_robots(
    client: TestClient,
) -> None:
    headers = bearer(RESPONDER)
    ingest(client, detection("r1", "a", 1, 5.0, 5.0))
    summary = client.get("/api/v1/victims/1", headers=headers).json()
    assert summary["location_uncertainty_m"] is None  # a sighting's position: no guess given
    ingest(client, report("r1", "a", 2, 5.0, 5.0, location_uncertainty_m=1.2))
    assert client.get("/api/v1/victims/1", headers=headers).json()["location_uncertainty_m"] == 1.2
    ingest(client, report("r2", "b", 1, 5.5, 5.2, location_uncertainty_m=1.6))  # merged: the mean of two
    listed = client.get("/api/v1/victims", headers=headers).json()["items"]
    assert [v["location_uncertainty_m"] for v in listed] == [1.0]  # sqrt(1.2**2 + 1.6**2) / 2


def test_reads_and_writes_are_audited(client: TestClient) -> None:
    seed(client)
    client.get("/api/v1/victims/1", headers=bearer(EMS))
    client.get("/api/v1/victims/2")
    with client.app.state.session_factory() as session:  # type: ignore[attr-defined]
        entries = session.scalars(select(AuditEntry).order_by(AuditEntry.id)).all()
    seen = [(e.actor, e.action, e.victim_id) for e in entries]
    assert ("county-ems", "read", 1) in seen
    assert ("anonymous", "denied", 2) in seen
    assert ("r1", "write", None) in seen


@pytest.mark.parametrize("victim_id", ["²", "9" * 11, "9" * 5000])  # not ASCII, beyond 32 bits, beyond int()
def test_a_victim_id_no_victim_can_have_is_refused_and_audited_without_one(
    client: TestClient, victim_id: str
) -> None:
    assert client.get(f"/api/v1/victims/{victim_id}", headers=bearer(RESPONDER)).status_code == 422
    with client.app.state.session_factory() as session:  # type: ignore[attr-defined]
        entry = session.scalars(select(AuditEntry).order_by(AuditEntry.id.desc()).limit(1)).one()
    assert (entry.actor, entry.status_code, entry.victim_id) == ("medic-1", 422, None)


def test_a_track_since_a_time_without_its_offset_is_refused_naming_it(client: TestClient) -> None:
    ingest(
        client, RobotStatus(incident_id="inc", robot_id="r1", seq=1, pose=POSE, battery_pct=50, mode="idle")
    )
    track = "/api/v1/robots/r1/track"
    naive = client.get(track, params={"since": "2024-01-01T00:00:00"}, headers=bearer(RESPONDER))
    assert naive.status_code == 422 and "since" in naive.text  # a naive time names no instant
    aware = client.get(track, params={"since": "2024-01-01T00:00:00+02:00"}, headers=bearer(RESPONDER))
    assert aware.status_code == 200


@pytest.mark.parametrize("robot_clock_off_s", [-3600.0, 3600.0])
def test_a_robot_is_seen_when_the_hub_hears_it_whatever_its_own_clock(
    client: TestClient, robot_clock_off_s: float
) -> None:
    """A Go1 keeps no time while off: by its clock it looked silent for an hour, or fresh after it died."""
    then = utc_now() + timedelta(seconds=robot_clock_off_s)
    ingest(
        client,
        RobotStatus(
            incident_id="inc", robot_id="r1", seq=1, pose=POSE, battery_pct=50, mode="idle", created_at=then
        ),
    )
    (robot,) = client.get("/api/v1/robots", headers=bearer(RESPONDER)).json()
    assert 0 <= robot["status_age_s"] < 60


def test_an_empty_batch_is_answered_whatever_the_senders_name(database_url: str) -> None:
    tokens = f"{TOKENS},admin:Incident Command:command-post-token-0123456789"
    with _hub(database_url, tokens) as hub:  # a name that is no robot id, so no ack may name it
        sent = hub.post("/api/v1/ingest", json=[], headers=bearer("command-post-token-0123456789"))
        assert sent.status_code == 204
        assert hub.post("/api/v1/ingest", json=[], headers=bearer(ROBOT)).status_code == 204


def test_route_visits_the_most_urgent_first(client: TestClient) -> None:
    seed(client)
    headers = bearer(RESPONDER)
    client.post(
        "/api/v1/victims/2/override",
        json={"acuity": 1, "mci_category": "immediate", "reason": "bleeding"},
        headers=headers,
    )
    route = client.get("/api/v1/incidents/inc/route?from=0,0", headers=headers).json()
    assert [s["victim_id"] for s in route["stops"]] == [2, 3, 1] or [
        s["victim_id"] for s in route["stops"]
    ] == [2, 1, 3]
    assert route["stops"][0]["victim_id"] == 2 and route["method"] == "exact"
    assert client.get("/api/v1/incidents/inc/route?from=nowhere", headers=headers).status_code == 422


def test_detail_lists_merges_so_a_tablet_can_undo_them(client: TestClient) -> None:
    seed(client)
    headers = bearer(RESPONDER)
    client.post(
        "/api/v1/victims/1/merge", json={"other_victim_id": 3, "reason": "same person"}, headers=headers
    )
    (merge,) = client.get("/api/v1/victims/1", headers=headers).json()["merges"]
    assert (merge["survivor_id"], merge["absorbed_id"], merge["actor"], merge["undone_at"]) == (
        1,
        3,
        "medic-1",
        None,
    )


def test_sightings_far_apart_in_time_are_not_merged(client: TestClient) -> None:
    seed(client)
    long_ago = detection("r2", "old", 1, 5.2, 5.1).model_copy(
        update={"created_at": datetime.now(UTC) - timedelta(hours=2)}
    )
    ingest(client, long_ago)
    assert client.get("/api/v1/victims", headers=bearer(RESPONDER)).json()["total"] == 4


def test_the_hub_names_its_incident_and_streams_site_changes(client: TestClient) -> None:
    assert client.get("/api/v1/incident", headers=bearer(EMS)).json()["id"] == "inc"
    site = {
        "width_m": 40,
        "height_m": 30,
        "obstacles": [{"x_min_m": 1, "y_min_m": 1, "x_max_m": 2, "y_max_m": 3}],
    }
    client.put("/api/v1/incidents/inc/site", json=site, headers=bearer(ADMIN))
    events = client.get("/api/v1/events", headers=bearer(EMS)).json()
    assert [e["payload"]["height_m"] for e in events if e["kind"] == "site"] == [30]


def _split_off(client: TestClient, victim_id: int, field: str, value: str) -> None:
    """Split off the observation of the victim whose ``field`` is ``value``: another person."""
    headers = bearer(RESPONDER)
    observations = client.get(f"/api/v1/victims/{victim_id}", headers=headers).json()["observations"]
    observation = next(o for o in observations if o[field] == value)
    client.post(
        f"/api/v1/victims/{victim_id}/split",
        json={"observation_id": observation["id"], "reason": "two people"},
        headers=headers,
    )


def test_splitting_off_a_merged_report_closes_its_merge(client: TestClient) -> None:
    seed(client)
    headers = bearer(RESPONDER)
    client.post(
        "/api/v1/victims/1/merge", json={"other_victim_id": 3, "reason": "same person"}, headers=headers
    )
    _split_off(client, 1, "encounter_id", "r1-c")
    merges = client.get("/api/v1/victims/1", headers=headers).json()["merges"]
    assert all(m["undone_at"] is not None for m in merges)  # nothing left for an "undo" to move back


def test_a_report_split_off_a_reached_victim_is_someone_still_waiting(client: TestClient) -> None:
    seed(client)
    headers = bearer(RESPONDER)
    ingest(client, detection("r2", "x", 1, 5.5, 5.2))  # r2 sees victim 1: merged automatically
    _mark(client, 1, 2, "reached")
    _split_off(client, 1, "robot_id", "r2")
    (twin,) = [
        v for v in client.get("/api/v1/victims", headers=headers).json()["items"] if v["robots"] == ["r2"]
    ]
    assert twin["state"] in ("unassessed", "awaiting_triage") and twin["acuity"] is None
    route = client.get("/api/v1/incidents/inc/route?from=0,0", headers=headers).json()
    assert twin["id"] in [s["victim_id"] for s in route["stops"]]
    assert client.get("/api/v1/victims/1", headers=headers).json()["state"] == "reached"


def _mark(client: TestClient, victim_id: int, acuity: int, state: str) -> None:
    headers = bearer(RESPONDER)
    body = {"acuity": acuity, "mci_category": "immediate" if acuity <= 2 else "delayed", "reason": "seen"}
    assert client.post(f"/api/v1/victims/{victim_id}/override", json=body, headers=headers).status_code == 200
    marked = client.post(f"/api/v1/victims/{victim_id}/state", json={"state": state}, headers=headers)
    assert marked.status_code == 200


def test_a_merge_carries_a_responders_judgement_and_its_undo_takes_it_back(client: TestClient) -> None:
    seed(client)  # victim 1 has vitals but no acuity (triage-api is down); 3 has nothing
    headers = bearer(RESPONDER)
    _mark(client, 3, 1, "reached")  # the medic is with the person robot r1's report "c" is of
    merged = client.post(
        "/api/v1/victims/1/merge", json={"other_victim_id": 3, "reason": "same person"}, headers=headers
    ).json()
    assert (merged["acuity"], merged["acuity_source"], merged["state"]) == (1, "responder", "reached")
    assert merged["assessments"][-1]["source"] == "merge-carried"
    assert merged["state_changes"][-1]["note"] == "carried over from #3 (merged in)"
    route = client.get("/api/v1/incidents/inc/route?from=0,0", headers=headers).json()
    assert 1 not in [s["victim_id"] for s in route["stops"]]  # nobody is sent to a person reached
    (merge_id,) = _merge_ids(client)
    split = client.post(
        "/api/v1/victims/1/split", json={"merge_id": merge_id, "reason": "two people"}, headers=headers
    ).json()
    assert split["acuity"] is None and split["state"] in ("unassessed", "awaiting_triage")
    assert split["state_changes"][-1]["note"] == "merge with #3 undone"
    other = client.get("/api/v1/victims/3", headers=headers).json()
    assert (other["acuity"], other["state"], other["merged_into_id"]) == (1, "reached", None)


def test_of_two_responders_judgements_the_more_urgent_acuity_and_the_later_mark_stand(
    client: TestClient,
) -> None:
    seed(client)
    headers = bearer(RESPONDER)
    _mark(client, 1, 2, "treated")
    _mark(client, 3, 3, "transported")
    merged = client.post(
        "/api/v1/victims/1/merge", json={"other_victim_id": 3, "reason": "same person"}, headers=headers
    ).json()
    assert (merged["acuity"], merged["state"]) == (2, "transported")
    (merge_id,) = _merge_ids(client)
    client.post("/api/v1/victims/1/state", json={"state": "deceased"}, headers=headers)
    split = client.post(
        "/api/v1/victims/1/split", json={"merge_id": merge_id, "reason": "two people"}, headers=headers
    ).json()
    assert (split["acuity"], split["state"]) == (2, "deceased")  # a mark made since the merge stands


def test_an_action_on_a_victim_merged_away_is_refused_naming_where_it_went(client: TestClient) -> None:
    seed(client)
    headers = bearer(RESPONDER)
    client.post(
        "/api/v1/victims/1/merge", json={"other_victim_id": 3, "reason": "same person"}, headers=headers
    )
    stale = client.post("/api/v1/victims/3/state", json={"state": "reached"}, headers=headers)
    assert stale.status_code == 409 and "merged into victim 1" in stale.text
    assert client.get("/api/v1/victims/3", headers=headers).json()["state_changes"] == []


def test_a_merge_and_its_undo_keep_the_responders_reasons_whole(client: TestClient) -> None:
    seed(client)
    headers = bearer(RESPONDER)
    why_one = "same person: " + "moved by bystanders before the second robot came, " * 15  # ~760 chars
    merged = client.post(
        "/api/v1/victims/1/merge", json={"other_victim_id": 3, "reason": why_one}, headers=headers
    )
    assert merged.status_code == 200, merged.text
    (merge_id,) = _merge_ids(client)
    client.post(
        "/api/v1/victims/1/split",
        json={"merge_id": merge_id, "reason": "two people, one under the car"},
        headers=headers,
    )
    (merge,) = client.get("/api/v1/victims/1", headers=headers).json()["merges"]
    assert (merge["reason"], merge["actor"]) == (why_one, "medic-1")
    assert (merge["undone_by"], merge["undo_reason"]) == ("medic-1", "two people, one under the car")


def test_a_report_split_off_keeps_the_reason(client: TestClient) -> None:
    seed(client)
    ingest(client, detection("r2", "x", 1, 5.5, 5.2))  # r2 sees victim 1: merged automatically
    _split_off(client, 1, "robot_id", "r2")
    merges = client.get("/api/v1/victims/1", headers=bearer(RESPONDER)).json()["merges"]
    assert [(m["actor"], m["undo_reason"]) for m in merges] == [
        ("hub", "two people"),
        ("medic-1", "two people"),
    ]


def test_a_nul_character_is_refused_naming_the_field_and_a_nul_in_a_url_is_only_not_found(
    client: TestClient,
) -> None:
    seed(client)  # PostgreSQL text holds no NUL: a 422 here, never a database error
    headers = bearer(RESPONDER)
    marked = client.post(
        "/api/v1/victims/1/state", json={"state": "reached", "note": "a\x00b"}, headers=headers
    )
    assert marked.status_code == 422 and "note" in marked.text and "NUL" in marked.text
    merged = client.post(
        "/api/v1/victims/1/merge", json={"other_victim_id": 3, "reason": "same\x00"}, headers=headers
    )
    assert merged.status_code == 422 and "reason" in merged.text
    assert client.get("/api/v1/victims/1", headers=headers).json()["state"] != "reached"
    assert client.get("/api/v1/victims%00", headers=headers).status_code == 404  # and audited


def test_a_responder_keeps_two_nearby_reports_apart_and_is_not_asked_again(client: TestClient) -> None:
    headers = bearer(RESPONDER)
    ingest(client, report("r1", "a", 1, 5.0, 5.0, age_years=40), report("r1", "b", 2, 6.2, 5.0, age_years=41))
    hints = client.get("/api/v1/victims/1", headers=headers).json()["possible_duplicates"]
    assert [(d["victim_id"], d["same_robot"], d["distance_m"]) for d in hints] == [(2, True, 1.2)]
    kept = client.post(
        "/api/v1/victims/1/keep-apart",
        json={"other_victim_id": 2, "reason": "two people, side by side"},
        headers=headers,
    )
    assert kept.status_code == 200, kept.text
    assert kept.json()["possible_duplicates"] == []
    (record,) = kept.json()["merges"]
    assert (record["undone_by"], record["undo_reason"]) == ("medic-1", "two people, side by side")
    assert client.get("/api/v1/victims/2", headers=headers).json()["possible_duplicates"] == []
    assert client.get("/api/v1/victims", headers=headers).json()["total"] == 2  # nothing moved
    again = client.post(
        "/api/v1/victims/2/keep-apart", json={"other_victim_id": 1, "reason": "twice"}, headers=headers
    )
    assert again.status_code == 409 and "already kept apart" in again.json()["detail"]


def test_keep_apart_refuses_a_bad_request_and_a_reader(client: TestClient) -> None:
    seed(client)
    url, headers = "/api/v1/victims/1/keep-apart", bearer(RESPONDER)
    no_reason = client.post(url, json={"other_victim_id": 3}, headers=headers)
    assert no_reason.status_code == 422 and no_reason.json()["detail"][0]["loc"] == ["body", "reason"]
    unknown = client.post(url, json={"other_victim_id": 99, "reason": "two people"}, headers=headers)
    assert unknown.status_code == 404
    itself = client.post(url, json={"other_victim_id": 1, "reason": "two people"}, headers=headers)
    assert itself.status_code == 409
    reader = client.post(url, json={"other_victim_id": 3, "reason": "two people"}, headers=bearer(EMS))
    assert reader.status_code == 403
    assert client.get("/api/v1/victims/1", headers=headers).json()["merges"] == []


def test_the_incidents_possible_duplicates_are_listed_for_readers_only(client: TestClient) -> None:
    seed(client)
    ingest(client, report("r1", "d", 7, 16.5, 2.0))  # 1.5 m from victim 3, the same robot
    url = "/api/v1/incidents/inc/possible-duplicates"
    pairs = client.get(url, headers=bearer(EMS)).json()
    assert pairs == [{"victim_ids": [3, 4], "distance_m": 1.5, "within_m": 3.0, "same_robot": True}]
    assert client.get(url, headers=bearer(ROBOT)).status_code == 403
    assert (
        client.get("/api/v1/incidents/elsewhere/possible-duplicates", headers=bearer(EMS)).status_code == 404
    )


def test_the_casualty_count_says_how_many_how_badly_hurt_and_how_few_there_may_be(client: TestClient) -> None:
    seed(client)  # victims 1-3
    headers = bearer(RESPONDER)
    ingest(client, report("r1", "d", 7, 16.5, 2.0), report("r1", "e", 8, 40.0, 40.0))  # 4: maybe 3 again
    client.post(
        "/api/v1/victims/1/override",
        json={"acuity": 1, "mci_category": "immediate", "reason": "bleeding"},
        headers=headers,
    )
    for victim, state in ((2, "deceased"), (5, "not_found")):
        response = client.post(f"/api/v1/victims/{victim}/state", json={"state": state}, headers=headers)
        assert response.status_code == 200, response.text
    count = client.get("/api/v1/incidents/inc/casualties", headers=bearer(EMS)).json()
    assert (count["people"], count["people_at_fewest"], count["possible_duplicate_pairs"]) == (4, 3, 1)
    assert (count["immediate"], count["delayed"], count["minor"]) == (1, 0, 0)
    assert (count["expectant_or_dead"], count["not_triaged"]) == (1, 2)
    assert (count["by_state"]["deceased"], count["by_state"]["not_found"]) == (1, 1)
    assert sum(count["by_state"].values()) == 5
    assert client.get("/api/v1/incidents/inc/casualties", headers=bearer(ROBOT)).status_code == 403


@pytest.mark.parametrize(
    ("path", "body", "field"),
    [
        ("/api/v1/victims/1/state", {"state": "triaged"}, "state"),
        ("/api/v1/victims/1/state", {"state": "awaiting_triage"}, "state"),
        ("/api/v1/victims/1/split", {"merge_id": 1, "observation_id": 1, "reason": "two people"}, "merge_id"),
        ("/api/v1/victims/1/split", {"reason": "two people"}, "observation_id"),
    ],
)
def test_a_malformed_action_is_a_422_naming_the_field_not_a_conflict(
    client: TestClient, path: str, body: dict[str, Any], field: str
) -> None:
    seed(client)  # a 409 says "the victim changed: reload and try again", which cannot help here
    response = client.post(path, json=body, headers=bearer(RESPONDER))
    assert response.status_code == 422 and field in response.text, response.text
    assert client.get("/api/v1/victims/1", headers=bearer(RESPONDER)).json()["state_changes"] == []
