"""Reports that may be one person, for a responder to judge: the hub shows them and merges none.

The hub merges on its own only what is nearly certain (two robots, within the merge radius, close in
time, no answers that disagree). A drifted robot puts the same person farther off than that, and one
robot that reaches a person again makes a second report the hub never folds into its first. Either
way the list shows one person twice and the casualty count is one too high, so the responder who
gets there is asked: the same person (merge) or two people (kept apart, never asked again).
"""

import math

from sqlalchemy import select
from sqlalchemy.orm import Session, selectinload

from artemis_hub.victim.identity import could_be_one_place, stated_ages, why_two_people
from artemis_hub.victim.merge import kept_apart_from
from artemis_hub.victim.models import PossibleDuplicate, Victim, VictimState
from artemis_hub.victim.service import location_uncertainty_m

SHOWN_AT_MOST = 3
# Gone from the site, or never there: whoever a robot reports at that place now is someone else.
_NOT_HERE = (VictimState.TRANSPORTED, VictimState.NOT_FOUND)


def possible_duplicates(session: Session, victim: Victim, floor_m: float) -> list[PossibleDuplicate]:
    """Other live victims close enough to be this one by the robots' own uncertainty, nearest first;
    none a responder or the hub has kept apart from it, none whose age disagrees."""
    if victim.merged_into_id is not None or victim.x_m is None or victim.y_m is None:
        return []
    if victim.state in _NOT_HERE:
        return []
    apart = kept_apart_from(session, victim.id)
    others = [o for o in _others(session, victim) if o.id not in apart]
    found = [d for other in others if (d := _compare(victim, other, floor_m))]
    return sorted(found, key=lambda d: d.distance_m)[:SHOWN_AT_MOST]


def _others(session: Session, victim: Victim) -> list[Victim]:
    query = (
        select(Victim)
        .where(
            Victim.incident_id == victim.incident_id,
            Victim.id != victim.id,
            Victim.merged_into_id.is_(None),
            Victim.x_m.is_not(None),
            Victim.y_m.is_not(None),
            Victim.state.not_in([s.value for s in _NOT_HERE]),
        )
        .options(selectinload(Victim.observations))
    )
    return list(session.scalars(query))


def _compare(victim: Victim, other: Victim, floor_m: float) -> PossibleDuplicate | None:
    distance = math.dist((victim.x_m or 0.0, victim.y_m or 0.0), (other.x_m or 0.0, other.y_m or 0.0))
    ours = {o.robot_id for o in victim.observations}
    theirs = sorted({o.robot_id for o in other.observations})
    sigmas = location_uncertainty_m(victim), location_uncertainty_m(other)
    one_robot = len(ours) == 1 and ours == set(theirs)  # one reckoning: its errors are shared
    within = could_be_one_place(*sigmas, floor_m, one_reckoning=one_robot)
    if distance > within or _ages_disagree(victim, other):
        return None
    return PossibleDuplicate(
        victim_id=other.id,
        distance_m=round(distance, 2),
        within_m=round(within, 2),
        same_robot=bool(ours & set(theirs)),
        acuity=other.acuity,
        robots=theirs,
    )


def _ages_disagree(victim: Victim, other: Victim) -> bool:
    ages = [stated_ages(o.report for o in v.observations) for v in (victim, other)]
    return why_two_people(*ages) is not None
