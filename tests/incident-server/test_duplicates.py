"""Reports that may be one person are offered to a responder, never merged by the hub (both databases)."""

import math
import random
from itertools import combinations

import pytest
from helpers.hub import detection, report
from sqlalchemy import select
from sqlalchemy.orm import Session, sessionmaker

from artemis_hub.database.core import transaction
from artemis_hub.ingest.service import store_batch
from artemis_hub.victim.duplicates import (
    SHOWN_AT_MOST,
    _compare,
    _live_reports,
    _near,
    _Report,
    possible_duplicates,
    possible_pairs,
    reports_too_many_at_most,
)
from artemis_hub.victim.identity import could_be_one_place
from artemis_hub.victim.merge import MergeError, keep_apart, kept_apart_from, kept_apart_pairs, merge
from artemis_hub.victim.models import PossibleDuplicate, Victim, VictimState
from artemis_hub.victim.service import log_state_change
from artemis_shared.messages import RobotMessage

HINT_RADIUS_M = 3.0  # HubSettings.duplicate_hint_radius_m


def _store(factory: sessionmaker[Session], *messages: RobotMessage) -> None:
    with transaction(factory) as session:
        store_batch(session, "inc", list(messages))


def _offered(factory: sessionmaker[Session]) -> dict[int, list[PossibleDuplicate]]:
    """Each live victim's possible duplicates."""
    with factory() as session:
        live = session.scalars(select(Victim).where(Victim.merged_into_id.is_(None)).order_by(Victim.id))
        return {v.id: possible_duplicates(session, v, HINT_RADIUS_M) for v in live}


def _ids(offered: dict[int, list[PossibleDuplicate]]) -> dict[int, list[int]]:
    return {victim: [d.victim_id for d in hints] for victim, hints in offered.items()}


def test_two_robots_that_drifted_apart_are_offered_as_one_person_both_ways(
    session_factory: sessionmaker[Session],
) -> None:
    _store(session_factory, report("r1", "a", 1, 10.0, 10.0, location_uncertainty_m=1.2, age_years=29))
    _store(session_factory, report("r2", "b", 1, 13.5, 10.0, location_uncertainty_m=1.6, age_years=29))
    offered = _offered(session_factory)
    assert _ids(offered) == {1: [2], 2: [1]}  # 3.5 m apart: over the merge radius, so still two victims
    (hint,) = offered[1]
    assert (hint.distance_m, hint.within_m, hint.same_robot, hint.robots) == (3.5, 4.0, False, ["r2"])


def test_two_robots_just_over_the_merge_radius_are_offered_whatever_their_stated_uncertainty(
    session_factory: sessionmaker[Session],
) -> None:
    # The bench's v9: two robots, 2.1 m apart, both told age 29, each sure of itself to 0.5 m.
    _store(session_factory, report("r1", "a", 1, 10.0, 10.0, location_uncertainty_m=0.5, age_years=29))
    _store(session_factory, report("r2", "b", 1, 12.1, 10.0, location_uncertainty_m=0.5, age_years=29))
    assert _ids(_offered(session_factory)) == {1: [2], 2: [1]}


def test_reports_farther_apart_than_the_robots_uncertainty_allows_are_not_offered(
    session_factory: sessionmaker[Session],
) -> None:
    _store(session_factory, report("r1", "a", 1, 10.0, 10.0, location_uncertainty_m=0.3))
    _store(session_factory, report("r2", "b", 1, 13.5, 10.0, location_uncertainty_m=0.4))
    _store(session_factory, detection("r3", "c", 1, 20.0, 10.0), detection("r3", "d", 2, 23.1, 10.0))
    assert _ids(_offered(session_factory)) == {1: [], 2: [], 3: [], 4: []}


def test_a_robot_that_came_back_to_someone_is_offered_as_the_same_person(
    session_factory: sessionmaker[Session],
) -> None:
    _store(session_factory, report("r3", "a", 1, 10.0, 10.0), report("r3", "b", 2, 11.53, 10.0))
    offered = _offered(session_factory)
    assert _ids(offered) == {1: [2], 2: [1]}  # the hub never merges one robot's own encounters
    assert offered[1][0].same_robot


def test_one_robots_uncertainty_shared_by_both_its_reports_does_not_widen_the_offer(
    session_factory: sessionmaker[Session],
) -> None:
    # A bench run: robot-2 reported a 45-year-old, then 3 minutes on a child (no age) 3.6 m away.
    first = report("r2", "a", 1, 29.17, 13.18, location_uncertainty_m=1.61, age_years=45)
    _store(session_factory, first, report("r2", "b", 2, 28.91, 16.79, location_uncertainty_m=2.22))
    assert _ids(_offered(session_factory)) == {1: [], 2: []}
    _store(session_factory, report("r1", "c", 1, 29.0, 20.4, location_uncertainty_m=2.22))
    assert _ids(_offered(session_factory))[3] == [2]  # another robot's 2.22 m: independent, so 6.3 m


def test_ages_that_disagree_are_two_people_and_not_offered(session_factory: sessionmaker[Session]) -> None:
    _store(session_factory, report("r1", "a", 1, 10.0, 10.0, age_years=46))
    _store(session_factory, report("r1", "b", 2, 11.5, 10.0, age_years=58))
    assert _ids(_offered(session_factory)) == {1: [], 2: []}


def test_kept_apart_by_a_responder_is_never_offered_again(session_factory: sessionmaker[Session]) -> None:
    _store(session_factory, report("r1", "a", 1, 10.0, 10.0), report("r1", "b", 2, 11.0, 10.0))
    with transaction(session_factory) as session:
        first, second = session.scalars(select(Victim).order_by(Victim.id)).all()
        record = keep_apart(session, first, second, actor="medic-1", reason="two people side by side")
        assert (record.undone_by, record.undo_reason, record.observation_ids) == (
            "medic-1",
            "two people side by side",
            [],
        )
    assert _ids(_offered(session_factory)) == {1: [], 2: []}
    _store(session_factory, report("r2", "c", 1, 10.2, 10.0))  # a third report, merged into the first
    assert _ids(_offered(session_factory)) == {1: [], 2: []}  # which is still someone else than the second
    with transaction(session_factory) as session, pytest.raises(MergeError, match="already kept apart"):
        first, second = session.scalars(select(Victim).order_by(Victim.id)).all()[:2]
        keep_apart(session, second, first, actor="medic-2", reason="again")


def test_kept_apart_follows_a_report_into_the_victim_it_is_merged_into(
    session_factory: sessionmaker[Session],
) -> None:
    _store(session_factory, report("r1", "a", 1, 10.0, 10.0), report("r1", "x", 2, 11.0, 10.0))  # 1, 2
    _store(session_factory, report("r2", "z", 1, 14.0, 10.0), report("r2", "y", 2, 11.0, 13.0))  # 3, 4
    with transaction(session_factory) as session:
        a, x, z, y = session.scalars(select(Victim).order_by(Victim.id)).all()
        keep_apart(session, a, y, actor="medic-1", reason="two people side by side")
        merge(session, x, y, reason="one person", actor="medic-2")  # merges chain: y into x, x into z
        merge(session, z, x, reason="one person", actor="medic-2")
        assert (kept_apart_from(session, a.id), kept_apart_from(session, z.id)) == ({z.id}, {a.id})
        assert kept_apart_pairs(session, "inc") == {frozenset((a.id, z.id))}
    assert _ids(_offered(session_factory)) == {1: [], 3: []}  # z, now at (12, 11), lies within reach of a
    assert _pairs(session_factory) == []
    with transaction(session_factory) as session, pytest.raises(MergeError, match="already kept apart"):
        keep_apart(
            session, session.get_one(Victim, 3), session.get_one(Victim, 1), actor="medic-1", reason=""
        )


def test_a_victim_cannot_be_kept_apart_from_itself_or_from_a_report_merged_away(
    session_factory: sessionmaker[Session],
) -> None:
    _store(session_factory, detection("r1", "a", 1, 10.0, 10.0), detection("r2", "b", 1, 10.5, 10.0))
    with transaction(session_factory) as session:
        survivor, absorbed = session.scalars(select(Victim).order_by(Victim.id)).all()
        assert absorbed.merged_into_id == survivor.id
        with pytest.raises(MergeError, match="itself"):
            keep_apart(session, survivor, survivor, actor="medic-1", reason="no")
        with pytest.raises(MergeError, match="undo that merge"):
            keep_apart(session, survivor, absorbed, actor="medic-1", reason="no")


def test_someone_taken_away_or_never_there_is_no_duplicate(session_factory: sessionmaker[Session]) -> None:
    _store(session_factory, *(report("r1", f"n{i}", i + 1, 10.0 + i, 10.0) for i in range(3)))
    with transaction(session_factory) as session:
        transported, not_found = session.scalars(select(Victim).where(Victim.id.in_([1, 3]))).all()
        log_state_change(session, transported, VictimState.TRANSPORTED, actor="medic-1", note=None)
        log_state_change(session, not_found, VictimState.NOT_FOUND, actor="medic-1", note=None)
    assert _ids(_offered(session_factory)) == {1: [], 2: [], 3: []}


def test_only_the_nearest_few_are_offered_nearest_first(session_factory: sessionmaker[Session]) -> None:
    offsets = [2.9, 0.4, 1.0, 1.5, 0.7]
    _store(session_factory, report("r1", "a", 1, 10.0, 10.0))
    _store(session_factory, *(report("r1", f"n{i}", 2 + i, 10.0, 10.0 + d) for i, d in enumerate(offsets)))
    first = _offered(session_factory)[1]
    assert [d.distance_m for d in first] == sorted(offsets)[:SHOWN_AT_MOST]


def _pairs(factory: sessionmaker[Session]) -> list[tuple[int, int]]:
    with factory() as session:
        return [p.victim_ids for p in possible_pairs(session, "inc", HINT_RADIUS_M)]


def test_the_incidents_pairs_are_the_victims_own_hints_once_each(
    session_factory: sessionmaker[Session],
) -> None:
    _store(session_factory, report("r1", "a", 1, 10.0, 10.0), report("r1", "b", 2, 11.0, 10.0))  # 1, 2
    _store(session_factory, report("r2", "c", 1, 13.5, 10.0, age_years=30))  # 3: 2.5 m from 2
    _store(session_factory, report("r3", "d", 1, 11.0, 12.6, age_years=70))  # 4: 2.6 m from 2, 3.5 from 3
    _store(session_factory, report("r3", "e", 2, 40.0, 40.0))  # 5: alone
    hints = _ids(_offered(session_factory))
    assert hints == {1: [2, 4], 2: [1, 3, 4], 3: [2], 4: [2, 1], 5: []}
    from_hints = {tuple(sorted((v, o))) for v, others in hints.items() for o in others}
    assert _pairs(session_factory) == [(1, 2), (2, 3), (2, 4), (1, 4)]
    assert set(_pairs(session_factory)) == from_hints
    with transaction(session_factory) as session:
        two, three = session.scalars(select(Victim).where(Victim.id.in_([2, 3])).order_by(Victim.id)).all()
        keep_apart(session, three, two, actor="medic-1", reason="two people")
    assert _pairs(session_factory) == [(1, 2), (2, 4), (1, 4)]


def test_a_count_can_say_how_many_reports_would_go_if_every_pair_were_one_person() -> None:
    assert reports_too_many_at_most([]) == 0
    assert reports_too_many_at_most([(1, 2)]) == 1
    assert reports_too_many_at_most([(1, 2), (2, 3), (1, 3)]) == 2  # three reports, one person at fewest
    assert reports_too_many_at_most([(1, 2), (3, 4), (4, 5)]) == 3  # two people from five reports


def test_the_incidents_pairs_miss_none_of_the_victims_own_hints_on_a_crowded_site(
    session_factory: sessionmaker[Session], monkeypatch: pytest.MonkeyPatch
) -> None:
    """The incident's pairs come from a grid, each victim's hints from a box around it: neither
    misses a pair that comparing every report with every other finds."""
    rng = random.Random(7)
    messages = [
        report(
            f"r{rng.randint(1, 3)}",
            f"p{i}",
            i + 1,
            rng.uniform(0, 25),
            rng.uniform(0, 25),
            location_uncertainty_m=rng.choice([None, 0.3, 1.0, 2.5]),
            age_years=rng.choice([None, 20, 45, 80]),
        )
        for i in range(60)
    ]
    _store(session_factory, *messages)
    monkeypatch.setattr("artemis_hub.victim.duplicates.SHOWN_AT_MOST", 1000)
    from_hints = {
        tuple(sorted((v, o))) for v, others in _ids(_offered(session_factory)).items() for o in others
    }
    with session_factory() as session:
        everyone = _live_reports(session, "inc")  # read as columns, as the pairs and hints read them
        live = session.scalars(select(Victim).where(Victim.merged_into_id.is_(None)).order_by(Victim.id))
        assert everyone == [_Report.of(v) for v in live]  # ... which say what the victims say
    all_against_all = {(a.id, b.id) for a, b in combinations(everyone, 2) if _compare(a, b, HINT_RADIUS_M)}
    assert len(from_hints) > 10
    assert sorted(_pairs(session_factory)) == sorted(from_hints) == sorted(all_against_all)


def test_the_grid_pairs_every_two_reports_close_enough_to_be_offered_once() -> None:
    rng = random.Random(3)
    reports = [
        _Report(
            id=i,
            x_m=rng.uniform(-20, 20),  # a robot's reckoning may put someone outside the site
            y_m=rng.uniform(-20, 20),
            sigma_m=rng.choice([None, 0.5, 2.0]),
            robots=frozenset({"r1"}),
            ages=(),
            acuity=None,
        )
        for i in range(300)
    ]
    reach = could_be_one_place(2.0, 2.0, HINT_RADIUS_M)  # the farthest any two may be offered at
    near = [frozenset((a.id, b.id)) for a, b in _near(reports, HINT_RADIUS_M)]
    close = {frozenset((a.id, b.id)) for a, b in combinations(reports, 2) if _distance(a, b) <= reach}
    assert len(close) > 100
    assert close <= set(near)
    assert len(near) == len(set(near))  # and none twice


def _distance(a: _Report, b: _Report) -> float:
    return math.dist((a.x_m, a.y_m), (b.x_m, b.y_m))
