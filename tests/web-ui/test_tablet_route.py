"""The route as the tablet draws it: each leg round the site's known rubble, not through it.

A module of its own (its own hub): its site map, a wall and a heap of rubble, is not the others'.
"""

import itertools
from collections.abc import Mapping
from typing import Any

import pytest
from helpers.hub import RESPONDER

pytestmark = [pytest.mark.browser, pytest.mark.e2e, pytest.mark.timeout(90)]

LIVE = "● LIVE"
WALL = {"x_min_m": 9, "y_min_m": 0, "x_max_m": 11, "y_max_m": 16}  # open above y = 16
HEAP = {"x_min_m": 20, "y_min_m": 2, "x_max_m": 28, "y_max_m": 10}
WALLED_SITE = {"width_m": 30, "height_m": 20, "obstacles": [WALL, HEAP]}


@pytest.fixture(scope="module")
def walled(site: Any) -> dict[str, int]:
    """The hub's site map set to a wall and a heap, and three people: this side of the wall, behind
    it, and 4 m into the heap (no open way in, as far as the hub knows)."""
    response = site.http.put(
        "/api/v1/incidents/inc/site", json=WALLED_SITE, headers={"Authorization": f"Bearer {site.ADMIN}"}
    )
    assert response.status_code == 200, response.text
    return {
        "near": site.victim("r1", "near", 3, 5),
        "behind": site.victim("r1", "behind", 15, 2),
        "in_heap": site.victim("r1", "in-heap", 24, 6),
    }


def _crosses(a: tuple[float, float], b: tuple[float, float], box: Mapping[str, float]) -> bool:
    for k in range(1001):
        x, y = a[0] + (b[0] - a[0]) * k / 1000, a[1] + (b[1] - a[1]) * k / 1000
        if box["x_min_m"] < x < box["x_max_m"] and box["y_min_m"] < y < box["y_max_m"]:
            return True
    return False


def test_the_drawn_route_goes_round_the_rubble(site: Any, walled: dict[str, int], new_page: Any) -> None:
    page = new_page(1280, 800)
    page.goto(f"{site.web_url}/#token={RESPONDER}")
    page.locator("#connection", has_text=LIVE).wait_for()
    page.locator(".rubble").nth(1).wait_for(state="attached")
    page.click("[data-testid=route-button]")
    page.click("text=From site origin")
    page.locator("[data-testid=route-summary]").wait_for()
    assert page.locator(".route").count() == 1
    text = page.locator(".route").get_attribute("points") or ""
    points = [(float(x), float(y)) for x, y in (pair.split(",") for pair in text.split())]
    assert points[0] == (0.0, 0.0)
    # Every stop is on the line, the one behind the wall reached over its open end, not through it.
    for stop in [(3.0, 5.0), (15.0, 2.0), (24.0, 6.0)]:
        assert stop in points
    assert max(y for _x, y in points) > WALL["y_max_m"]
    walked = points[: points.index((15.0, 2.0)) + 1]
    assert not any(_crosses(p, q, WALL) for p, q in itertools.pairwise(walked))
    # The one in the heap is still on the route, and the tablet says no open way is known to them.
    page.locator("[data-testid=route-unreachable]", has_text=f"#{walled['in_heap']}").wait_for()
    assert points[-1] == (24.0, 6.0)
