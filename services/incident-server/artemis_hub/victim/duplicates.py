"""Reports that may be one person, for a responder to judge: the hub shows them and merges none.

The hub merges on its own only what is nearly certain (two robots, within the merge radius, close in
time, no answers that disagree). A drifted robot puts the same person farther off than that, and one
robot that reaches a person again makes a second report the hub never folds into its first. Either
way the list shows one person twice and the casualty count is one too high, so the responder who
gets there is asked: the same person (merge) or two people (kept apart, never asked again).
"""

import math
from collections.abc import Iterable, Iterator
from dataclasses import dataclass

from sqlalchemy import select
from sqlalchemy.orm import Session, selectinload

from artemis_hub.victim.identity import could_be_one_place, stated_ages, why_two_people
from artemis_hub.victim.merge import kept_apart_from, kept_apart_pairs
from artemis_hub.victim.models import DuplicatePair, PossibleDuplicate, Victim, VictimState
from artemis_hub.victim.service import location_uncertainty_m

SHOWN_AT_MOST = 3
# Gone from the site, or never there: whoever a robot reports at that place now is someone else.
_NOT_HERE = (VictimState.TRANSPORTED, VictimState.NOT_FOUND)


@dataclass(frozen=True)
class _Report:
    """What the comparison needs of one live victim, read once."""

    id: int
    x_m: float
    y_m: float
    sigma_m: float | None
    robots: frozenset[str]
    ages: tuple[float, ...]
    acuity: int | None

    @classmethod
    def of(cls, victim: Victim) -> "_Report":
        return cls(
            id=victim.id,
            x_m=victim.x_m or 0.0,
            y_m=victim.y_m or 0.0,
            sigma_m=location_uncertainty_m(victim),
            robots=frozenset(o.robot_id for o in victim.observations),
            ages=tuple(stated_ages(o.report for o in victim.observations)),
            acuity=victim.acuity,
        )


@dataclass(frozen=True)
class _Match:
    distance_m: float
    within_m: float
    same_robot: bool


def possible_duplicates(session: Session, victim: Victim, floor_m: float) -> list[PossibleDuplicate]:
    """Other live victims close enough to be this one by the robots' own uncertainty, nearest first;
    none a responder or the hub has kept apart from it, none whose age disagrees."""
    if victim.merged_into_id is not None or victim.x_m is None or victim.y_m is None:
        return []
    if victim.state in _NOT_HERE:
        return []
    apart = kept_apart_from(session, victim.id)
    here = _Report.of(victim)
    found = []
    for there in (_Report.of(v) for v in _live(session, victim.incident_id) if v.id != victim.id):
        if there.id not in apart and (hit := _compare(here, there, floor_m)):
            found.append(_hint(there, hit))
    return sorted(found, key=lambda d: d.distance_m)[:SHOWN_AT_MOST]


def possible_pairs(session: Session, incident_id: str, floor_m: float) -> list[DuplicatePair]:
    """Every pair of live victims of the incident that may be one person, nearest first (the list's
    flags: one pass over the incident, not one query per victim)."""
    reports = [_Report.of(v) for v in _live(session, incident_id)]
    apart = kept_apart_pairs(session, incident_id)
    pairs = []
    for a, b in _near_in_x(reports, floor_m):
        a, b = sorted((a, b), key=lambda r: r.id)
        if frozenset((a.id, b.id)) not in apart and (hit := _compare(a, b, floor_m)):
            pairs.append(
                DuplicatePair(
                    victim_ids=(a.id, b.id),
                    distance_m=hit.distance_m,
                    within_m=hit.within_m,
                    same_robot=hit.same_robot,
                )
            )
    return sorted(pairs, key=lambda p: (p.distance_m, p.victim_ids))


def _near_in_x(reports: list[_Report], floor_m: float) -> Iterator[tuple[_Report, _Report]]:
    """The pairs no farther apart along x than any pair may be offered at (a sweep over x), so a
    large incident is not compared all against all."""
    sigmas = [r.sigma_m or 0.0 for r in reports]
    reach = could_be_one_place(max(sigmas, default=0.0), max(sigmas, default=0.0), floor_m)
    by_x = sorted(reports, key=lambda r: r.x_m)
    for i, a in enumerate(by_x):
        for b in by_x[i + 1 :]:
            if b.x_m - a.x_m > reach:
                break
            yield a, b


def reports_too_many_at_most(pairs: Iterable[tuple[int, int]]) -> int:
    """How many reports would go if every pair offered were one person: the reports in pairs, less
    the people they would make (connected groups), so a count can say "as few as"."""
    group: dict[int, int] = {}

    def root(node: int) -> int:
        while group.setdefault(node, node) != node:
            node = group[node]
        return node

    for a, b in pairs:
        group[root(a)] = root(b)
    return len(group) - len({root(node) for node in group})


def _live(session: Session, incident_id: str) -> list[Victim]:
    query = (
        select(Victim)
        .where(
            Victim.incident_id == incident_id,
            Victim.merged_into_id.is_(None),
            Victim.x_m.is_not(None),
            Victim.y_m.is_not(None),
            Victim.state.not_in([s.value for s in _NOT_HERE]),
        )
        .options(selectinload(Victim.observations))
    )
    return list(session.scalars(query))


def _compare(here: _Report, there: _Report, floor_m: float) -> _Match | None:
    distance = math.dist((here.x_m, here.y_m), (there.x_m, there.y_m))
    one_robot = len(here.robots) == 1 and here.robots == there.robots  # one reckoning: shared errors
    within = could_be_one_place(here.sigma_m, there.sigma_m, floor_m, one_reckoning=one_robot)
    if distance > within or why_two_people(here.ages, there.ages) is not None:
        return None
    return _Match(round(distance, 2), round(within, 2), same_robot=bool(here.robots & there.robots))


def _hint(there: _Report, hit: _Match) -> PossibleDuplicate:
    return PossibleDuplicate(
        victim_id=there.id,
        distance_m=hit.distance_m,
        within_m=hit.within_m,
        same_robot=hit.same_robot,
        acuity=there.acuity,
        robots=sorted(there.robots),
    )
