"""GET /incidents/{id}/route walks round the site's known rubble and says how each leg goes."""

import itertools
import math
from collections.abc import Iterator
from typing import Any

import pytest
from fastapi.testclient import TestClient
from helpers.hub import ADMIN, RESPONDER, ROBOT, bearer, detection, report
from helpers.hub_app import hub_client

WALL = {"x_min_m": 9, "y_min_m": 0, "x_max_m": 11, "y_max_m": 16}  # open above y = 16
HEAP = {"x_min_m": 0, "y_min_m": 12, "x_max_m": 6, "y_max_m": 20}  # a victim 3 m into it is shut in
SITE = {"width_m": 30, "height_m": 20, "obstacles": [WALL, HEAP]}
BEHIND_WALL, NEAR, IN_HEAP = (12.0, 2.0), (2.0, 9.0), (3.0, 16.0)


@pytest.fixture
def client(database_url: str) -> Iterator[TestClient]:
    with hub_client(database_url) as test_client:
        yield test_client


def _seed(client: TestClient) -> dict[tuple[float, float], int]:
    messages: list[Any] = []
    for k, (x, y) in enumerate([BEHIND_WALL, NEAR, IN_HEAP]):
        messages += [detection("r1", f"v{k}", 2 * k + 1, x, y), report("r1", f"v{k}", 2 * k + 2, x, y)]
    body = "[" + ",".join(m.model_dump_json() for m in messages) + "]"
    sent = client.post(
        "/api/v1/ingest", content=body, headers=bearer(ROBOT) | {"content-type": "application/json"}
    )
    assert sent.status_code == 200, sent.text
    victims = client.get("/api/v1/victims", headers=bearer(RESPONDER)).json()["items"]
    return {(v["x_m"], v["y_m"]): v["id"] for v in victims}


def _route(client: TestClient) -> dict[str, Any]:
    response = client.get("/api/v1/incidents/inc/route?from=5,2", headers=bearer(RESPONDER))
    assert response.status_code == 200, response.text
    route: dict[str, Any] = response.json()
    return route


def _crosses_wall(a: dict[str, float], b: dict[str, float]) -> bool:
    for k in range(1001):
        x = a["x_m"] + (b["x_m"] - a["x_m"]) * k / 1000
        y = a["y_m"] + (b["y_m"] - a["y_m"]) * k / 1000
        if WALL["x_min_m"] < x < WALL["x_max_m"] and WALL["y_min_m"] < y < WALL["y_max_m"]:
            return True
    return False


def test_without_a_site_map_the_route_is_straight_and_says_so(client: TestClient) -> None:
    ids = _seed(client)
    route = _route(client)
    assert route["distances"] == "straight"
    assert [s["victim_id"] for s in route["stops"]] == [ids[BEHIND_WALL], ids[NEAR], ids[IN_HEAP]]
    for stop in route["stops"]:
        assert stop["waypoints"] is None and stop["reachable"] is True and stop["walked"] is False


def test_the_route_walks_round_the_rubble_and_lists_a_victim_it_cannot_reach(client: TestClient) -> None:
    ids = _seed(client)
    assert client.put("/api/v1/incidents/inc/site", json=SITE, headers=bearer(ADMIN)).status_code == 200
    route = _route(client)
    assert route["distances"] == "walk"
    by_id = {s["victim_id"]: s for s in route["stops"]}
    assert sorted(by_id) == sorted(ids.values())  # nobody dropped

    # Shut in the heap: still listed, last (the most urgent are all alike here), a straight leg.
    shut = by_id[ids[IN_HEAP]]
    assert route["stops"][-1] is shut and shut["reachable"] is False and len(shut["waypoints"]) == 2
    # The one behind the wall is nearest in a straight line (7 m, first without the site map), but
    # the walk round is ~30 m: the one on this side comes first.
    assert [s["victim_id"] for s in route["stops"][:2]] == [ids[NEAR], ids[BEHIND_WALL]]
    behind = by_id[ids[BEHIND_WALL]]
    way = behind["waypoints"]
    assert behind["reachable"] is True and behind["walked"] is True and len(way) >= 3
    assert (way[0]["x_m"], way[0]["y_m"]) == NEAR and (way[-1]["x_m"], way[-1]["y_m"]) == BEHIND_WALL
    assert not any(_crosses_wall(p, q) for p, q in itertools.pairwise(way))
    assert behind["leg_m"] > math.dist(NEAR, BEHIND_WALL) + 10
    assert route["total_m"] == pytest.approx(sum(s["leg_m"] for s in route["stops"]), abs=0.05)
