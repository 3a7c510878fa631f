"""Acuity history: model answers and responders' confirmations and overrides, all kept."""

from sqlalchemy import select
from sqlalchemy.orm import Session

from artemis_hub.assessment.models import Assessment
from artemis_hub.victim.models import PRE_TRIAGE_STATES, Victim, VictimState
from artemis_shared.timeutil import utc_now
from artemis_shared.triage import MciCategory, TriageRequest, TriageResponse


def latest(session: Session, victim_id: int) -> Assessment | None:
    query = (
        select(Assessment)
        .where(Assessment.victim_id == victim_id)
        .order_by(Assessment.created_at.desc(), Assessment.id.desc())
        .limit(1)
    )
    return session.scalar(query)


def record_model_answer(
    session: Session, victim: Victim, request: TriageRequest, answer: TriageResponse
) -> None:
    session.add(
        Assessment(
            victim_id=victim.id,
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
    if victim.acuity_source == "responder":
        return  # a responder's judgement stands until a responder changes it
    victim.acuity, victim.mci_category, victim.acuity_source = answer.acuity, answer.mci_category, "model"
    if victim.state in PRE_TRIAGE_STATES:
        victim.state = VictimState.TRIAGED


def confirm(
    session: Session, victim: Victim, *, actor: str, reason: str | None, seen: int | None = None
) -> Assessment:
    """Confirm the victim's acuity; ``seen``, the level the responder was shown, must still be it."""
    current = latest(session, victim.id)
    if current is None or victim.acuity is None or victim.mci_category is None:
        raise ValueError("there is no acuity to confirm yet: override it instead")
    if seen is not None and seen != victim.acuity:
        raise ValueError(f"the acuity is now ESI {victim.acuity}, not the ESI {seen} confirmed: look again")
    return responder_row(
        session, victim, "responder-confirm", victim.acuity, MciCategory(victim.mci_category), actor, reason
    )


def override(
    session: Session, victim: Victim, *, acuity: int, category: MciCategory, actor: str, reason: str
) -> Assessment:
    return responder_row(session, victim, "responder-override", acuity, category, actor, reason)


def responder_row(
    session: Session,
    victim: Victim,
    source: str,
    acuity: int,
    category: MciCategory,
    actor: str,
    reason: str | None,
    merge_id: int | None = None,
) -> Assessment:
    """A responder's acuity (given, confirmed, or carried by a merge): kept, and now the victim's."""
    row = Assessment(
        victim_id=victim.id,
        created_at=utc_now(),
        source=source,
        acuity=acuity,
        mci_category=category,
        rules_fired=[],
        actor=actor,
        reason=reason,
        merge_id=merge_id,
    )
    session.add(row)
    victim.acuity, victim.mci_category, victim.acuity_source = acuity, category, "responder"
    if victim.state in PRE_TRIAGE_STATES:
        victim.state = VictimState.TRIAGED
    victim.updated_at = utc_now()
    return row
