"""One person, two robots: folding victims together, and undoing it when a responder says so.

A merge moves observations (the acuity history and the responders' marks stay with each victim id),
and the survivor takes the absorbed victim's responder judgement (carry.py), so an undo puts back
exactly what was moved and carried.
"""

from collections.abc import Iterable
from datetime import datetime, timedelta

from sqlalchemy import or_, select
from sqlalchemy.orm import Session

from artemis_hub.auth.service import HUB_ACTOR
from artemis_hub.event.models import EventKind
from artemis_hub.event.service import emit
from artemis_hub.observation.models import Observation
from artemis_hub.victim.carry import carry_judgement, recarry, revert_carry
from artemis_hub.victim.identity import stated_ages, why_two_people
from artemis_hub.victim.models import Merge, Victim, VictimState
from artemis_hub.victim.service import (
    emit_victim,
    inputs_changed,
    nearby_candidates,
    refresh_found_at,
    refresh_position,
)
from artemis_shared.timeutil import utc_now


class MergeError(ValueError):
    pass


def kept_apart_from(session: Session, victim_id: int) -> set[int]:
    """The victims a responder (or the hub, by the ages given) said are not this one: a merge of the
    two undone, a report split off, or kept apart outright. Never merged or offered as one again.

    Such a judgement is about people, so it follows each report into whatever victim holds it now:
    kept apart from X, and X merged into Z, is kept apart from Z."""
    incident_id = session.scalar(select(Victim.incident_id).where(Victim.id == victim_id))
    part_of = _merged_into(session, incident_id)
    members = {v for v in part_of if _holder(part_of, v) == victim_id} | {victim_id}
    rows = session.execute(
        select(Merge.survivor_id, Merge.absorbed_id).where(
            Merge.undone_at.is_not(None),
            or_(Merge.survivor_id.in_(members), Merge.absorbed_id.in_(members)),
        )
    )
    others = {_holder(part_of, b if a in members else a) for a, b in rows}
    return others - {victim_id}  # a responder may later merge a pair once kept apart: their call


def kept_apart_pairs(session: Session, incident_id: str) -> set[frozenset[int]]:
    """Every pair of live victims kept apart in the incident (kept_apart_from, for all at once)."""
    part_of = _merged_into(session, incident_id)
    rows = session.execute(
        select(Merge.survivor_id, Merge.absorbed_id).where(
            Merge.incident_id == incident_id, Merge.undone_at.is_not(None)
        )
    )
    pairs = (frozenset((_holder(part_of, a), _holder(part_of, b))) for a, b in rows)
    return {pair for pair in pairs if len(pair) == 2}


def _merged_into(session: Session, incident_id: str | None) -> dict[int, int]:
    rows = session.execute(
        select(Victim.id, Victim.merged_into_id).where(
            Victim.incident_id == incident_id, Victim.merged_into_id.is_not(None)
        )
    )
    return {victim_id: into for victim_id, into in rows if into is not None}


def _holder(part_of: dict[int, int], victim_id: int) -> int:
    """The live victim that holds a report now: merges chain (Y into X, then X into Z)."""
    while victim_id in part_of:
        victim_id = part_of[victim_id]
    return victim_id


def auto_merge(session: Session, victim: Victim, radius_m: float, window: timedelta) -> Victim:
    """Fold victim into the nearest earlier report of the same person by another robot, if any."""
    candidates = nearby_candidates(session, victim, radius_m, window)
    apart = kept_apart_from(session, victim.id) if candidates else set()  # ingest's hot path: no query
    for distance, other in candidates:
        if other.id in apart or _why_two_people(victim.observations, other.observations):
            continue
        survivor, absorbed = sorted((victim, other), key=lambda v: (v.found_at, v.id))
        merge(
            session,
            survivor,
            absorbed,
            reason=f"auto: {distance:.1f} m apart, different robots",
            actor=HUB_ACTOR,
        )
        return survivor
    return victim


def separate_two_people(session: Session, victim: Victim) -> list[Victim]:
    """Undo the hub's own merges into victim that its reports now contradict (an age given after the
    merge, say); the victims set apart again. A responder's merge is the responder's call: kept."""
    freed = []
    for record in _active_merges_into(session, victim.id, actor=HUB_ACTOR):
        moved = [o for o in victim.observations if o.id in record.observation_ids]
        rest = [o for o in victim.observations if o.id not in record.observation_ids]
        reason = _why_two_people(moved, rest) if moved and rest else None  # else undo_merge refuses
        if reason:
            freed.append(undo_merge(session, record, actor=HUB_ACTOR, reason=f"{reason}: two people")[1])
            session.refresh(victim, attribute_names=["observations"])
    return freed


def _why_two_people(here: Iterable[Observation], there: Iterable[Observation]) -> str | None:
    return why_two_people(stated_ages(o.report for o in here), stated_ages(o.report for o in there))


def _active_merges_into(session: Session, victim_id: int, *, actor: str | None = None) -> list[Merge]:
    query = select(Merge).where(Merge.survivor_id == victim_id, Merge.undone_at.is_(None))
    if actor is not None:
        query = query.where(Merge.actor == actor)
    return list(session.scalars(query.order_by(Merge.id.desc())))


def merge(session: Session, survivor: Victim, absorbed: Victim, *, reason: str, actor: str) -> Merge:
    if (
        survivor.id == absorbed.id
        or absorbed.merged_into_id is not None
        or survivor.merged_into_id is not None
    ):
        raise MergeError("both victims must be distinct and not already merged away")
    moved = [o.id for o in absorbed.observations]
    for observation in list(absorbed.observations):
        observation.victim_id = survivor.id
    session.flush()
    session.expire(survivor, ["observations"])
    session.expire(absorbed, ["observations"])
    absorbed.merged_into_id = survivor.id
    record = Merge(
        incident_id=survivor.incident_id,
        survivor_id=survivor.id,
        absorbed_id=absorbed.id,
        observation_ids=moved,
        reason=reason,
        actor=actor,
        at=utc_now(),
    )
    session.add(record)
    session.flush()
    carry_judgement(session, survivor, absorbed, record)
    _after_change(session, survivor, absorbed)
    emit(
        session,
        survivor.incident_id,
        EventKind.MERGE,
        {"survivor_id": survivor.id, "absorbed_id": absorbed.id, "reason": reason, "undone": False},
    )
    return record


def undo_merge(
    session: Session, record: Merge, *, actor: str, reason: str | None = None
) -> tuple[Victim, Victim]:
    if record.undone_at is not None:
        raise MergeError(f"merge {record.id} was already undone")
    survivor, absorbed = (
        session.get_one(Victim, record.survivor_id),
        session.get_one(Victim, record.absorbed_id),
    )
    for observation in _still_held(survivor, record):
        observation.victim_id = absorbed.id
    session.flush()
    session.expire(survivor, ["observations"])
    session.expire(absorbed, ["observations"])
    absorbed.merged_into_id = None
    record.undone_at, record.undone_by, record.undo_reason = utc_now(), actor, reason
    revert_carry(session, survivor, record, actor=actor)
    _after_change(session, survivor, absorbed)
    emit(
        session,
        survivor.incident_id,
        EventKind.MERGE,
        {
            "survivor_id": survivor.id,
            "absorbed_id": absorbed.id,
            "reason": record.reason,
            "undone": True,
            "undo_reason": reason,
        },
    )
    return survivor, absorbed


def _still_held(survivor: Victim, record: Merge) -> list[Observation]:
    """What the merge brought in that the survivor holds now: a report split off since is someone
    else's and stays where the split put it. Refused if the undo would leave either victim empty."""
    held = [o for o in survivor.observations if o.id in record.observation_ids]
    if not held:
        raise MergeError(f"nothing merge {record.id} brought in is left in victim {survivor.id}")
    if len(held) == len(survivor.observations):
        raise MergeError(
            f"victim {survivor.id} holds only what merge {record.id} brought in (its own reports were"
            " split off): undoing it would leave no one"
        )
    return held


def split_observation(
    session: Session, victim: Victim, observation_id: int, *, actor: str, reason: str | None = None
) -> Victim:
    """Move one observation of a victim to another victim (two people, reported as one): the victim
    it was the only report of, if merges brought it in, else a new one."""
    observation = next((o for o in victim.observations if o.id == observation_id), None)
    if observation is None:
        raise MergeError(f"observation {observation_id} is not part of victim {victim.id}")
    if len(victim.observations) < 2:
        raise MergeError("a victim with one observation cannot be split")
    now = utc_now()
    twin = _forget_in_merges(session, victim, observation_id, actor, now, reason) or _new_victim(
        session, victim, observation, now
    )
    twin.merged_into_id = None
    observation.victim_id = twin.id
    session.flush()
    session.expire(victim, ["observations"])
    session.add(_kept_apart_record(victim, twin, [observation_id], f"split by {actor}", actor, reason, now))
    _after_change(session, victim, twin)
    return twin


def _new_victim(session: Session, victim: Victim, observation: Observation, now: datetime) -> Victim:
    twin = Victim(
        incident_id=victim.incident_id,
        state=VictimState.UNASSESSED,  # someone else: not the person a responder reached or triaged
        found_at=observation.first_seen_at,
        updated_at=now,
        needs_triage=True,
        inputs_version=0,
    )
    session.add(twin)
    session.flush()
    return twin


def keep_apart(session: Session, victim: Victim, other: Victim, *, actor: str, reason: str) -> Merge:
    """Two reports a responder says are two people: recorded as a merge undone at once, as a split
    is, so nothing moves and the two are never merged or offered as one person again."""
    if victim.id == other.id:
        raise MergeError("a victim cannot be kept apart from itself")
    if other.merged_into_id is not None:
        raise MergeError(f"victim {other.id} is merged into victim {other.merged_into_id}: undo that merge")
    if other.id in kept_apart_from(session, victim.id):
        raise MergeError(f"victims {victim.id} and {other.id} are already kept apart")
    now = utc_now()
    record = _kept_apart_record(victim, other, [], f"kept apart by {actor}", actor, reason, now)
    session.add(record)
    session.flush()
    emit(
        session,
        victim.incident_id,
        EventKind.MERGE,
        {"survivor_id": victim.id, "absorbed_id": other.id, "reason": record.reason, "undone": True},
    )
    for changed in (victim, other):
        changed.updated_at = now
        emit_victim(session, changed)
    return record


def _kept_apart_record(
    victim: Victim,
    other: Victim,
    moved: list[int],
    how: str,
    actor: str,
    reason: str | None,
    now: datetime,
) -> Merge:
    """A merge undone the moment it is made: the pair is never merged, nor offered as one, again."""
    return Merge(
        incident_id=victim.incident_id,
        survivor_id=victim.id,
        absorbed_id=other.id,
        observation_ids=moved,
        reason=how,
        actor=actor,
        at=now,
        undone_at=now,
        undone_by=actor,
        undo_reason=reason,
    )


def _forget_in_merges(
    session: Session, victim: Victim, observation_id: int, actor: str, now: datetime, reason: str | None
) -> Victim | None:
    """A split-off observation leaves the merges that brought it in, down the whole chain (B into A,
    then A into Z: both), so no later undo takes it from the victim it was split into. An emptied
    merge is done, as if undone: what it carried (B's "deceased", say) is neither its survivor's nor,
    carried on up the chain, Z's. Returns the victim whose only report it was (B), to hold it again
    with the judgement a responder made of it."""
    chain = _merges_that_brought(session, victim.id, observation_id)
    for record in chain:
        record.observation_ids = [i for i in record.observation_ids if i != observation_id]
    for record in reversed(chain):  # from B up: each carry came from the victim below
        survivor = session.get_one(Victim, record.survivor_id)
        if record.observation_ids:
            recarry(session, survivor, session.get_one(Victim, record.absorbed_id), record, actor=actor)
        else:
            record.undone_at, record.undone_by, record.undo_reason = now, actor, reason
            revert_carry(session, survivor, record, actor=actor)
    emptied = bool(chain) and not chain[-1].observation_ids
    return session.get_one(Victim, chain[-1].absorbed_id) if emptied else None


def _merges_that_brought(session: Session, victim_id: int, observation_id: int) -> list[Merge]:
    """The merges in force that brought an observation into a victim, the last one first."""
    chain: list[Merge] = []
    into: int | None = victim_id
    while into is not None:
        record = next(
            (r for r in _active_merges_into(session, into) if observation_id in r.observation_ids), None
        )
        if record is not None:
            chain.append(record)
        into = record.absorbed_id if record is not None else None
    return chain


def _after_change(session: Session, *victims: Victim) -> None:
    for victim in victims:
        session.refresh(victim, attribute_names=["observations"])
        refresh_position(victim)
        refresh_found_at(victim)
        if victim.merged_into_id is None:
            inputs_changed(victim)  # the inputs are now the union of other observations: triage again
        victim.updated_at = utc_now()
        emit_victim(session, victim)
