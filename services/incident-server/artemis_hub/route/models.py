"""The responder route as the API returns it."""

import math
from collections.abc import Sequence
from functools import lru_cache

import numpy as np
import numpy.typing as npt
from pydantic import BaseModel, Field

from artemis_hub.incident.models import SiteMap
from artemis_hub.route.planner import Point, Stop, plan
from artemis_hub.route.walk import Box, Budget, Leg, Walk
from artemis_hub.victim.models import Victim

UNKNOWN_ACUITY = 6  # victims not yet triaged are visited after every triaged one
# The cells the route's wavefronts may weigh (walk.Budget; two to three million a second on this
# machine), the most urgent first: for the order (past it, a group is ordered by straight lines, and
# RouteRead.distances says so), and for the legs drawn that the order's wavefronts did not already
# walk (past it, a leg is the straight line, with walked false). Together they add about 0.1-0.2 s
# at worst to the planner's own 0.1-0.3 s (measured on 78 victims in six urgencies on a 100 m site,
# and 2,500 on a 200 m site with 100 rubble boxes); routes with no rubble in the way add ~nothing.
ORDER_BUDGET_CELLS = 300_000
LEG_BUDGET_CELLS = 200_000


class RoutePoint(BaseModel):
    x_m: float
    y_m: float


class RouteStop(BaseModel):
    victim_id: int
    acuity: int | None
    x_m: float
    y_m: float
    leg_m: float  # the walk from the stop before (or the start), round known rubble where walked
    # The leg's way from the stop before (or the start) to this one, both ends included: round the
    # rubble where it is in the way. None: not walked (no site map), draw the straight line.
    waypoints: list[RoutePoint] | None = None
    reachable: bool = True  # False: no open way reaches this stop; its leg is the straight line
    walked: bool = False  # True: the leg was checked against the site's rubble (else straight)


class RouteRead(BaseModel):
    start_x_m: float
    start_y_m: float
    method: str  # "exact" (Held-Karp) or "heuristic" (nearest neighbour + 2-opt) for the largest group
    total_m: float
    stops: list[RouteStop]
    # What ordered the stops: "walk" (round the site's rubble), "straight" (no site map, or beyond
    # the walk's limits) or "mixed" (the walk for the first urgencies, straight lines after).
    distances: str = Field(default="straight")


@lru_cache(maxsize=4)
def _walk(width_m: float, height_m: float, boxes: tuple[Box, ...], corners: tuple[Point, ...]) -> Walk:
    return Walk(width_m, height_m, boxes, corners)


def walk_for(site: SiteMap, points: Sequence[Point]) -> Walk:
    """The site's walk, kept for the next route while the site (and the points' extent) is the same."""
    boxes = tuple(Box(o.x_min_m, o.y_min_m, o.x_max_m, o.y_max_m) for o in site.obstacles)
    xs = [0.0, site.width_m, *(p[0] for p in points)]
    ys = [0.0, site.height_m, *(p[1] for p in points)]
    return _walk(site.width_m, site.height_m, boxes, ((min(xs), min(ys)), (max(xs), max(ys))))


def plan_for(start: tuple[float, float], victims: Sequence[Victim], site: SiteMap | None = None) -> RouteRead:
    by_id = {v.id: v for v in victims}
    stops = [Stop(v.id, v.acuity or UNKNOWN_ACUITY, (v.x_m or 0.0, v.y_m or 0.0)) for v in victims]
    walk = walk_for(site, [start, *(s.at for s in stops)]) if site is not None else None
    order_budget = Budget(ORDER_BUDGET_CELLS)

    def between(points: Sequence[Point]) -> npt.NDArray[np.float64] | None:
        assert walk is not None
        return walk.distances(points, order_budget)

    route = plan(start, stops, between if walk is not None else None)
    ways: list[Leg | None] = [None] * len(route.order)
    if walk is not None:  # the legs reuse the order's wavefronts
        leg_budget = Budget(LEG_BUDGET_CELLS, order_budget.trees)
        ways = list(walk.legs([start, *(s.at for s in route.order)], leg_budget))
    legs, here = [], start
    for stop, leg in zip(route.order, ways, strict=True):
        legs.append(
            RouteStop(
                victim_id=stop.victim_id,
                acuity=by_id[stop.victim_id].acuity,
                x_m=stop.at[0],
                y_m=stop.at[1],
                leg_m=round(leg.length_m if leg is not None else math.dist(here, stop.at), 2),
                waypoints=_waypoints(leg),
                reachable=leg is None or leg.reachable,
                walked=leg is not None and leg.walked,
            )
        )
        here = stop.at
    walked = route.walked if walk is not None else 0
    return RouteRead(
        start_x_m=start[0],
        start_y_m=start[1],
        method=route.method,
        total_m=round(sum(s.leg_m for s in legs), 2),
        stops=legs,
        distances="straight" if walked == 0 else "walk" if walked == len(stops) else "mixed",
    )


def _waypoints(leg: Leg | None) -> list[RoutePoint] | None:
    if leg is None:
        return None
    return [RoutePoint(x_m=round(x, 2), y_m=round(y, 2)) for x, y in leg.waypoints]
