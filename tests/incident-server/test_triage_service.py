"""The hub's triage pass: inputs taken from reports, and no victim dropped when triage-api fails."""

from datetime import UTC, datetime, timedelta

from sqlalchemy import select
from sqlalchemy.orm import Session, sessionmaker

from artemis_hub.assessment.models import Assessment
from artemis_hub.database.core import transaction
from artemis_hub.ingest.service import store_batch
from artemis_hub.triage.client import TriageUnavailableError
from artemis_hub.triage.service import request_from_report, triage_pending
from artemis_hub.victim.models import Victim, VictimState
from artemis_shared.messages import ChiefComplaint, Measurement, SitePoint, VictimReport, VitalsReading
from artemis_shared.triage import TriageRequest, TriageResponse

IDS = {"incident_id": "inc", "robot_id": "r1", "encounter_id": "r1-e1"}
T0 = datetime(2026, 1, 1, tzinfo=UTC)


def _report(seq: int = 3) -> VictimReport:
    older = VitalsReading(
        **IDS,
        seq=1,
        sensor="s",
        created_at=T0,
        heart_rate_bpm=Measurement(value=90),
        spo2_pct=Measurement(value=97),
    )
    newer = VitalsReading(
        **IDS,
        seq=2,
        sensor="s",
        created_at=T0 + timedelta(seconds=30),
        heart_rate_bpm=Measurement(value=130),
        spo2_pct=Measurement(absent_reason="error"),
    )
    return VictimReport(
        **IDS,
        seq=seq,
        location=SitePoint(x_m=1, y_m=1),
        vitals=[newer, older],
        age_years=40,
        complaint=ChiefComplaint(text="chest pain"),
        mental_status="verbal",
    )


def test_request_takes_the_latest_value_of_each_vital() -> None:
    request = request_from_report(_report())
    assert request == TriageRequest(
        heart_rate_bpm=130, spo2_pct=97, age_years=40, chief_complaint="chest pain", mental_status="verbal"
    )


class ScriptedTriage:
    """Stands in for triage-api's HTTP answers so each hub reaction can be checked in isolation."""

    def __init__(self, outcome: TriageResponse | TriageUnavailableError) -> None:
        self.outcome = outcome
        self.calls: list[TriageRequest] = []

    def assess(self, request: TriageRequest) -> TriageResponse:
        self.calls.append(request)
        if isinstance(self.outcome, TriageUnavailableError):
            raise self.outcome
        return self.outcome


def _victim(factory: sessionmaker[Session]) -> Victim:
    with factory() as session:
        return session.scalars(select(Victim)).one()


def _ingest(factory: sessionmaker[Session], report: VictimReport) -> None:
    with transaction(factory) as session:
        store_batch(session, "inc", [report])


def test_unreachable_triage_leaves_the_victim_awaiting_and_retried(
    session_factory: sessionmaker[Session],
) -> None:
    _ingest(session_factory, _report())
    client = ScriptedTriage(TriageUnavailableError("triage-api unreachable: ConnectError"))
    assert triage_pending(session_factory, client, "inc") == 0
    victim = _victim(session_factory)
    assert (victim.state, victim.needs_triage) == (VictimState.AWAITING_TRIAGE, True)
    client.outcome = TriageResponse(
        acuity=2,
        probabilities={1: 0.1, 2: 0.5, 3: 0.2, 4: 0.1, 5: 0.1},
        mci_category="immediate",
        rules_fired=["x"],
        model={"name": "m", "version": "1", "sha256": "0" * 64},
    )
    assert triage_pending(session_factory, client, "inc") == 1
    victim = _victim(session_factory)
    assert (victim.state, victim.acuity, victim.needs_triage) == (VictimState.TRIAGED, 2, False)
    with session_factory() as session:
        assessment = session.scalars(select(Assessment)).one()
        assert (assessment.source, assessment.model_name, assessment.rules_fired) == ("model", "m", ["x"])


def test_no_model_loaded_keeps_the_victim_unassessed(session_factory: sessionmaker[Session]) -> None:
    _ingest(session_factory, _report())
    client = ScriptedTriage(TriageUnavailableError("model not loaded", no_model=True))
    triage_pending(session_factory, client, "inc")
    victim = _victim(session_factory)
    assert (victim.state, victim.needs_triage) == (VictimState.UNASSESSED, True)
    assert victim.triage_error == "model not loaded"
