"""Ask triage-api about victims whose inputs changed; never drop one silently.

The HTTP call happens outside any database transaction, so a slow triage-api never holds a lock
that ingest needs; a victim whose inputs change during the call is simply triaged again.
"""

from collections.abc import Iterator
from dataclasses import dataclass
from itertools import chain

from pydantic import ValidationError
from sqlalchemy.orm import Session, sessionmaker

from artemis_hub.assessment.models import Assessment
from artemis_hub.assessment.service import latest, record_model_answer
from artemis_hub.database.core import transaction
from artemis_hub.event.service import lock_event_order
from artemis_hub.triage.client import Assessor, TriageUnavailableError
from artemis_hub.victim.models import PRE_TRIAGE_STATES, Victim, VictimState
from artemis_hub.victim.service import emit_victim, load, load_many, triage_request, victims_needing_triage
from artemis_shared.triage import TriageRequest, TriageResponse

Pending = tuple[int, int, TriageRequest | None]


def _pending(
    factory: sessionmaker[Session], incident_id: str, after_id: int
) -> tuple[list[Pending], int] | None:
    """The next page of victims to ask about, after ``after_id``, and the page's last id; None when
    none is left."""
    with factory() as session:
        victims = victims_needing_triage(session, incident_id, after_id)
        if not victims:
            return None
        last_id = victims[-1].id
        pending, refused = _requests(session, victims)
        unchanged = {
            victim_id for victim_id, _v, request in pending if _same_as_last(session, victim_id, request)
        }
    for victim_id, version, why in refused:  # waits for new inputs, not for a retry
        _finish(factory, victim_id, version, None, (VictimState.UNASSESSED, why))
    for victim_id, version, _request in [p for p in pending if p[0] in unchanged]:
        _finish(factory, victim_id, version, None, None)
    return [p for p in pending if p[0] not in unchanged], last_id


def _pages(factory: sessionmaker[Session], incident_id: str) -> Iterator[list[Pending]]:
    """Every victim waiting, a page at a time. One page a pass let the first 50 fill every pass while
    each failed: the 51st was never asked, nor marked "awaiting triage" while triage-api was down."""
    after_id = 0
    while (page := _pending(factory, incident_id, after_id)) is not None:
        pending, after_id = page
        yield pending


def _requests(session: Session, victims: list[Victim]) -> tuple[list[Pending], list[tuple[int, int, str]]]:
    """Each victim's request, and the victims whose stored inputs the contract refuses: one such
    victim must not abort the pass, which would leave every other victim untriaged on every retry."""
    pending: list[Pending] = []
    refused: list[tuple[int, int, str]] = []
    for victim in victims:
        try:
            pending.append((victim.id, victim.inputs_version, triage_request(session, victim)))
        except ValidationError as exc:
            refused.append((victim.id, victim.inputs_version, _refusal(exc)))
    return pending, refused


def _refusal(exc: ValidationError) -> str:
    problems = "; ".join(
        f"{'.'.join(str(part) for part in error['loc']) or 'request'}: {error['msg']}"
        for error in exc.errors()
    )
    return f"triage inputs refused: {problems}"[:500]  # the width of victim.triage_error


def _same_as_last(session: Session, victim_id: int, request: TriageRequest | None) -> bool:
    previous: Assessment | None = latest(session, victim_id)
    return bool(
        request
        and previous
        and previous.source == "model"
        and previous.request == request.model_dump(mode="json", exclude_none=True)
    )


@dataclass(frozen=True)
class TriagePass:
    assessed: int  # victims that got a new acuity
    down: bool  # triage-api was unreachable or had no model: wait the retry period before the next
    # Every request asked was refused (each "this request only"): asked again on every ingest batch,
    # each pass would send triage-api all of them again, so the next pass waits the retry period too.
    refused: bool = False


def triage_pending(factory: sessionmaker[Session], client: Assessor, incident_id: str) -> TriagePass:
    """One pass over victims needing triage.

    Once triage-api is down (unreachable, or no model) the rest of the pass does not call it again:
    those victims are marked in one transaction and retried on the next pass. Without this a fleet
    sending vitals while triage-api is down cost one connection attempt and one commit per victim
    per ingest batch, taking the CPU and the write lock that ingest needs."""
    assessed = refusals = 0
    down: TriageUnavailableError | None = None
    waiting: list[tuple[int, int]] = []
    for victim_id, version, request in chain.from_iterable(_pages(factory, incident_id)):
        if request is None:
            _finish(factory, victim_id, version, None, (VictimState.UNASSESSED, "no triage inputs yet"))
            continue
        if down is not None:
            waiting.append((victim_id, version))
            continue
        try:
            answer = client.assess(request)
        except TriageUnavailableError as exc:
            _finish(factory, victim_id, version, None, _failure(exc), retry=True)
            down = None if exc.this_request_only else exc
            refusals += exc.this_request_only
            continue
        _finish(factory, victim_id, version, (request, answer), None)
        assessed += 1
    if down is not None and waiting:
        _finish_many(factory, waiting, _failure(down))
    return TriagePass(assessed=assessed, down=down is not None, refused=refusals > 0 and assessed == 0)


def _failure(exc: TriageUnavailableError) -> tuple[VictimState, str]:
    return (VictimState.UNASSESSED if exc.no_model else VictimState.AWAITING_TRIAGE, str(exc))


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
        lock_event_order(session)  # before the victim's row (see event.service)
        victim: Victim | None = load(session, victim_id)
        if victim is not None:
            _settle(session, victim, version, answered, failed, retry=retry)


def _finish_many(
    factory: sessionmaker[Session], victims: list[tuple[int, int]], failed: tuple[VictimState, str]
) -> None:
    """Victims left waiting because triage-api is down, all in one transaction (and one commit)."""
    versions = dict(victims)
    with transaction(factory) as session:
        lock_event_order(session)
        for victim in load_many(session, list(versions)):
            _settle(session, victim, versions[victim.id], None, failed, retry=True)


def _settle(
    session: Session,
    victim: Victim,
    version: int,
    answered: tuple[TriageRequest, TriageResponse] | None,
    failed: tuple[VictimState, str] | None,
    *,
    retry: bool,
) -> None:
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
