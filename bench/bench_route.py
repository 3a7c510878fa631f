"""Responder route: how long the hub takes to plan one, with and without walking round the site's rubble.

Each case is a seeded site (square, random rubble boxes) with victims at random places and acuities,
planned by the hub's own `plan_for` from a corner, twice: the first with the site's grid to build, the
second with it cached (as for the next route while the site is unchanged). Reported per case: the
seconds with straight lines and with the walk, what ordered the stops ("walk", "mixed" or "straight",
past the walk's budget), how many legs were drawn straight unchecked (past the leg budget), and how many
victims no open way reaches (random places fall inside rubble too).
"""

import json
import random
import time
from types import SimpleNamespace
from typing import Any

from artemis_hub.incident.models import Obstacle, SiteMap
from artemis_hub.route import models as route

# (victims, site side in metres, rubble boxes): the demo's site, then larger incidents.
CASES = ((10, 30.0, 12), (78, 100.0, 40), (300, 100.0, 60), (2500, 200.0, 100))
START = (0.5, 0.5)


def _site(size: float, boxes: int, rng: random.Random) -> SiteMap:
    obstacles = []
    for _ in range(boxes):
        x, y = rng.uniform(0, size - 4), rng.uniform(0, size - 4)
        obstacles.append(
            Obstacle(x_min_m=x, y_min_m=y, x_max_m=x + rng.uniform(1, 6), y_max_m=y + rng.uniform(1, 6))
        )
    return SiteMap(width_m=size, height_m=size, obstacles=obstacles)


def _victims(count: int, size: float, rng: random.Random) -> list[Any]:
    acuities = [1, 2, 3, 4, 5, None]
    return [
        SimpleNamespace(
            id=i + 1, acuity=rng.choice(acuities), x_m=rng.uniform(0, size), y_m=rng.uniform(0, size)
        )
        for i in range(count)
    ]


def _timed(victims: list[Any], site: SiteMap | None) -> tuple[float, float, route.RouteRead]:
    route._walk.cache_clear()
    times = []
    for _ in range(2):
        started = time.perf_counter()
        planned = route.plan_for(START, victims, site)
        times.append(round(time.perf_counter() - started, 3))
    return times[0], times[1], planned


def _case(count: int, size: float, boxes: int) -> dict[str, Any]:
    rng = random.Random(count)
    site, victims = _site(size, boxes, rng), _victims(count, size, rng)
    straight_s, _again, _plain = _timed(victims, None)
    first_s, cached_s, walked = _timed(victims, site)
    return {
        "victims": count,
        "site_m": size,
        "rubble_boxes": boxes,
        "straight_s": straight_s,
        "walk_first_s": first_s,
        "walk_cached_s": cached_s,
        "ordered_by": walked.distances,
        "legs_drawn_straight_unchecked": sum(not s.walked for s in walked.stops),
        "victims_no_open_way": sum(not s.reachable for s in walked.stops),
    }


def run() -> dict[str, Any]:
    return {"cases": [_case(*case) for case in CASES]}


if __name__ == "__main__":
    print(json.dumps(run(), indent=2))
