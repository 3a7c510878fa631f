"""Merges, splits and undos in any order, on both databases: never a victim with no reports, and a
report split off stays where the split put it until a responder moves it again."""

import uuid
from datetime import UTC, datetime, timedelta

import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st
from sqlalchemy import select
from sqlalchemy.orm import Session, sessionmaker

from artemis_hub.database.core import transaction
from artemis_hub.incident.service import casualty_count
from artemis_hub.observation.models import Observation
from artemis_hub.victim.merge import MergeError, merge, split_observation, undo_merge
from artemis_hub.victim.models import Merge, Victim

T0 = datetime(2026, 1, 1, tzinfo=UTC)
ACTOR = "medic-1"

# (action, i, j): merge another live victim into live victim i; split report j off the i-th victim
# with two or more; undo the i-th merge a responder could undo.
Step = tuple[str, int, int]


def _people(
    factory: sessionmaker[Session], incident_id: str, count: int, apart: timedelta = timedelta(0)
) -> None:
    """count victims, one robot's report each, far apart: nothing merges unless a step says so. The
    n-th is found n times ``apart`` after the first."""
    with transaction(factory) as session:
        for n in range(count):
            at = T0 + n * apart
            victim = Victim(incident_id=incident_id, found_at=at, updated_at=at, x_m=100.0 * n, y_m=0.0)
            session.add(victim)
            session.flush()
            session.add(
                Observation(
                    incident_id=incident_id,
                    robot_id=f"r{n}",
                    encounter_id=f"r{n}-a",
                    victim_id=victim.id,
                    first_seen_at=at,
                    last_seen_at=at,
                    x_m=100.0 * n,
                    y_m=0.0,
                )
            )


def _holders(factory: sessionmaker[Session], incident_id: str) -> dict[int, int]:
    with factory() as session:
        rows = session.execute(
            select(Observation.id, Observation.victim_id).where(Observation.incident_id == incident_id)
        )
        return {observation: victim for observation, victim in rows}


def _live(session: Session, incident_id: str) -> list[Victim]:
    query = select(Victim).where(Victim.incident_id == incident_id, Victim.merged_into_id.is_(None))
    return list(session.scalars(query.order_by(Victim.id)))


def _active(session: Session, incident_id: str) -> list[Merge]:
    """The merges a responder can undo: into a live victim (the API acts on nothing merged away)."""
    live = [v.id for v in _live(session, incident_id)]
    query = select(Merge).where(
        Merge.incident_id == incident_id, Merge.undone_at.is_(None), Merge.survivor_id.in_(live)
    )
    return list(session.scalars(query.order_by(Merge.id)))


def _apply(session: Session, incident_id: str, step: Step) -> tuple[int, int] | None:
    """Do one step; return the (from, to) victims it may move reports between, or None if it cannot
    be done (one victim left to merge, none with two reports to split, no merge to undo)."""
    action, i, j = step
    live = _live(session, incident_id)
    if action == "merge" and len(live) > 1:
        survivor = live[i % len(live)]
        absorbed = live[(i + 1 + j % (len(live) - 1)) % len(live)]  # any other: never itself
        merge(session, survivor, absorbed, reason="same person", actor=ACTOR)
        return absorbed.id, survivor.id
    several = [v for v in live if len(v.observations) > 1]
    if action == "split" and several:
        victim = several[i % len(several)]
        observation = victim.observations[j % len(victim.observations)]
        twin = split_observation(session, victim, observation.id, actor=ACTOR, reason="two people")
        return victim.id, twin.id
    records = _active(session, incident_id)
    if action == "undo" and records:
        record = records[i % len(records)]
        undo_merge(session, record, actor=ACTOR, reason="not the same")
        return record.survivor_id, record.absorbed_id
    return None


def _check(factory: sessionmaker[Session], incident_id: str, reports: int) -> None:
    """Every report with exactly one live victim, every live victim with a report, and counted once."""
    holders = _holders(factory, incident_id)
    with factory() as session:
        live = {v.id for v in _live(session, incident_id)}
        people = casualty_count(session, incident_id, hint_radius_m=3.0).people
    assert len(holders) == reports
    assert set(holders.values()) == live, "a live victim with no report, or a report in one merged away"
    assert people == len(live)


def _run(factory: sessionmaker[Session], steps: list[Step], count: int = 4) -> None:
    incident_id = f"inc-{uuid.uuid4().hex[:8]}"
    _people(factory, incident_id, count)
    for step in steps:
        before = _holders(factory, incident_id)
        try:
            with transaction(factory) as session:
                moved = _apply(session, incident_id, step)
        except MergeError:
            moved = None  # refused: nothing may have changed
        after = _holders(factory, incident_id)
        changed = {o: (before[o], after[o]) for o in before if before[o] != after[o]}
        if moved is None:
            assert not changed, step
        else:
            assert changed and all(pair == moved for pair in changed.values()), (step, changed)
        _check(factory, incident_id, count)


STEPS = st.lists(
    st.tuples(st.sampled_from(["merge", "split", "undo", "undo"]), st.integers(0, 5), st.integers(0, 5)),
    max_size=12,
)


# B (1) into A (0), A into Z (2); B's report split off Z; then both merges undone, outermost first.
CHAIN = [("merge", 0, 0), ("merge", 1, 1), ("split", 0, 1), ("undo", 0, 0), ("undo", 0, 0)]
# B into A; A's own report split off; undoing the merge would leave A with nothing.
OWN_SPLIT_OFF = [("merge", 0, 0), ("split", 0, 0), ("undo", 0, 0)]


@pytest.mark.parametrize("steps", [CHAIN, OWN_SPLIT_OFF], ids=["chain", "own-split-off"])
def test_undoing_merges_after_a_split_leaves_no_empty_victim(
    session_factory: sessionmaker[Session], steps: list[Step]
) -> None:
    _run(session_factory, steps)


def test_a_report_split_off_a_chain_of_merges_stays_with_the_victim_it_was_split_into(
    session_factory: sessionmaker[Session],
) -> None:
    incident_id = "inc"
    _people(session_factory, incident_id, 3)
    with transaction(session_factory) as session:
        a, b, z = _live(session, incident_id)
        first = merge(session, a, b, reason="same person", actor=ACTOR)
        second = merge(session, z, a, reason="same person", actor=ACTOR)
        o_b = next(o for o in z.observations if o.robot_id == "r1")
        twin = split_observation(session, z, o_b.id, actor=ACTOR, reason="two people, one under the car")
        undo_merge(session, second, actor=ACTOR, reason="not the same")
        # the merge of B into A brought in only the report now split off: the split closed it
        assert (first.undone_by, first.undo_reason) == (ACTOR, "two people, one under the car")
        with pytest.raises(MergeError, match="already undone"):
            undo_merge(session, first, actor=ACTOR, reason="not the same")
        assert [o.robot_id for o in twin.observations] == ["r1"]
        assert [o.robot_id for o in a.observations] == ["r0"]


@settings(
    max_examples=25,
    deadline=None,
    database=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture],  # each example has its own incident
)
@given(steps=STEPS)
@example(steps=CHAIN)
@example(steps=OWN_SPLIT_OFF)
def test_any_merges_splits_and_undos_keep_every_report_with_one_live_victim(
    session_factory: sessionmaker[Session], steps: list[Step]
) -> None:
    _run(session_factory, steps)


def _found_at(factory: sessionmaker[Session], incident_id: str) -> list[datetime]:
    with factory() as session:
        return [v.found_at for v in _live(session, incident_id)]


def test_undoing_a_merge_gives_each_victim_back_the_time_its_own_reports_were_found(
    session_factory: sessionmaker[Session],
) -> None:
    _people(session_factory, "inc", 2, apart=timedelta(minutes=10))
    with transaction(session_factory) as session:
        early, late = _live(session, "inc")
        record = merge(session, late, early, reason="same person", actor=ACTOR)
        assert late.found_at == T0  # the person was found when the first robot found them
    with transaction(session_factory) as session:
        undo_merge(session, session.get_one(Merge, record.id), actor=ACTOR, reason="not the same")
    # two people: the later find was never found at the earlier one's time (the list's order)
    assert _found_at(session_factory, "inc") == [T0, T0 + timedelta(minutes=10)]


def test_splitting_off_the_earliest_report_gives_the_victim_the_time_of_its_own_find(
    session_factory: sessionmaker[Session],
) -> None:
    _people(session_factory, "inc", 2, apart=timedelta(minutes=10))
    with transaction(session_factory) as session:
        early, late = _live(session, "inc")
        merge(session, late, early, reason="same person", actor=ACTOR)
        (first,) = [o for o in late.observations if o.robot_id == "r0"]
        split_observation(session, late, first.id, actor=ACTOR, reason="two people")
    found = _found_at(session_factory, "inc")
    assert sorted(found) == [T0, T0 + timedelta(minutes=10)], found


def test_undoing_a_merge_leaves_a_victim_no_robot_placed_where_the_other_one_lies(
    session_factory: sessionmaker[Session],
) -> None:
    _people(session_factory, "inc", 2)
    with transaction(session_factory) as session:
        placed, unplaced = _live(session, "inc")
        # a wearable's vitals only: no robot said where this one is
        unplaced.x_m = unplaced.y_m = unplaced.observations[0].x_m = unplaced.observations[0].y_m = None
        record = merge(session, unplaced, placed, reason="same person", actor=ACTOR)
        assert (unplaced.x_m, unplaced.y_m) == (0.0, 0.0)
    with transaction(session_factory) as session:
        undo_merge(session, session.get_one(Merge, record.id), actor=ACTOR, reason="not the same")
    with session_factory() as session:
        # else the map, the route and the duplicate hints put them both at the other's place
        assert [(v.x_m, v.y_m) for v in _live(session, "inc")] == [(0.0, 0.0), (None, None)]
