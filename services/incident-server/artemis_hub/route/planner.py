"""Responder route: most urgent victims first, and within one urgency the shortest walk.

Within a group the order is an open shortest Hamiltonian path from the current position, solved
exactly by Held-Karp dynamic programming (the paper's formulation, O(N^2 2^N)) up to
``EXACT_LIMIT`` victims; larger groups use nearest neighbour (strips beyond ``SWEEP_LIMIT``) improved
by 2-opt within a fixed budget of work, which is not guaranteed optimal.

Distances are straight lines in the site frame unless ``plan`` is given a walk: a function that
gives the walking distance between every two of some points (round the rubble: walk.py), or None
where that would cost more than it may. A group of up to ``WALK_LIMIT`` victims is then ordered by
it, by Held-Karp or the heuristic alike (``held_karp_between``, ``nearest_neighbour_between``,
``two_opt_between``: the same methods on a matrix); a larger group, or one the walk declines, is
ordered by straight lines as before. The planner's own work is unchanged (Held-Karp's is the same on
a matrix); the walk's is bounded apart (models.py: ORDER_BUDGET_CELLS), taken by the most urgent
groups first. A victim no open way reaches counts ``UNREACHABLE_M`` more for each leg to or from
it, so it comes last in its urgency (two such in one shut-off place next to each other); it is
never dropped.
"""

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from itertools import groupby

import numpy as np
import numpy.typing as npt

Point = tuple[float, float]
# Held-Karp's work grows 2^N N^2: numpy does 13 points in a twentieth of a second, 15 in a fifth, and
# six urgency groups each of the limit must not hold the hub (its ingest waits on the GIL) for long.
EXACT_LIMIT = 13
# Nearest neighbour weighs every point left at each step (N^2): beyond this, strips (N log N) instead.
SWEEP_LIMIT = 2_000
# The 2-opt's work in one route, in segment ends weighed (see two_opt), shared by the large groups.
TWO_OPT_BUDGET = 1_000_000
STEP_COST = 100  # a segment start's numpy calls, in segment ends' worth of time
# Beyond this a group is ordered by straight lines: its walk needs up to one wavefront per victim,
# each of which may weigh the whole site (the walk's own budget usually declines sooner: on a 100 m
# site at 0.5 m cells a wavefront across it weighs 40,000 cells, so ORDER_BUDGET_CELLS holds ~7), and
# before that a straight-line check of every pair (at 60, six groups of 50 spent 0.36 s on checks the
# budget then declined: bench/bench_route.py).
WALK_LIMIT = 20
UNREACHABLE_M = 1e6  # added to a leg no open way walks: more than any walk across the site

# The walk between every two points given (a symmetric matrix in metres, inf where no open way joins
# two), or None to fall back on straight lines.
Distances = Callable[[Sequence[Point]], npt.NDArray[np.float64] | None]


@dataclass(frozen=True)
class Stop:
    victim_id: int
    priority: int  # smaller is visited first (e.g. acuity; unknown acuity sorts last)
    at: Point


@dataclass(frozen=True)
class Plan:
    order: list[Stop]
    method: str  # which method ordered the largest group: "exact" or "heuristic"
    walked: int  # how many stops were ordered by the walk (the rest by straight lines)


def plan_route(start: Point, stops: Sequence[Stop]) -> tuple[list[Stop], str]:
    """The visiting order by straight lines and which method ordered the largest group."""
    route = plan(start, stops)
    return route.order, route.method


def plan(start: Point, stops: Sequence[Stop], walk: Distances | None = None) -> Plan:
    """The visiting order, most urgent first; each urgency's group ordered by walk where given."""
    order: list[Stop] = []
    method, walked = "exact", 0
    here = start
    groups = [list(g) for _p, g in groupby(sorted(stops, key=lambda s: s.priority), key=lambda s: s.priority)]
    large = sum(len(g) for g in groups if len(g) > EXACT_LIMIT)
    for members in groups:
        points = [m.at for m in members]
        share = TWO_OPT_BUDGET * len(members) // max(large, 1)  # the whole route's work stays bounded
        between = walk([here, *points]) if walk is not None and len(members) <= WALK_LIMIT else None
        if between is not None:
            walked += len(members)
            between = _finite(between, [here, *points])
            if len(members) > EXACT_LIMIT:
                method = "heuristic"
                path = two_opt_between(between, nearest_neighbour_between(between), budget=share)
            else:
                path = held_karp_between(between)
        elif len(members) > EXACT_LIMIT:
            method = "heuristic"
            first = nearest_neighbour if len(members) <= SWEEP_LIMIT else strip_sweep
            path = two_opt(here, first(here, points), points, budget=share)
        else:
            path = held_karp(here, points)
        order.extend(members[i] for i in path)
        here = order[-1].at if order else here
    return Plan(order, method, walked)


def _finite(between: npt.NDArray[np.float64], points: Sequence[Point]) -> npt.NDArray[np.float64]:
    """The walk with its closed legs made the straight line plus UNREACHABLE_M, made symmetric."""
    coords = np.asarray(points, dtype=float)
    straight = np.linalg.norm(coords[:, None, :] - coords[None, :, :], axis=2)
    out = np.where(np.isfinite(between), between, straight + UNREACHABLE_M)
    return np.asarray((out + out.T) / 2, dtype=float)


def path_length(start: Point, points: Sequence[Point], order: Sequence[int]) -> float:
    total, here = 0.0, start
    for index in order:
        total += math.dist(here, points[index])
        here = points[index]
    return total


def held_karp(start: Point, points: Sequence[Point]) -> list[int]:
    """Exact shortest open path from start through every point (bitmask dynamic programming).

    cost[mask, k] is the shortest path from start that visits exactly the points in mask and ends at
    k; it is pulled from the best cost[mask without k, j] + d(j, k). numpy does every mask of one size
    at once (a Python loop per mask took 1.7 s at 15 points, holding the GIL from the ingest); the
    sums and the first-minimum choice are the per-mask loop's, so the order is the same.
    """
    n = len(points)
    if n == 0:
        return []
    coords = np.asarray(points, dtype=float)
    between = np.linalg.norm(coords[:, None, :] - coords[None, :, :], axis=2)
    return _held_karp(np.array([math.dist(start, p) for p in points]), between)


def held_karp_between(between: npt.NDArray[np.float64]) -> list[int]:
    """held_karp on a distance matrix: row and column 0 are the start, k + 1 the point k."""
    return _held_karp(between[0, 1:], between[1:, 1:])


def _held_karp(from_start: npt.NDArray[np.float64], between: npt.NDArray[np.float64]) -> list[int]:
    n = len(from_start)
    if n == 0:
        return []
    cost = np.full((1 << n, n), np.inf)
    came_from = np.full((1 << n, n), -1, dtype=np.int64)
    for k in range(n):
        cost[1 << k, k] = from_start[k]
    masks = np.arange(1 << n, dtype=np.int64)
    sizes = sum((masks >> k) & 1 for k in range(n))
    for size in range(2, n + 1):  # a mask's cost needs only masks one smaller
        layer = masks[sizes == size]
        for k in range(n):
            ending = layer[(layer >> k) & 1 == 1]
            via = cost[ending ^ (1 << k)] + between[:, k]
            j = np.argmin(via, axis=1)
            cost[ending, k], came_from[ending, k] = via[np.arange(len(ending)), j], j
    return _unwind(cost, came_from, n)


def _unwind(cost: npt.NDArray[np.float64], came_from: npt.NDArray[np.int64], n: int) -> list[int]:
    mask = (1 << n) - 1
    last = int(np.argmin(cost[mask]))
    order = []
    while last != -1:
        order.append(last)
        previous = int(came_from[mask, last])
        mask ^= 1 << last
        last = previous
    return order[::-1]


def nearest_neighbour(start: Point, points: Sequence[Point]) -> list[int]:
    """Always the nearest point not yet visited. numpy weighs all of them at each step, and a visited
    point's place goes to the last unvisited one, so no step copies the rest."""
    coords = np.asarray(points, dtype=float).reshape(-1, 2)
    xs, ys, left = coords[:, 0].copy(), coords[:, 1].copy(), np.arange(len(points))
    order, (x, y) = [], start
    for count in range(len(points), 0, -1):
        gap_x, gap_y = xs[:count] - x, ys[:count] - y
        pick = int(np.argmin(gap_x * gap_x + gap_y * gap_y))  # squared: the same nearest
        order.append(int(left[pick]))
        x, y = xs[pick], ys[pick]
        last = count - 1
        xs[pick], ys[pick], left[pick] = xs[last], ys[last], left[last]
    return order


def nearest_neighbour_between(between: npt.NDArray[np.float64]) -> list[int]:
    """nearest_neighbour on a distance matrix (row and column 0 the start, k + 1 the point k)."""
    n = len(between) - 1
    left = np.ones(n, dtype=bool)
    order, here = [], 0
    for _ in range(n):
        pick = int(np.argmin(np.where(left, between[here, 1:], np.inf)))
        order.append(pick)
        left[pick], here = False, pick + 1
    return order


def two_opt_between(
    between: npt.NDArray[np.float64],
    order: list[int],
    max_rounds: int = 50,
    budget: int = TWO_OPT_BUDGET,
) -> list[int]:
    """two_opt on a symmetric distance matrix (row and column 0 the start, k + 1 the point k)."""
    best = np.asarray(order, dtype=np.int64) + 1  # the matrix's indices; 0 is the start
    for _ in range(max_rounds):
        improved = False
        for i in range(len(best) - 1):
            budget -= len(best) - i + STEP_COST
            if budget < 0:
                return _indices(best - 1)
            before, first, ends, after = 0 if i == 0 else best[i - 1], best[i], best[i + 1 :], best[i + 2 :]
            change = between[before, ends] - between[before, first]
            change[:-1] += between[first, after] - between[ends[:-1], after]
            j = int(np.argmin(change))
            if change[j] < -1e-9:
                best[i : i + j + 2] = best[i : i + j + 2][::-1].copy()
                improved = True
        if not improved:
            break
    return _indices(best - 1)


def strip_sweep(start: Point, points: Sequence[Point]) -> list[int]:
    """Across the site in strips of about two points' spacing, every other strip walked back, from
    whichever end is nearer start: a walk 2-opt can shorten, found by one sort."""
    coords = np.asarray(points, dtype=float).reshape(-1, 2)
    low, high = coords[:, 1].min(), coords[:, 1].max()
    strips = max(1, math.ceil(math.sqrt(len(points) / 2)))
    strip = np.minimum((coords[:, 1] - low) / max(high - low, 1e-9) * strips, strips - 1).astype(np.int64)
    order: list[int] = np.lexsort((np.where(strip % 2 == 0, 1.0, -1.0) * coords[:, 0], strip)).tolist()
    if math.dist(start, points[order[-1]]) < math.dist(start, points[order[0]]):
        order.reverse()
    return order


def two_opt(
    start: Point,
    order: list[int],
    points: Sequence[Point],
    max_rounds: int = 50,
    budget: int = TWO_OPT_BUDGET,
) -> list[int]:
    """Reverse segments while that shortens the open path: a local optimum, or as near one as budget
    allows. Each segment start weighs every segment end at once from the four edges a reversal
    changes; budget counts those (plus STEP_COST a start), so a large group cannot hold the hub."""
    coords = np.asarray(points, dtype=float).reshape(-1, 2)
    best = np.asarray(order, dtype=np.int64)
    path = coords[best]
    origin = np.asarray(start, dtype=float)
    for _ in range(max_rounds):
        improved = False
        for i in range(len(best) - 1):
            budget -= len(best) - i + STEP_COST
            if budget < 0:
                return _indices(best)
            j = _best_reversal(origin if i == 0 else path[i - 1], path, i)
            if j is not None:
                best[i : j + 1], path[i : j + 1] = best[i : j + 1][::-1].copy(), path[i : j + 1][::-1].copy()
                improved = True
        if not improved:
            break
    return _indices(best)


def _best_reversal(before: npt.NDArray[np.float64], path: npt.NDArray[np.float64], i: int) -> int | None:
    """The end j of the reversal of path[i..j] that shortens the path most, if any does.

    Reversing swaps the edges before-path[i] and path[j]-path[j + 1] for before-path[j] and
    path[i]-path[j + 1]; the last point has no edge after it."""
    ends, after = path[i + 1 :], path[i + 2 :]
    change = _dist(before, ends) - _dist(before, path[i])
    change[:-1] += _dist(path[i], after) - _dist(ends[:-1], after)
    j = int(np.argmin(change))
    return i + 1 + j if change[j] < -1e-9 else None


def _indices(order: npt.NDArray[np.int64]) -> list[int]:
    return [int(i) for i in order]


def _dist(here: npt.NDArray[np.float64], there: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    gap = there - here
    return np.hypot(gap[..., 0], gap[..., 1])
