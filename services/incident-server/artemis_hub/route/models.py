"""The responder route as the API returns it."""

import math
from collections.abc import Sequence

from pydantic import BaseModel

from artemis_hub.route.planner import Stop, plan_route
from artemis_hub.victim.models import Victim

UNKNOWN_ACUITY = 6  # victims not yet triaged are visited after every triaged one


class RouteStop(BaseModel):
    victim_id: int
    acuity: int | None
    x_m: float
    y_m: float
    leg_m: float


class RouteRead(BaseModel):
    start_x_m: float
    start_y_m: float
    method: str  # "exact" (Held-Karp) or "heuristic" (nearest neighbour + 2-opt) for the largest group
    total_m: float
    stops: list[RouteStop]


def plan_for(start: tuple[float, float], victims: Sequence[Victim]) -> RouteRead:
    by_id = {v.id: v for v in victims}
    stops = [Stop(v.id, v.acuity or UNKNOWN_ACUITY, (v.x_m or 0.0, v.y_m or 0.0)) for v in victims]
    order, method = plan_route(start, stops)
    legs, here = [], start
    for stop in order:
        legs.append(
            RouteStop(
                victim_id=stop.victim_id,
                acuity=by_id[stop.victim_id].acuity,
                x_m=stop.at[0],
                y_m=stop.at[1],
                leg_m=round(math.dist(here, stop.at), 2),
            )
        )
        here = stop.at
    return RouteRead(
        start_x_m=start[0],
        start_y_m=start[1],
        method=method,
        total_m=round(sum(s.leg_m for s in legs), 2),
        stops=legs,
    )
