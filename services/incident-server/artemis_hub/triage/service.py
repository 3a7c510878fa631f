"""Ask triage-api about victims whose assessment inputs changed; never drop one silently.

The HTTP call happens outside any database transaction, so a slow triage-api never holds a lock
that ingest needs.
"""

from typing import Any

from sqlalchemy.orm import Session, sessionmaker

from artemis_hub.assessment.models import Assessment
from artemis_hub.database.core import transaction
from artemis_hub.triage.client import Assessor, TriageUnavailableError
from artemis_hub.victim.models import Victim, VictimState
from artemis_hub.victim.service import victims_needing_triage
from artemis_shared.messages import VictimReport
from artemis_shared.timeutil import utc_now
from artemis_shared.triage import TriageRequest, TriageResponse

_VITALS = (
    "heart_rate_bpm",
    "resp_rate_per_min",
    "spo2_pct",
    "systolic_bp_mmhg",
    "diastolic_bp_mmhg",
    "temperature_c",
)
_PRE_TRIAGE_STATES = {VictimState.UNASSESSED, VictimState.AWAITING_TRIAGE}


def request_from_report(report: VictimReport) -> TriageRequest | None:
    """The triage inputs a report carries: the latest value of each vital, and the interview."""
    fields: dict[str, Any] = {}
    for reading in sorted(report.vitals, key=lambda r: r.created_at):
        for name in _VITALS:
            measurement = getattr(reading, name)
            if measurement is not None and measurement.value is not None:
                fields[name] = measurement.value
    fields |= {
        "age_years": report.age_years,
        "pain_0_10": report.pain_0_10,
        "mental_status": report.mental_status,
        "chief_complaint": report.complaint.text if report.complaint else None,
        "injury": report.injury,
        "ambulatory": report.ambulatory,
    }
    present = {k: v for k, v in fields.items() if v is not None}
    return TriageRequest(**present) if present else None


def triage_pending(factory: sessionmaker[Session], client: Assessor, incident_id: str) -> int:
    """One pass over victims needing triage; returns how many got an acuity."""
    with factory() as session:
        pending = [(v.id, v.report_version, v.report) for v in victims_needing_triage(session, incident_id)]
    assessed = 0
    for victim_id, version, report in pending:
        request = request_from_report(VictimReport.model_validate(report)) if report else None
        if request is None:
            _mark(
                factory,
                victim_id,
                version,
                VictimState.UNASSESSED,
                "no triage inputs in the report",
                done=True,
            )
            continue
        try:
            answer = client.assess(request)
        except TriageUnavailableError as exc:
            state = VictimState.UNASSESSED if exc.no_model else VictimState.AWAITING_TRIAGE
            _mark(factory, victim_id, version, state, str(exc), done=False)
            continue
        _record(factory, victim_id, version, request, answer)
        assessed += 1
    return assessed


def _mark(
    factory: sessionmaker[Session],
    victim_id: int,
    version: int,
    state: VictimState,
    error: str,
    *,
    done: bool,
) -> None:
    with transaction(factory) as session:
        victim = session.get(Victim, victim_id)
        if victim is None:
            return
        if victim.state in _PRE_TRIAGE_STATES:
            victim.state = state
        victim.triage_error = error
        # A report that arrived during the call must be triaged again.
        victim.needs_triage = not done or victim.report_version != version


def _record(
    factory: sessionmaker[Session],
    victim_id: int,
    version: int,
    request: TriageRequest,
    answer: TriageResponse,
) -> None:
    with transaction(factory) as session:
        victim = session.get(Victim, victim_id)
        if victim is None:
            return
        session.add(
            Assessment(
                victim_id=victim_id,
                created_at=utc_now(),
                source="model",
                acuity=answer.acuity,
                mci_category=answer.mci_category,
                rules_fired=answer.rules_fired,
                probabilities={str(k): v for k, v in answer.probabilities.items()},
                model_name=answer.model.name,
                model_version=answer.model.version,
                model_sha256=answer.model.sha256,
                request=request.model_dump(mode="json", exclude_none=True),
            )
        )
        victim.acuity, victim.mci_category = answer.acuity, answer.mci_category
        if victim.state in _PRE_TRIAGE_STATES:
            victim.state = VictimState.TRIAGED
        victim.triage_error = None
        victim.needs_triage = victim.report_version != version
