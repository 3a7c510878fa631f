"""Ask triage-api about victims whose inputs changed; never drop one silently.

The HTTP call happens outside any database transaction, so a slow triage-api never holds a lock
that ingest needs; a victim whose inputs change during the call is simply triaged again.
"""

from sqlalchemy.orm import Session, sessionmaker

from artemis_hub.assessment.models import Assessment
from artemis_hub.assessment.service import latest, record_model_answer
from artemis_hub.database.core import transaction
from artemis_hub.triage.client import Assessor, TriageUnavailableError
from artemis_hub.victim.models import PRE_TRIAGE_STATES, Victim, VictimState
from artemis_hub.victim.service import emit_victim, load, triage_request, victims_needing_triage
from artemis_shared.triage import TriageRequest, TriageResponse

Pending = tuple[int, int, TriageRequest | None]


def _pending(factory: sessionmaker[Session], incident_id: str) -> list[Pending]:
    with factory() as session:
        victims = victims_needing_triage(session, incident_id)
        pending = [(v.id, v.inputs_version, triage_request(session, v)) for v in victims]
        unchanged = {
            victim_id for victim_id, _v, request in pending if _same_as_last(session, victim_id, request)
        }
    for victim_id, version, _request in [p for p in pending if p[0] in unchanged]:
        _finish(factory, victim_id, version, None, None)
    return [p for p in pending if p[0] not in unchanged]


def _same_as_last(session: Session, victim_id: int, request: TriageRequest | None) -> bool:
    previous: Assessment | None = latest(session, victim_id)
    return bool(
        request
        and previous
        and previous.source == "model"
        and previous.request == request.model_dump(mode="json", exclude_none=True)
    )


def triage_pending(factory: sessionmaker[Session], client: Assessor, incident_id: str) -> int:
    """One pass over victims needing triage; returns how many got a new acuity."""
    assessed = 0
    for victim_id, version, request in _pending(factory, incident_id):
        if request is None:
            _finish(factory, victim_id, version, None, (VictimState.UNASSESSED, "no triage inputs yet"))
            continue
        try:
            answer = client.assess(request)
        except TriageUnavailableError as exc:
            state = VictimState.UNASSESSED if exc.no_model else VictimState.AWAITING_TRIAGE
            _finish(factory, victim_id, version, None, (state, str(exc)), retry=True)
            continue
        _finish(factory, victim_id, version, (request, answer), None)
        assessed += 1
    return assessed


def _finish(
    factory: sessionmaker[Session],
    victim_id: int,
    version: int,
    answered: tuple[TriageRequest, TriageResponse] | None,
    failed: tuple[VictimState, str] | None,
    *,
    retry: bool = False,
) -> None:
    with transaction(factory) as session:
        victim: Victim | None = load(session, victim_id)
        if victim is None:
            return
        before = _visible(victim)
        if answered is not None:
            record_model_answer(session, victim, *answered)
        if failed is not None and victim.state in PRE_TRIAGE_STATES:
            victim.state = failed[0]
        victim.triage_error = failed[1] if failed else None
        # Retry on failure; and inputs that changed during the call must be triaged again.
        victim.needs_triage = retry or victim.inputs_version != version
        if answered is not None or _visible(victim) != before:
            emit_victim(session, victim)


def _visible(victim: Victim) -> tuple[object, ...]:
    return victim.state, victim.triage_error, victim.acuity, victim.mci_category
