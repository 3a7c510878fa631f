"""Reports that may be one person, for a responder to judge: the hub shows them and merges none.

The hub merges on its own only what is nearly certain (two robots, within the merge radius, close in
time, no answers that disagree). A drifted robot puts the same person farther off than that, and one
robot that reaches a person again makes a second report the hub never folds into its first. Either
way the list shows one person twice and the casualty count is one too high, so the responder who
gets there is asked: the same person (merge) or two people (kept apart, never asked again).
"""

import math
from collections import defaultdict
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass
from itertools import combinations, groupby, product
from typing import Any

from sqlalchemy import ColumnElement, Row, func, select
from sqlalchemy.orm import Session

from artemis_hub.observation.models import Observation
from artemis_hub.victim.identity import could_be_one_place, stated_ages, why_two_people
from artemis_hub.victim.merge import kept_apart_from, kept_apart_pairs
from artemis_hub.victim.models import NOT_HERE, DuplicatePair, PossibleDuplicate, Victim
from artemis_hub.victim.service import combined_uncertainty_m, location_uncertainty_m

SHOWN_AT_MOST = 3
# The grid cells beside a cell that come after it, so each pair of neighbouring cells is paired once.
_HALF_OF_THE_NEIGHBOURS = ((1, -1), (1, 0), (1, 1), (0, 1))
_STATED_SIGMA = Observation.report["location_uncertainty_m"].as_float()  # the report's own guess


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

    @classmethod
    def of_rows(cls, rows: Sequence[Row[*tuple[Any, ...]]]) -> "_Report":
        """From _live_reports' rows: one per observation, each with its victim's columns (an outer
        join: a victim with no observation has one row, its observation's columns None)."""
        first = rows[0]
        seen = [row for row in rows if row.robot_id is not None]
        placed = [row for row in seen if row.placed]
        return cls(
            id=first.victim_id,
            x_m=first.x_m or 0.0,
            y_m=first.y_m or 0.0,
            sigma_m=combined_uncertainty_m(
                [r.sigma_m if r.position_source == "report" else None for r in placed]
            ),
            robots=frozenset(row.robot_id for row in seen),
            ages=tuple(row.age_years for row in seen if row.age_years is not None),
            acuity=first.acuity,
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
    if victim.state in NOT_HERE:
        return []
    apart = kept_apart_from(session, victim.id)
    here = _Report.of(victim)
    reach = could_be_one_place(here.sigma_m, _largest_guess(session, victim.incident_id), floor_m)
    found = []
    for there in _live_reports(session, victim.incident_id, around=(here.x_m, here.y_m, reach)):
        if there.id != victim.id and there.id not in apart and (hit := _compare(here, there, floor_m)):
            found.append(_hint(there, hit))
    return sorted(found, key=lambda d: d.distance_m)[:SHOWN_AT_MOST]


def possible_pairs(session: Session, incident_id: str, floor_m: float) -> list[DuplicatePair]:
    """Every pair of live victims of the incident that may be one person, nearest first (the list's
    flags: one pass over the incident, not one query per victim)."""
    reports = _live_reports(session, incident_id)
    apart = kept_apart_pairs(session, incident_id)
    pairs = []
    for a, b in _near(reports, floor_m):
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


def _near(reports: list[_Report], floor_m: float) -> Iterator[tuple[_Report, _Report]]:
    """The pairs in one cell, or in two neighbouring cells, of a grid as wide as the farthest any
    pair may be offered at: so a large incident is not compared all against all."""
    largest = max((r.sigma_m or 0.0 for r in reports), default=0.0)
    cell_m = max(could_be_one_place(largest, largest, floor_m), 0.01)  # a floor of 0 is allowed
    cells: defaultdict[tuple[int, int], list[_Report]] = defaultdict(list)
    for report in reports:
        cells[(math.floor(report.x_m / cell_m), math.floor(report.y_m / cell_m))].append(report)
    for (col, row), here in cells.items():
        yield from combinations(here, 2)
        for d_col, d_row in _HALF_OF_THE_NEIGHBOURS:
            yield from product(here, cells.get((col + d_col, row + d_row), ()))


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


def _live_reports(
    session: Session, incident_id: str, *, around: tuple[float, float, float] | None = None
) -> list[_Report]:
    """The live victims of the incident (within ``around``'s (x, y, reach) box if given), read as
    columns: the comparison needs a few fields of each report, not the reports themselves."""
    query = (
        select(
            Victim.id.label("victim_id"),
            Victim.x_m,
            Victim.y_m,
            Victim.acuity,
            Observation.robot_id,
            (Observation.x_m.is_not(None) & Observation.y_m.is_not(None)).label("placed"),
            Observation.position_source,
            Observation.report["age_years"].as_float().label("age_years"),
            _STATED_SIGMA.label("sigma_m"),
        )
        .outerjoin(Observation, Observation.victim_id == Victim.id)
        .where(*_is_live(incident_id))
        .order_by(Victim.id)
    )
    if around is not None:
        x_m, y_m, reach_m = around
        query = query.where(Victim.x_m.between(x_m - reach_m, x_m + reach_m))
        query = query.where(Victim.y_m.between(y_m - reach_m, y_m + reach_m))
    rows = session.execute(query)
    return [_Report.of_rows(list(group)) for _id, group in groupby(rows, key=lambda row: row.victim_id)]


def _largest_guess(session: Session, incident_id: str) -> float | None:
    """The largest 1-sigma any report of a live victim states: no victim's own is larger."""
    query = select(func.max(_STATED_SIGMA)).join(Victim, Observation.victim_id == Victim.id)
    largest = session.scalar(query.where(*_is_live(incident_id), Observation.position_source == "report"))
    return None if largest is None else float(largest)


def _is_live(incident_id: str) -> tuple[ColumnElement[bool], ...]:
    return (
        Victim.incident_id == incident_id,
        Victim.merged_into_id.is_(None),
        Victim.x_m.is_not(None),
        Victim.y_m.is_not(None),
        Victim.state.not_in([s.value for s in NOT_HERE]),
    )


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
