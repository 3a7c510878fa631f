"""Responder route: most urgent victims first, and within one urgency the shortest walk.

Within a group the order is an open shortest Hamiltonian path from the current position, solved
exactly by Held-Karp dynamic programming (the paper's formulation, O(N^2 2^N)) up to
``EXACT_LIMIT`` victims; larger groups use nearest neighbour improved by 2-opt, which is not
guaranteed optimal. Distances are straight lines in the site frame.
"""

import math
from collections.abc import Sequence
from dataclasses import dataclass
from itertools import groupby

import numpy as np
import numpy.typing as npt

Point = tuple[float, float]
EXACT_LIMIT = 15


@dataclass(frozen=True)
class Stop:
    victim_id: int
    priority: int  # smaller is visited first (e.g. acuity; unknown acuity sorts last)
    at: Point


def plan_route(start: Point, stops: Sequence[Stop]) -> tuple[list[Stop], str]:
    """The visiting order and which method ordered the largest group ("exact" or "heuristic")."""
    order: list[Stop] = []
    method = "exact"
    here = start
    for _priority, group in groupby(sorted(stops, key=lambda s: s.priority), key=lambda s: s.priority):
        members = list(group)
        if len(members) > EXACT_LIMIT:
            method = "heuristic"
            path = two_opt(here, nearest_neighbour(here, [m.at for m in members]), [m.at for m in members])
        else:
            path = held_karp(here, [m.at for m in members])
        order.extend(members[i] for i in path)
        here = order[-1].at if order else here
    return order, method


def path_length(start: Point, points: Sequence[Point], order: Sequence[int]) -> float:
    total, here = 0.0, start
    for index in order:
        total += math.dist(here, points[index])
        here = points[index]
    return total


def held_karp(start: Point, points: Sequence[Point]) -> list[int]:
    """Exact shortest open path from start through every point (bitmask dynamic programming).

    cost[mask, k] is the shortest path from start that visits exactly the points in mask and ends at
    k; it is pulled from the best cost[mask without k, j] + d(j, k). numpy does the inner minimum.
    """
    n = len(points)
    if n == 0:
        return []
    coords = np.asarray(points, dtype=float)
    between = np.linalg.norm(coords[:, None, :] - coords[None, :, :], axis=2)
    cost = np.full((1 << n, n), np.inf)
    came_from = np.full((1 << n, n), -1, dtype=np.int64)
    for k in range(n):
        cost[1 << k, k] = math.dist(start, points[k])
    for mask in range(1, 1 << n):
        members = [k for k in range(n) if mask >> k & 1]
        if len(members) < 2:
            continue
        for k in members:
            via = cost[mask ^ (1 << k)] + between[:, k]
            j = int(np.argmin(via))
            cost[mask, k], came_from[mask, k] = via[j], j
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
    left, order, here = set(range(len(points))), [], start
    while left:
        nearest = min(left, key=lambda i: (math.dist(here, points[i]), i))
        order.append(nearest)
        left.remove(nearest)
        here = points[nearest]
    return order


def two_opt(start: Point, order: list[int], points: Sequence[Point], max_rounds: int = 50) -> list[int]:
    """Reverse segments while that shortens the open path (a local optimum, bounded in rounds)."""
    best = list(order)
    for _ in range(max_rounds):
        improved = False
        for i in range(len(best) - 1):
            for j in range(i + 1, len(best)):
                candidate = best[:i] + best[i : j + 1][::-1] + best[j + 1 :]
                if path_length(start, points, candidate) < path_length(start, points, best) - 1e-9:
                    best, improved = candidate, True
        if not improved:
            break
    return best
