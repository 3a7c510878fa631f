"""Responder route: urgency first, then the exact shortest walk (checked against brute force)."""

import itertools
import math
import random
from collections.abc import Sequence
from typing import Any

import numpy as np
import numpy.typing as npt
import pytest

from artemis_hub.route.planner import (
    EXACT_LIMIT,
    SWEEP_LIMIT,
    WALK_LIMIT,
    Point,
    Stop,
    held_karp,
    held_karp_between,
    nearest_neighbour,
    nearest_neighbour_between,
    path_length,
    plan,
    plan_route,
    strip_sweep,
    two_opt,
    two_opt_between,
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


# ---- ordering by the walk (a distance matrix) instead of straight lines ---------------------------


def _straight(points: Sequence[Point]) -> npt.NDArray[np.float64]:
    coords = np.asarray(points, dtype=float)
    return np.asarray(np.linalg.norm(coords[:, None, :] - coords[None, :, :], axis=2), dtype=float)


def _wall_at_x(x_wall: float, detour_m: float) -> Any:
    """A walk where crossing the line x = x_wall costs detour_m more (a wall with a far-off gap)."""

    def walk(points: Sequence[Point]) -> npt.NDArray[np.float64]:
        side = np.asarray([p[0] > x_wall for p in points])
        return np.asarray(_straight(points) + detour_m * (side[:, None] != side[None, :]), dtype=float)

    return walk


def _matrix_length(between: npt.NDArray[np.float64], order: Sequence[int]) -> float:
    stops = [0, *(i + 1 for i in order)]
    return float(sum(between[a, b] for a, b in itertools.pairwise(stops)))


def test_the_walk_reorders_a_group_where_rubble_makes_the_near_victim_far() -> None:
    # Victim 1 is nearest in a straight line but behind a wall; 2 and 3 are on the responder's side.
    stops = [Stop(1, 2, (3.0, 0.0)), Stop(2, 2, (-4.0, 0.0)), Stop(3, 2, (-8.0, 0.0))]
    assert [s.victim_id for s in plan_route((0.0, 0.0), stops)[0]] == [1, 2, 3]
    route = plan((0.0, 0.0), stops, _wall_at_x(1.0, 50.0))
    assert route.order[-1].victim_id == 1 and route.walked == 3  # the wall crossed once, at the end
    assert route.method == "exact"


def test_a_large_group_is_ordered_by_the_walk_with_the_heuristic() -> None:
    rng = random.Random(11)
    # Every victim on the far side is a long walk away: the walk visits this side's first, both ways.
    stops = [Stop(i, 2, (rng.uniform(-20, 20), rng.uniform(-20, 20))) for i in range(WALK_LIMIT)]
    route = plan((0.0, 0.0), stops, _wall_at_x(0.0, 500.0))
    sides = [s.at[0] > 0 for s in route.order]
    assert route.method == "heuristic" and route.walked == len(stops)
    assert sorted(s.victim_id for s in route.order) == list(range(len(stops)))
    assert sides == sorted(sides) or sides == sorted(sides, reverse=True)  # the wall crossed once


def test_a_victim_no_open_way_reaches_is_listed_last_in_its_urgency() -> None:
    def walk(points: Sequence[Point]) -> npt.NDArray[np.float64]:
        between = _straight(points)
        shut = [k for k, p in enumerate(points) if p == (1.0, 1.0)]
        between[shut, :] = between[:, shut] = np.inf
        np.fill_diagonal(between, 0.0)
        return between

    stops = [Stop(1, 1, (1.0, 1.0)), Stop(2, 1, (10.0, 0.0)), Stop(3, 1, (20.0, 0.0)), Stop(4, 3, (0, 2))]
    route = plan((0.0, 0.0), stops, walk)
    assert [s.victim_id for s in route.order] == [2, 3, 1, 4]


def test_a_walk_that_declines_or_a_group_beyond_the_limit_keeps_straight_lines() -> None:
    rng = random.Random(12)
    stops = [Stop(i, 1, (rng.uniform(0, 40), rng.uniform(0, 40))) for i in range(WALK_LIMIT + 1)]
    stops += [Stop(100 + i, 2, (rng.uniform(0, 40), rng.uniform(0, 40))) for i in range(5)]
    asked: list[int] = []

    def declines(points: Sequence[Point]) -> None:
        asked.append(len(points))
        return None

    route = plan((0.0, 0.0), stops, declines)
    assert asked == [6]  # the group of WALK_LIMIT + 1 was not even asked
    assert route.walked == 0 and [s.victim_id for s in route.order] == [
        s.victim_id for s in plan_route((0.0, 0.0), stops)[0]
    ]


@pytest.mark.parametrize("seed", range(4))
def test_held_karp_on_a_matrix_finds_the_shortest_open_path(seed: int) -> None:
    rng = random.Random(seed)
    raw = np.asarray([[rng.uniform(1, 30) for _ in range(8)] for _ in range(8)])
    between = (raw + raw.T) / 2  # any symmetric distances, not a plane's
    order = held_karp_between(between)
    best = min(_matrix_length(between, p) for p in itertools.permutations(range(7)))
    assert sorted(order) == list(range(7)) and _matrix_length(between, order) == pytest.approx(best)


def test_the_matrix_heuristic_matches_the_straight_line_one_on_straight_lines() -> None:
    rng = random.Random(13)
    points = [(rng.uniform(0, 40), rng.uniform(0, 40)) for _ in range(30)]
    between = _straight([(0.0, 0.0), *points])
    first = nearest_neighbour_between(between)
    assert first == nearest_neighbour((0.0, 0.0), points)
    improved = two_opt_between(between, first)
    assert sorted(improved) == list(range(30))
    assert _matrix_length(between, improved) <= _matrix_length(between, first)
    assert improved == two_opt((0.0, 0.0), first, points)
