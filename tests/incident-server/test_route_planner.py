"""Responder route: urgency first, then the exact shortest walk (checked against brute force)."""

import itertools
import math
import random

import pytest

from artemis_hub.route.planner import (
    EXACT_LIMIT,
    SWEEP_LIMIT,
    Stop,
    held_karp,
    nearest_neighbour,
    path_length,
    plan_route,
    strip_sweep,
    two_opt,
)


def _brute_force(start: tuple[float, float], points: list[tuple[float, float]]) -> float:
    return min(path_length(start, points, order) for order in itertools.permutations(range(len(points))))


@pytest.mark.parametrize("seed", range(5))
def test_held_karp_finds_the_shortest_open_path(seed: int) -> None:
    rng = random.Random(seed)
    points = [(rng.uniform(0, 40), rng.uniform(0, 40)) for _ in range(7)]
    order = held_karp((0.0, 0.0), points)
    assert sorted(order) == list(range(7))
    assert path_length((0.0, 0.0), points, order) == pytest.approx(_brute_force((0.0, 0.0), points))


def test_held_karp_is_exact_where_many_paths_tie() -> None:
    points = [(float(x), float(y)) for x in range(3) for y in range(3)][:8]  # a grid: equal lengths
    order = held_karp((0.5, 0.5), points)
    assert sorted(order) == list(range(8))
    assert path_length((0.5, 0.5), points, order) == pytest.approx(_brute_force((0.5, 0.5), points))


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


def test_a_group_of_the_exact_limit_is_solved_exactly() -> None:
    rng = random.Random(4)
    stops = [Stop(i, 1 + i % 2, (rng.uniform(0, 40), rng.uniform(0, 40))) for i in range(2 * EXACT_LIMIT)]
    order, method = plan_route((0.0, 0.0), stops)
    assert method == "exact" and sorted(s.victim_id for s in order) == list(range(2 * EXACT_LIMIT))


@pytest.mark.parametrize("size", [EXACT_LIMIT + 1, SWEEP_LIMIT + 1])
def test_large_groups_keep_the_urgency_order_and_visit_each_victim_once(size: int) -> None:
    rng = random.Random(size)
    stops = [
        Stop(i, rng.choice([1, 3, 6]), (rng.uniform(0, 300), rng.uniform(0, 300))) for i in range(3 * size)
    ]
    order, method = plan_route((0.0, 0.0), stops)
    assert method == "heuristic"
    assert sorted(s.victim_id for s in order) == list(range(3 * size))
    assert [s.priority for s in order] == sorted(s.priority for s in stops)


def test_nearest_neighbour_always_walks_to_the_nearest_left() -> None:
    rng = random.Random(5)
    points = [(rng.uniform(0, 40), rng.uniform(0, 40)) for _ in range(30)]
    order, here = nearest_neighbour((0.0, 0.0), points), (0.0, 0.0)
    assert sorted(order) == list(range(30))
    for step, index in enumerate(order):
        assert math.dist(here, points[index]) == pytest.approx(
            min(math.dist(here, points[i]) for i in order[step:])
        )
        here = points[index]


def test_strips_visit_everyone_once_from_the_end_nearer_the_start() -> None:
    rng = random.Random(6)
    points = [(rng.uniform(0, 100), rng.uniform(0, 100)) for _ in range(500)]
    order = strip_sweep((100.0, 100.0), points)
    assert sorted(order) == list(range(500))
    assert math.dist((100.0, 100.0), points[order[0]]) <= math.dist((100.0, 100.0), points[order[-1]])
    assert sorted(strip_sweep((0.0, 0.0), [(1.0, 1.0)] * 3)) == [0, 1, 2]  # all in one place: one strip


def test_two_opt_with_no_budget_left_keeps_the_order_it_was_given() -> None:
    rng = random.Random(7)
    points = [(rng.uniform(0, 40), rng.uniform(0, 40)) for _ in range(20)]
    assert two_opt((0.0, 0.0), list(range(20)), points, budget=0) == list(range(20))
