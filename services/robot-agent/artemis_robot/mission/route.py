"""Pure geometry for the scripted mission: visiting order and poses along straight legs."""

import math
from collections.abc import Iterator, Sequence

Point = tuple[float, float]


def nearest_neighbour_order(start: Point, targets: Sequence[Point]) -> list[int]:
    """Indices of targets in greedy nearest-first order from start."""
    left = list(range(len(targets)))
    order: list[int] = []
    here = start
    while left:
        nearest = min(left, key=lambda i: math.dist(here, targets[i]))
        order.append(nearest)
        left.remove(nearest)
        here = targets[nearest]
    return order


def standoff(start: Point, target: Point, distance_m: float) -> Point:
    """The point distance_m short of target on the line from start (start itself if closer)."""
    length = math.dist(start, target)
    if length <= distance_m:
        return start
    f = (length - distance_m) / length
    return start[0] + f * (target[0] - start[0]), start[1] + f * (target[1] - start[1])


def leg(start: Point, end: Point, speed_m_s: float, dt_s: float) -> Iterator[tuple[float, float, float]]:
    """Poses (x, y, yaw) every dt_s along a straight leg at constant speed, ending exactly at end."""
    length = math.dist(start, end)
    yaw = math.atan2(end[1] - start[1], end[0] - start[0]) if length > 0 else 0.0
    steps = max(1, math.ceil(length / (speed_m_s * dt_s)))
    for k in range(1, steps + 1):
        f = k / steps
        yield start[0] + f * (end[0] - start[0]), start[1] + f * (end[1] - start[1]), yaw
