"""A stored message that flags a victim for triage wakes the hub's triage at once, not at its retry."""

import time
from collections.abc import Callable
from pathlib import Path
from typing import ClassVar

import pytest
from fastapi.testclient import TestClient
from helpers.hub import ADMIN, TOKENS, bearer, detection, vitals
from helpers.processes import free_port

import artemis_hub.main
from artemis_hub.config import HubSettings
from artemis_hub.main import create_app
from artemis_hub.victim.models import Victim
from artemis_shared.messages import RobotMessage
from artemis_shared.triage import TriageRequest, TriageResponse
from artemis_shared.zenoh_session import ZenohSettings

ANSWER = TriageResponse(
    acuity=2,
    probabilities={1: 0.1, 2: 0.5, 3: 0.2, 4: 0.1, 5: 0.1},
    mci_category="immediate",
    rules_fired=["x"],
    model={"name": "m", "version": "1", "sha256": "0" * 64},  # type: ignore[arg-type]
)


class ScriptedTriage:
    """Stands in for the hub's TriageClient: answers every victim, and counts the requests."""

    calls: ClassVar[list[TriageRequest]] = []

    def __init__(self, _base_url: str, _timeout_s: float) -> None:
        pass

    def assess(self, request: TriageRequest) -> TriageResponse:
        ScriptedTriage.calls.append(request)
        return ANSWER

    def close(self) -> None:
        pass


def _wait(check: Callable[[], bool], timeout_s: float) -> bool:
    deadline = time.monotonic() + timeout_s
    while not check() and time.monotonic() < deadline:
        time.sleep(0.05)
    return check()


def _post(client: TestClient, *messages: RobotMessage) -> None:
    body = "[" + ",".join(m.model_dump_json() for m in messages) + "]"
    response = client.post(
        "/api/v1/ingest", content=body, headers=bearer(ADMIN) | {"content-type": "application/json"}
    )
    assert response.status_code == 200, response.text


def test_the_survivor_of_an_automatic_merge_is_triaged_without_waiting_for_the_retry(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(artemis_hub.main, "TriageClient", ScriptedTriage)
    monkeypatch.setattr(ScriptedTriage, "calls", [])
    settings = HubSettings(
        database_url=f"sqlite:///{tmp_path}/hub.db",
        tokens=TOKENS,
        incident_id="inc",
        triage_retry_s=3600,  # a victim left waiting is retried only after the test has failed
        zenoh=ZenohSettings(listen=[f"tcp/127.0.0.1:{free_port()}"]),
    )
    app = create_app(settings)
    # Stored before the hub's workers start: their first pass triages both victims, then sleeps.
    # r2 has only vitals so far, so its victim has no place yet and is not merged with r1's.
    r1_seen = [detection("r1", "a", 1, 1.0, 1.0), vitals("r1", "a", 2, heart_rate_bpm=100)]
    _post(TestClient(app), *r1_seen)
    _post(TestClient(app), vitals("r2", "x", 1, resp_rate_per_min=20))

    def victim(victim_id: int) -> Victim:
        with app.state.session_factory() as session:
            found = session.get(Victim, victim_id)
            assert found is not None
            return found

    def triaged(victim_id: int) -> bool:
        return not victim(victim_id).needs_triage and victim(victim_id).acuity is not None

    with TestClient(app) as client:
        assert _wait(lambda: len(ScriptedTriage.calls) == 2 and triaged(1) and triaged(2), 20)
        # r2's detection 0.5 m from r1's: the same person, so r2's victim is merged into r1's, and
        # the survivor, its inputs now both robots', is flagged for triage. Nothing else is sent.
        _post(client, detection("r2", "x", 2, 1.5, 1.0))
        assert victim(2).merged_into_id == 1
        assert _wait(lambda: len(ScriptedTriage.calls) == 3 and triaged(1), 20), "left for the retry"
        merged = ScriptedTriage.calls[2]
        assert (merged.heart_rate_bpm, merged.resp_rate_per_min) == (100, 20)
