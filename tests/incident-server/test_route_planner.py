"""Responder route: urgency first, then the exact shortest walk (checked against brute force)."""

import itertools
import math
import random

import pytest

from artemis_hub.route.planner import EXACT_LIMIT, Stop, held_karp, path_length, plan_route, two_opt


def _brute_force(start: tuple[float, float], points: list[tuple[float, float]]) -> float:
    return min(path_length(start, points, order) for order in itertools.permutations(range(len(points))))


@pytest.mark.parametrize("seed", range(5))
def test_held_karp_finds_the_shortest_open_path(seed: int) -> None:
    rng = random.Random(seed)
    points = [(rng.uniform(0, 40), rng.uniform(0, 40)) for _ in range(7)]
    order = held_karp((0.0, 0.0), points)
    assert sorted(order) == list(range(7))
    assert path_length((0.0, 0.0), points, order) == pytest.approx(_brute_force((0.0, 0.0), points))


def test_more_urgent_victims_come_first_even_when_far() -> None:
    stops = [
        Stop(1, 3, (1.0, 0.0)),
        Stop(2, 1, (30.0, 30.0)),
        Stop(3, 3, (2.0, 0.0)),
        Stop(4, 2, (29.0, 29.0)),
    ]
    order, method = plan_route((0.0, 0.0), stops)
    assert [s.victim_id for s in order] == [2, 4, 3, 1]  # after 4 at (29, 29), victim 3 is nearer than 1
    assert method == "exact"


def test_large_groups_use_the_heuristic_and_still_visit_everyone() -> None:
    rng = random.Random(3)
    stops = [Stop(i, 2, (rng.uniform(0, 40), rng.uniform(0, 40))) for i in range(EXACT_LIMIT + 5)]
    order, method = plan_route((0.0, 0.0), stops)
    assert method == "heuristic" and sorted(s.victim_id for s in order) == list(range(EXACT_LIMIT + 5))


def test_two_opt_never_lengthens_a_path() -> None:
    rng = random.Random(9)
    points = [(rng.uniform(0, 40), rng.uniform(0, 40)) for _ in range(12)]
    start, naive = (0.0, 0.0), list(range(12))
    improved = two_opt(start, naive, points)
    assert path_length(start, points, improved) <= path_length(start, points, naive)
    assert math.isclose(
        path_length(start, points, two_opt(start, improved, points)), path_length(start, points, improved)
    )
