"""The hub's triage pass: inputs from every observation, and no victim dropped when triage-api fails."""

import time
from datetime import UTC, datetime, timedelta
from typing import Any, cast

from helpers.hub import report, vitals
from sqlalchemy import select, update
from sqlalchemy.orm import Session, sessionmaker

from artemis_hub.assessment.models import Assessment
from artemis_hub.database.core import transaction
from artemis_hub.ingest.service import store_batch
from artemis_hub.observation.models import VitalsRecord
from artemis_hub.triage.client import TriageUnavailableError
from artemis_hub.triage.service import triage_pending
from artemis_hub.triage.worker import TriageWorker
from artemis_hub.victim.models import Victim, VictimState
from artemis_hub.victim.service import triage_request
from artemis_shared.messages import RobotMessage
from artemis_shared.triage import TriageRequest, TriageResponse

T0 = datetime(2026, 1, 1, tzinfo=UTC)
ANSWER = TriageResponse(
    acuity=2,
    probabilities={1: 0.1, 2: 0.5, 3: 0.2, 4: 0.1, 5: 0.1},
    mci_category="immediate",
    rules_fired=["x"],
    model={"name": "m", "version": "1", "sha256": "0" * 64},
)


class ScriptedTriage:
    """Stands in for triage-api's answers so each hub reaction can be checked in isolation."""

    def __init__(self, outcome: TriageResponse | TriageUnavailableError) -> None:
        self.outcome = outcome
        self.calls: list[TriageRequest] = []

    def assess(self, request: TriageRequest) -> TriageResponse:
        self.calls.append(request)
        if isinstance(self.outcome, TriageUnavailableError):
            raise self.outcome
        return self.outcome

    def close(self) -> None:
        pass


def _ingest(factory: sessionmaker[Session], *messages: RobotMessage) -> None:
    with transaction(factory) as session:
        store_batch(session, "inc", list(messages))


def _victim(factory: sessionmaker[Session]) -> Victim:
    with factory() as session:
        return session.scalars(select(Victim)).one()


def _sample(factory: sessionmaker[Session]) -> None:
    older = vitals("r1", "e1", 1, heart_rate_bpm=90, spo2_pct=97).model_copy(update={"created_at": T0})
    newer = vitals("r1", "e1", 2, heart_rate_bpm=130).model_copy(
        update={"created_at": T0 + timedelta(seconds=30)}
    )
    _ingest(
        factory,
        newer,
        older,
        report("r1", "e1", 3, 1, 1, age_years=40, complaint="chest pain", mental_status="verbal"),
    )


def test_request_takes_the_latest_value_of_each_vital(session_factory: sessionmaker[Session]) -> None:
    _sample(session_factory)
    with session_factory() as session:
        victim = session.scalars(select(Victim)).one()
        assert triage_request(session, victim) == TriageRequest(
            heart_rate_bpm=130,
            spo2_pct=97,
            age_years=40,
            chief_complaint="chest pain",
            mental_status="verbal",
        )


def test_blood_pressure_is_one_pair_from_the_newest_reading_that_has_it(
    session_factory: sessionmaker[Session],
) -> None:
    full = vitals("r1", "e1", 1, systolic_bp_mmhg=120, diastolic_bp_mmhg=80, heart_rate_bpm=90)
    systolic_only = vitals("r1", "e1", 2, systolic_bp_mmhg=70)  # 70 over the older 80 is no pressure
    _ingest(
        session_factory,
        full.model_copy(update={"created_at": T0}),
        systolic_only.model_copy(update={"created_at": T0 + timedelta(minutes=1)}),
    )
    with session_factory() as session:
        request = triage_request(session, session.scalars(select(Victim)).one())
    assert request == TriageRequest(heart_rate_bpm=90, systolic_bp_mmhg=70)


def test_a_victim_whose_stored_inputs_are_refused_is_marked_and_the_others_are_triaged(
    session_factory: sessionmaker[Session],
) -> None:
    _three_victims(session_factory)
    with transaction(session_factory) as session:  # as stored before a contract check existed
        session.execute(
            update(VitalsRecord).where(VitalsRecord.message_id == "r1:1").values(heart_rate_bpm=900)
        )
    client = ScriptedTriage(ANSWER)
    assert triage_pending(session_factory, client, "inc").assessed == 2
    with session_factory() as session:
        refused = session.scalars(select(Victim).where(Victim.acuity.is_(None))).one()
        assert (refused.state, refused.needs_triage) == (VictimState.UNASSESSED, False)
        assert refused.triage_error is not None and "heart_rate_bpm" in refused.triage_error


def test_unreachable_triage_leaves_the_victim_awaiting_and_retried(
    session_factory: sessionmaker[Session],
) -> None:
    _sample(session_factory)
    client = ScriptedTriage(TriageUnavailableError("triage-api unreachable: ConnectError"))
    assert triage_pending(session_factory, client, "inc").down
    victim = _victim(session_factory)
    assert (victim.state, victim.needs_triage) == (VictimState.AWAITING_TRIAGE, True)
    client.outcome = ANSWER
    assert triage_pending(session_factory, client, "inc").assessed == 1
    victim = _victim(session_factory)
    assert (victim.state, victim.acuity, victim.needs_triage) == (VictimState.TRIAGED, 2, False)
    with session_factory() as session:
        assessment = session.scalars(select(Assessment)).one()
        assert (assessment.source, assessment.model_name, assessment.rules_fired) == ("model", "m", ["x"])


def test_unchanged_inputs_are_not_sent_again(session_factory: sessionmaker[Session]) -> None:
    _sample(session_factory)
    client = ScriptedTriage(ANSWER)
    triage_pending(session_factory, client, "inc")
    _ingest(session_factory, vitals("r1", "e1", 4, heart_rate_bpm=130).model_copy(update={"created_at": T0}))
    triage_pending(session_factory, client, "inc")  # an older duplicate value: the request is the same
    assert len(client.calls) == 1
    _ingest(session_factory, vitals("r1", "e1", 5, spo2_pct=85))
    triage_pending(session_factory, client, "inc")
    assert len(client.calls) == 2 and client.calls[1].spo2_pct == 85


def test_no_model_loaded_keeps_the_victim_unassessed(session_factory: sessionmaker[Session]) -> None:
    _sample(session_factory)
    triage_pending(
        session_factory, ScriptedTriage(TriageUnavailableError("model not loaded", no_model=True)), "inc"
    )
    victim = _victim(session_factory)
    assert (victim.state, victim.needs_triage, victim.triage_error) == (
        VictimState.UNASSESSED,
        True,
        "model not loaded",
    )


def _three_victims(factory: sessionmaker[Session]) -> None:
    _ingest(factory, *(vitals("r1", f"e{i}", i, heart_rate_bpm=80 + i) for i in range(3)))


def test_triage_down_is_asked_once_per_pass_and_every_victim_waits(
    session_factory: sessionmaker[Session],
) -> None:
    _three_victims(session_factory)
    client = ScriptedTriage(TriageUnavailableError("triage-api unreachable: ConnectError"))
    triage_pending(session_factory, client, "inc")
    assert len(client.calls) == 1
    with session_factory() as session:
        victims = session.scalars(select(Victim)).all()
        assert {(v.state, v.needs_triage, v.triage_error) for v in victims} == {
            (VictimState.AWAITING_TRIAGE, True, "triage-api unreachable: ConnectError")
        }
    client.outcome = ANSWER
    assert triage_pending(session_factory, client, "inc").assessed == 3


def test_one_refused_request_does_not_hold_back_the_others(session_factory: sessionmaker[Session]) -> None:
    _three_victims(session_factory)
    client = ScriptedTriage(TriageUnavailableError("triage-api answered 422: no", this_request_only=True))
    assert not triage_pending(session_factory, client, "inc").down
    assert len(client.calls) == 3


def test_while_triage_is_down_new_reports_do_not_retry_it_before_the_retry_period(
    session_factory: sessionmaker[Session],
) -> None:
    _three_victims(session_factory)
    client = ScriptedTriage(TriageUnavailableError("triage-api unreachable: ConnectError"))
    worker = TriageWorker(session_factory, cast(Any, client), "inc", retry_s=60.0)
    worker.start()
    try:
        deadline = time.monotonic() + 10
        while not client.calls and time.monotonic() < deadline:
            time.sleep(0.02)
        for _ in range(10):  # what the ingest does after each batch with vitals
            worker.poke()
            time.sleep(0.02)
        assert len(client.calls) == 1
    finally:
        worker.stop()


def _many_victims(factory: sessionmaker[Session], count: int) -> None:
    _ingest(factory, *(vitals("r1", f"e{i}", i, heart_rate_bpm=60 + i % 50) for i in range(count)))


def _waiting(factory: sessionmaker[Session]) -> list[tuple[VictimState, str | None]]:
    with factory() as session:
        return [(v.state, v.triage_error) for v in session.scalars(select(Victim).order_by(Victim.id))]


def test_every_victim_is_asked_in_a_pass_when_each_request_fails(
    session_factory: sessionmaker[Session],
) -> None:
    # One page of 50 a pass, and the same 50 failing again on every pass: the 51st was never asked.
    _many_victims(session_factory, 60)
    client = ScriptedTriage(TriageUnavailableError("triage-api answered 500", this_request_only=True))
    triage_pending(session_factory, client, "inc")
    assert len(client.calls) == 60
    assert set(_waiting(session_factory)) == {(VictimState.AWAITING_TRIAGE, "triage-api answered 500")}
    client.outcome = ANSWER
    assert triage_pending(session_factory, client, "inc").assessed == 60


def test_every_victim_shows_triage_is_down_after_one_pass(session_factory: sessionmaker[Session]) -> None:
    # The tablet shows why a victim has no acuity: the 51st had no word of triage-api being down.
    _many_victims(session_factory, 60)
    client = ScriptedTriage(TriageUnavailableError("triage-api unreachable: ConnectError"))
    assert triage_pending(session_factory, client, "inc").down
    assert len(client.calls) == 1
    assert set(_waiting(session_factory)) == {
        (VictimState.AWAITING_TRIAGE, "triage-api unreachable: ConnectError")
    }


def test_while_triage_refuses_every_request_new_reports_do_not_retry_it_before_the_retry_period(
    session_factory: sessionmaker[Session],
) -> None:
    # A triage-api that answers 500 to everyone: every ingest batch sent it every victim waiting again.
    _three_victims(session_factory)
    client = ScriptedTriage(TriageUnavailableError("triage-api answered 500: bug", this_request_only=True))
    worker = TriageWorker(session_factory, cast(Any, client), "inc", retry_s=60.0)
    worker.start()
    try:
        deadline = time.monotonic() + 10
        while len(client.calls) < 3 and time.monotonic() < deadline:
            time.sleep(0.02)
        for _ in range(10):  # what the ingest does after each batch with vitals
            worker.poke()
            time.sleep(0.02)
        assert len(client.calls) == 3  # the first pass only
    finally:
        worker.stop()
