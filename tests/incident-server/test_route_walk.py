"""The walk round known rubble (route/walk.py): its legs, its distances, and what it cannot reach."""

import heapq
import itertools
import math

import numpy as np
import numpy.typing as npt
import pytest

from artemis_hub.route.walk import MARGIN_M, Box, Budget, Point, Walk

WALL = Box(9.0, 0.0, 11.0, 16.0)  # a wall of rubble from the site's bottom edge, open above y = 16
PLENTY = 10**9


def _crosses(a: Point, b: Point, box: Box) -> bool:
    """Whether the segment a-b passes through the box's inside (sampled finely)."""
    for t in np.linspace(0, 1, 2001):
        x, y = a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t
        if box.x_min_m < x < box.x_max_m and box.y_min_m < y < box.y_max_m:
            return True
    return False


def test_a_clear_straight_line_is_the_walk() -> None:
    walk = Walk(20, 20, [WALL])
    leg = walk.leg((2.0, 18.0), (18.0, 19.0), Budget(PLENTY))
    assert leg.waypoints == [(2.0, 18.0), (18.0, 19.0)] and leg.reachable and leg.walked
    assert leg.length_m == pytest.approx(math.dist((2.0, 18.0), (18.0, 19.0)))


def test_a_leg_goes_round_the_rubble_not_through_it() -> None:
    walk = Walk(20, 20, [WALL])
    a, b = (5.0, 2.0), (15.0, 2.0)
    leg = walk.leg(a, b, Budget(PLENTY))
    assert leg.reachable and leg.walked
    assert leg.waypoints[0] == a and leg.waypoints[-1] == b and len(leg.waypoints) >= 3
    grown = Box(WALL.x_min_m - MARGIN_M / 2, 0.0, WALL.x_max_m + MARGIN_M / 2, WALL.y_max_m + MARGIN_M / 2)
    assert not any(_crosses(p, q, grown) for p, q in itertools.pairwise(leg.waypoints))
    # Over the wall's open end, round its grown corners: near the shortest (pulled straight).
    corner = (WALL.x_min_m - MARGIN_M, WALL.y_max_m + MARGIN_M)
    least = 2 * math.dist(a, corner) + (WALL.x_max_m - WALL.x_min_m) + 2 * MARGIN_M
    assert least * 0.98 <= leg.length_m <= least * 1.05
    assert max(y for _x, y in leg.waypoints) == pytest.approx(16.0 + MARGIN_M, abs=0.6)


def test_distances_are_the_walk_symmetric_and_inf_where_no_way_joins() -> None:
    # A closed yard: four walls round (30..40, 0..10), on a site of 50 x 20.
    yard = [Box(29, 0, 30, 11), Box(40, 0, 41, 11), Box(29, 10, 41, 11)]
    walk = Walk(50, 20, [WALL, *yard])
    points = [(5.0, 2.0), (15.0, 2.0), (5.0, 5.0), (35.0, 5.0), (36.0, 4.0)]
    between = walk.distances(points, Budget(PLENTY))
    assert between is not None
    assert np.allclose(between, between.T) and np.all(np.diag(between) == 0)
    assert between[0, 2] == pytest.approx(3.0)  # a clear line: straight
    assert between[0, 1] > 2 * math.dist((5.0, 2.0), (9.0, 16.0))  # round the wall's end
    assert np.isinf(between[0, 3]) and np.isinf(between[1, 4])  # the yard is shut
    assert between[3, 4] == pytest.approx(math.sqrt(2))  # inside it, the two walk to each other


def test_a_place_shut_in_by_rubble_is_not_reached_but_its_leg_is_the_straight_line() -> None:
    walk = Walk(20, 20, [Box(4, 4, 12, 12)])
    a, inside = (1.0, 1.0), (8.0, 8.0)  # 4 m into the rubble: no open cell near enough
    leg = walk.leg(a, inside, Budget(PLENTY))
    assert not leg.reachable and leg.waypoints == [a, inside]
    assert leg.length_m == pytest.approx(math.dist(a, inside))


def test_a_victim_at_the_rubbles_edge_is_reached_from_the_nearest_open_ground() -> None:
    walk = Walk(20, 20, [WALL])
    at_edge = (11.2, 8.0)  # inside the margin, just off the wall's right face
    leg = walk.leg((18.0, 8.0), at_edge, Budget(PLENTY))
    assert leg.reachable and leg.waypoints[-1] == at_edge
    assert leg.length_m == pytest.approx(6.8, abs=0.6)  # straight to it: no way round the wall


def test_beyond_the_budget_a_leg_is_the_straight_line_marked_not_walked() -> None:
    walk = Walk(20, 20, [WALL])
    leg = walk.leg((5.0, 2.0), (15.0, 2.0), Budget(0))
    assert leg.waypoints == [(5.0, 2.0), (15.0, 2.0)] and leg.reachable and not leg.walked
    assert walk.distances([(5.0, 2.0), (15.0, 2.0)], Budget(0)) is None
    assert walk.distances([(5.0, 2.0), (5.0, 9.0)], Budget(0)) is not None  # no wavefront needed


def test_legs_walk_each_stop_to_the_next() -> None:
    walk = Walk(20, 20, [WALL])
    stops = [(5.0, 2.0), (5.0, 8.0), (15.0, 8.0)]
    legs = walk.legs(stops, Budget(PLENTY))
    assert len(legs[0].waypoints) == 2 and len(legs[1].waypoints) >= 3
    assert legs[1].waypoints[0] == stops[1] and legs[1].waypoints[-1] == stops[2]


def test_points_off_the_site_are_on_the_grid_and_a_huge_site_gets_coarser_cells() -> None:
    walk = Walk(20, 20, [WALL], [(-30.0, 5.0)])
    assert walk.leg((-30.0, 5.0), (15.0, 2.0), Budget(PLENTY)).reachable
    assert Walk(100_000, 100_000, []).rows * Walk(100_000, 100_000, []).cols <= 170_000


def test_a_leg_the_order_already_walked_needs_no_wavefront_of_its_own() -> None:
    walk = Walk(20, 20, [WALL])
    a, b = (5.0, 2.0), (15.0, 2.0)
    order = Budget(PLENTY)
    between = walk.distances([a, b], order)
    assert between is not None and order.trees
    leg = walk.leg(b, a, Budget(0, order.trees))  # no cells left: only the order's wavefront serves
    assert leg.walked and leg.reachable and leg.waypoints[0] == b and leg.waypoints[-1] == a
    assert leg.length_m == pytest.approx(walk.leg(a, b, Budget(PLENTY)).length_m)
    assert leg.length_m == pytest.approx(between[0, 1], rel=0.1)  # the grid's own is a little longer


def _reference(free: npt.NDArray[np.bool_], start: tuple[int, int]) -> npt.NDArray[np.float64]:
    """Textbook Dijkstra (heapq) on the grid: 8 moves, no diagonal past a blocked cell's corner."""
    rows, cols = free.shape
    dist = np.full(free.shape, np.inf)
    dist[start] = 0.0
    heap = [(0.0, start)]
    while heap:
        d, (r, c) = heapq.heappop(heap)
        if d > dist[r, c]:
            continue
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                nr, nc = r + dr, c + dc
                if (dr, dc) == (0, 0) or not (0 <= nr < rows and 0 <= nc < cols) or not free[nr, nc]:
                    continue
                if dr and dc and not (free[r + dr, c] and free[r, c + dc]):
                    continue
                step = d + (math.sqrt(2) if dr and dc else 1.0)
                if step < dist[nr, nc]:
                    dist[nr, nc] = step
                    heapq.heappush(heap, (step, (nr, nc)))
    return dist


def test_the_wavefront_is_dijkstras_on_the_grid() -> None:
    walk = Walk(12, 10, [Box(3, 0, 4, 7), Box(6, 3, 11, 4), Box(8, 6, 9, 10)])
    dist, pred = walk._grow(0, math.inf)  # from the corner cell (0, 0)
    grid = dist.reshape(walk.rows, walk.cols)
    reference = _reference(walk.free, (0, 0))
    assert np.array_equal(np.isinf(grid), np.isinf(reference))
    assert np.allclose(grid[np.isfinite(grid)], reference[np.isfinite(reference)])
    limited, _ = walk._grow(0, 10.0)  # stopped at 10 cells: what it reached is final
    assert np.allclose(limited[np.isfinite(limited)], dist[np.isfinite(limited)])
    assert np.isinf(limited[dist > 10.0]).all()
    assert pred[0] == -1 and (pred[np.isfinite(dist)][1:] >= 0).all()
