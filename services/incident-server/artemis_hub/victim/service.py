"""Victims: views of them, their triage inputs, and the changes responders make."""

import math
from collections.abc import Sequence
from datetime import datetime, timedelta
from typing import Any

from sqlalchemy import func, nulls_last, or_, select
from sqlalchemy.orm import Session, selectinload

from artemis_hub.assessment.models import Assessment
from artemis_hub.event.models import EventKind
from artemis_hub.event.service import emit
from artemis_hub.observation.models import DetectionRecord, Observation, TranscriptRecord, VitalsRecord
from artemis_hub.observation.service import latest_vitals
from artemis_hub.victim.models import (
    NOT_HERE,
    PRE_TRIAGE_STATES,
    RESPONDER_STATES,
    AssessmentRead,
    DetectionRead,
    Merge,
    MergeRead,
    ObservationRead,
    PossibleDuplicate,
    StateChangeRead,
    StateChangeRecord,
    TranscriptRead,
    Victim,
    VictimDetail,
    VictimState,
    VictimSummary,
    VitalsRead,
)
from artemis_shared.messages import InterviewStatus
from artemis_shared.timeutil import utc_now
from artemis_shared.triage import TriageRequest

_REPORT_INPUTS = ("age_years", "pain_0_10", "mental_status", "injury", "ambulatory")


def load(session: Session, victim_id: int) -> Victim | None:
    return session.get(Victim, victim_id, options=[selectinload(Victim.observations)])


def load_many(session: Session, victim_ids: list[int]) -> list[Victim]:
    query = select(Victim).where(Victim.id.in_(victim_ids)).options(selectinload(Victim.observations))
    return list(session.scalars(query.order_by(Victim.id)))


def refresh_position(victim: Victim) -> None:
    """A victim's position is the mean of its observations' positions (two robots, one person); none
    when none has one (else a merge undone would leave it at the other victim's place). A victim
    merged away, with no observations, keeps its own for an undo."""
    placed = [o for o in victim.observations if o.x_m is not None and o.y_m is not None]
    if placed:
        victim.x_m = sum(o.x_m for o in placed if o.x_m is not None) / len(placed)
        victim.y_m = sum(o.y_m for o in placed if o.y_m is not None) / len(placed)
    elif victim.observations:
        victim.x_m = victim.y_m = None


def refresh_found_at(victim: Victim) -> None:
    """A victim was found when a robot first saw any of its reports: a merge undone, or a report
    split off, takes its earlier find with it (the list's order, and the time EMS is told)."""
    if victim.observations:
        victim.found_at = min(o.first_seen_at for o in victim.observations)


def location_uncertainty_m(victim: Victim) -> float | None:
    """The uncertainty of the mean of its observations' positions (refresh_position), from each
    report's own guess, taken as independent: sqrt(sum of squares) / n. None if any lacks one."""
    placed = [o for o in victim.observations if o.x_m is not None and o.y_m is not None]
    return combined_uncertainty_m([_report_guess(o) for o in placed])


def combined_uncertainty_m(guesses: Sequence[float | None]) -> float | None:
    """The uncertainty of the mean of positions with these guesses (None: a position without one)."""
    known = [g for g in guesses if g is not None]
    if not known or len(known) < len(guesses):
        return None
    return round(math.sqrt(sum(g * g for g in known)) / len(known), 2)


def _report_guess(observation: Observation) -> float | None:
    """A report's guess, when the observation's position is the report's (not a sighting's)."""
    guess = (observation.report or {}).get("location_uncertainty_m")
    return float(guess) if observation.position_source == "report" and guess is not None else None


def inputs_changed(victim: Victim) -> None:
    victim.needs_triage = True
    victim.inputs_version += 1
    victim.updated_at = max(victim.updated_at, utc_now())


def _reports(victim: Victim) -> list[dict[str, Any]]:
    """The robots' reports on this victim, oldest first."""
    reports = (o.report for o in victim.observations if o.report)
    # By time, not by its text: "12:00:00Z" sorts after "12:00:00.5Z", the whole second written short.
    return sorted(reports, key=lambda r: datetime.fromisoformat(str(r["created_at"])))


def latest_report_fields(victim: Victim) -> dict[str, Any]:
    """Each interview field from the newest report that has it."""
    fields: dict[str, Any] = {}
    for report in _reports(victim):
        fields |= {k: report[k] for k in _REPORT_INPUTS if report.get(k) is not None}
        complaint = report.get("complaint") or {}
        if complaint.get("text"):
            fields["chief_complaint"] = complaint["text"]
            fields["complaint_category"] = complaint.get("category")
    return fields


def interview_status(victim: Victim) -> InterviewStatus | None:
    """How far the interviews of this victim got: "completed" when any robot finished one (its
    answers stand), else the newest report's status, so an unasked question is shown as unasked."""
    known = [InterviewStatus(r["interview"]) for r in _reports(victim) if r.get("interview")]
    if InterviewStatus.COMPLETED in known:
        return InterviewStatus.COMPLETED
    return known[-1] if known else None


def triage_request(session: Session, victim: Victim) -> TriageRequest | None:
    fields = {name: value for name, (_t, value) in latest_vitals(session, _obs_ids(victim)).items()}
    fields |= {k: v for k, v in latest_report_fields(victim).items() if k != "complaint_category"}
    return TriageRequest(**fields) if fields else None


def _obs_ids(victim: Victim) -> list[int]:
    return [o.id for o in victim.observations]


def snapshot_urls(session: Session, victims: Sequence[Victim]) -> dict[int, str]:
    """Each victim's newest snapshot, in one query (the ingest summarises a batch's victims)."""
    owner = {o.id: v.id for v in victims for o in v.observations}
    if not owner:
        return {}
    rows = session.execute(
        select(DetectionRecord.id, DetectionRecord.observation_id, DetectionRecord.created_at).where(
            DetectionRecord.observation_id.in_(owner), DetectionRecord.snapshot_jpeg.is_not(None)
        )
    )
    newest: dict[int, tuple[datetime, int]] = {}
    for detection_id, observation_id, created_at in rows:
        victim_id = owner[observation_id]
        newest[victim_id] = max(newest.get(victim_id, (created_at, detection_id)), (created_at, detection_id))
    return {v: f"/api/v1/detections/{d}/snapshot.jpg" for v, (_at, d) in newest.items()}


def summary(session: Session, victim: Victim) -> VictimSummary:
    return summaries(session, [victim])[0]


def summaries(session: Session, victims: Sequence[Victim]) -> list[VictimSummary]:
    urls = snapshot_urls(session, victims)
    return [summarise(victim, urls.get(victim.id)) for victim in victims]


def summarise(victim: Victim, snapshot_url: str | None) -> VictimSummary:
    report = latest_report_fields(victim)
    return VictimSummary(
        id=victim.id,
        incident_id=victim.incident_id,
        state=VictimState(victim.state),
        found_at=victim.found_at,
        updated_at=victim.updated_at,
        x_m=victim.x_m,
        y_m=victim.y_m,
        location_uncertainty_m=location_uncertainty_m(victim),
        acuity=victim.acuity,
        mci_category=victim.mci_category,
        acuity_source=victim.acuity_source,
        triage_error=victim.triage_error,
        robots=sorted({o.robot_id for o in victim.observations}),
        complaint=report.get("chief_complaint"),
        complaint_category=report.get("complaint_category"),
        mental_status=report.get("mental_status"),
        interview=interview_status(victim),
        snapshot_url=snapshot_url,
        merged_into_id=victim.merged_into_id,
    )


def detail(
    session: Session, victim: Victim, *, possible_duplicates: Sequence[PossibleDuplicate] = ()
) -> VictimDetail:
    ids = _obs_ids(victim)
    report = latest_report_fields(victim)
    return VictimDetail(
        **summary(session, victim).model_dump(),
        observations=[ObservationRead(**_columns(o, ObservationRead)) for o in victim.observations],
        vitals=[VitalsRead(**_columns(v, VitalsRead)) for v in _rows(session, VitalsRecord, ids)],
        transcripts=[
            TranscriptRead(**_columns(t, TranscriptRead)) for t in _rows(session, TranscriptRecord, ids)
        ],
        detections=[_detection(d) for d in _rows(session, DetectionRecord, ids)],
        assessments=[
            AssessmentRead(**_columns(a, AssessmentRead)) for a in assessment_history(session, victim.id)
        ],
        merges=[MergeRead(**_columns(m, MergeRead)) for m in _merges(session, victim.id)],
        possible_duplicates=list(possible_duplicates),
        state_changes=[
            StateChangeRead(**_columns(c, StateChangeRead)) for c in state_changes(session, victim.id)
        ],
        age_years=report.get("age_years"),
        pain_0_10=report.get("pain_0_10"),
        follows_commands=_follows_commands(victim),
        ambulatory=report.get("ambulatory"),
        injury=report.get("injury"),
    )


def _rows(session: Session, model: Any, observation_ids: list[int]) -> list[Any]:
    """What the robots sent about these observations (vitals, transcripts, detections), oldest first."""
    query = select(model).where(model.observation_id.in_(observation_ids)).order_by(model.created_at)
    return list(session.scalars(query))


def _detection(record: DetectionRecord) -> DetectionRead:
    url = f"/api/v1/detections/{record.id}/snapshot.jpg" if record.snapshot_jpeg else None
    return DetectionRead(**_columns(record, DetectionRead), snapshot_url=url)


def assessment_history(session: Session, victim_id: int) -> list[Assessment]:
    """Every acuity this victim was given, oldest first."""
    query = select(Assessment).where(Assessment.victim_id == victim_id)
    return list(session.scalars(query.order_by(Assessment.created_at, Assessment.id)))


def _merges(session: Session, victim_id: int) -> list[Merge]:
    query = select(Merge).where(or_(Merge.survivor_id == victim_id, Merge.absorbed_id == victim_id))
    return list(session.scalars(query.order_by(Merge.at, Merge.id)))


def _follows_commands(victim: Victim) -> bool | None:
    values = [o.report.get("follows_commands") for o in victim.observations if o.report]
    known = [v for v in values if v is not None]
    return known[-1] if known else None


def _columns(row: Any, schema: type[Any]) -> dict[str, Any]:
    return {
        name: getattr(row, name)
        for name in schema.model_fields
        if hasattr(row, name) and name != "snapshot_url"
    }


def list_victims(
    session: Session, incident_id: str, *, states: list[VictimState] | None, limit: int, offset: int
) -> tuple[list[Victim], int]:
    """Most urgent first (no acuity last), then the earliest found; merged-away victims are hidden."""
    where = [Victim.incident_id == incident_id, Victim.merged_into_id.is_(None)]
    if states:
        where.append(Victim.state.in_([s.value for s in states]))
    total = int(session.scalar(select(func.count()).select_from(Victim).where(*where)) or 0)
    query = (
        select(Victim)
        .where(*where)
        .options(selectinload(Victim.observations))
        .order_by(nulls_last(Victim.acuity.asc()), Victim.found_at, Victim.id)
        .limit(limit)
        .offset(offset)
    )
    return list(session.scalars(query)), total


def victims_needing_triage(
    session: Session, incident_id: str, after_id: int = 0, limit: int = 50
) -> list[Victim]:
    """A page of the victims waiting for triage, by id from ``after_id``: a pass pages through all
    of them (triage/service.py)."""
    query = (
        select(Victim)
        .where(
            Victim.incident_id == incident_id,
            Victim.needs_triage,
            Victim.merged_into_id.is_(None),
            Victim.id > after_id,
        )
        .order_by(Victim.id)
        .options(selectinload(Victim.observations))
        .limit(limit)
    )
    return list(session.scalars(query))


def emit_victim(session: Session, victim: Victim) -> None:
    emit(session, victim.incident_id, EventKind.VICTIM, summary(session, victim).model_dump(mode="json"))


def nearby_candidates(
    session: Session, victim: Victim, radius_m: float, window: timedelta
) -> list[tuple[float, Victim]]:
    """Other live victims within radius_m, seen by a robot within the window of our last sighting,
    that none of our robots has seen (one robot's two encounters are two people). A place where a
    responder found no one, or someone since taken away, is no candidate: whoever a robot finds
    there now is someone new (merged into the transported victim, they would vanish from the board)."""
    if victim.x_m is None or victim.y_m is None:
        return []
    ours = {o.robot_id for o in victim.observations}
    others = session.scalars(
        select(Victim)
        .where(
            Victim.incident_id == victim.incident_id,
            Victim.id != victim.id,
            Victim.merged_into_id.is_(None),
            Victim.x_m.is_not(None),
            Victim.state.not_in(NOT_HERE),
        )
        .options(selectinload(Victim.observations))
    )
    seen_at = _last_seen(victim)
    found = []
    for other in others:
        distance = math.dist((victim.x_m, victim.y_m), (other.x_m or 0.0, other.y_m or 0.0))
        close_in_time = abs(_last_seen(other) - seen_at) <= window
        if distance <= radius_m and close_in_time and not ours & {o.robot_id for o in other.observations}:
            found.append((distance, other))
    return sorted(found, key=lambda pair: pair[0])


def _last_seen(victim: Victim) -> datetime:
    """When a robot last saw this person (not when the hub last changed the row)."""
    return max((o.last_seen_at for o in victim.observations), default=victim.found_at)


def set_responder_state(
    session: Session, victim: Victim, state: VictimState, *, actor: str, note: str | None = None
) -> None:
    if state in PRE_TRIAGE_STATES or state == VictimState.TRIAGED:
        raise ValueError(f"state {state.value!r} is set by triage, not by a responder")
    log_state_change(session, victim, state, actor=actor, note=note)


def reopen(session: Session, victim: Victim, *, actor: str, note: str | None = None) -> None:
    """Undo a responder's mark (a mis-tap, or the person was there after all): back on the route,
    in the state triage left it in."""
    if victim.state not in RESPONDER_STATES:
        raise ValueError(f"victim {victim.id} is {victim.state}: only a responder's mark can be undone")
    waiting = VictimState.TRIAGED if victim.acuity is not None else VictimState.UNASSESSED
    log_state_change(session, victim, waiting, actor=actor, note=note)


def log_state_change(
    session: Session,
    victim: Victim,
    state: VictimState,
    *,
    actor: str,
    note: str | None,
    merge_id: int | None = None,
) -> None:
    now = utc_now()
    session.add(
        StateChangeRecord(
            victim_id=victim.id,
            at=now,
            from_state=victim.state,
            to_state=state,
            actor=actor,
            note=(note or "").strip() or None,
            merge_id=merge_id,
        )
    )
    victim.state = state
    victim.updated_at = now


def state_changes(session: Session, victim_id: int) -> list[StateChangeRecord]:
    query = select(StateChangeRecord).where(StateChangeRecord.victim_id == victim_id)
    return list(session.scalars(query.order_by(StateChangeRecord.at, StateChangeRecord.id)))


def reobserve(session: Session, observation: Observation) -> Victim:
    victim = observation.victim
    session.refresh(victim, attribute_names=["observations"])
    refresh_position(victim)
    return victim
