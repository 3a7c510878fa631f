"""Where to search next: farthest-point sampling, and two baselines behind the same interface.

* ``FarthestPointPlanner`` — the paper's strategy: the unexplored cell farthest from everything
  seen so far (a distance transform of the coverage map), traded off against the walk to get there
  with ``travel_weight`` (0 = pure farthest-point sampling). The walk is the grid path around the
  rubble known so far (a wavefront, ``navigation.grid_path``; without the robot's margin where only
  the margin closes the way, as the path follower walks it), so ground that cannot be reached
  is never chosen.
* ``SweepPlanner`` — a boustrophedon (lawn-mower) sweep in lanes two footprints apart.
* ``RandomWalkPlanner`` — random goals a few metres away.

A planner returns the next goal (x, y) or None when coverage reached ``stop_fraction``.
"""

import math
import random
from typing import Protocol

import numpy as np
import numpy.typing as npt
from scipy.ndimage import distance_transform_edt

from artemis_robot.navigation.grid_path import inflate, margins, nearest_free, wavefront
from artemis_robot.search.coverage import CoverageMap

Point = tuple[float, float]


class Planner(Protocol):
    name: str
    stop_fraction: float

    def next_goal(self, here: Point, coverage: CoverageMap) -> Point | None: ...


class FarthestPointPlanner:
    name = "fps"

    def __init__(
        self, stop_fraction: float = 0.9, travel_weight: float = 1.0, robot_radius_cells: int = 1
    ) -> None:
        self.stop_fraction = stop_fraction
        self.travel_weight = travel_weight
        self.robot_radius_cells = robot_radius_cells

    def next_goal(self, here: Point, coverage: CoverageMap) -> Point | None:
        open_ground = coverage.unexplored()
        if coverage.fraction_seen() >= self.stop_fraction or not open_ground.any():
            return None
        # Distance (m) of every cell from the nearest seen cell: the farthest-point criterion.
        from_seen = distance_transform_edt(open_ground) * coverage.cell_m
        for radius in margins(self.robot_radius_cells):  # as the path follower will walk it
            travel = self._walking_distance(here, coverage, radius)
            reachable = np.isfinite(travel)
            walk = np.where(reachable, travel, 0.0)
            score = np.where(open_ground & reachable, from_seen - self.travel_weight * walk, -np.inf)
            if np.isfinite(score).any():
                row, col = np.unravel_index(int(np.argmax(score)), score.shape)
                return coverage.centre_of(int(row), int(col))
        return None  # what is left cannot be reached around the known rubble

    def _walking_distance(
        self, here: Point, coverage: CoverageMap, radius_cells: int
    ) -> npt.NDArray[np.float64]:
        """Metres to walk from here to every cell around the known rubble (inf: unreachable)."""
        free = ~inflate(coverage.blocked, radius_cells)
        cell = coverage.cell_of(*here)
        start = nearest_free(free, cell, 3) if cell is not None else None
        if start is None:
            xs, ys = coverage.cell_centres()
            return np.asarray(np.hypot(xs - here[0], ys - here[1]), dtype=np.float64)
        free[start] = True
        dist, _pred = wavefront(free, start)
        return np.asarray(dist * coverage.cell_m, dtype=np.float64)


class SweepPlanner:
    name = "sweep"

    def __init__(self, width_m: float, height_m: float, lane_m: float, stop_fraction: float = 0.9) -> None:
        self.stop_fraction = stop_fraction
        margin = lane_m / 2
        lanes = max(1, math.ceil((height_m - 2 * margin) / lane_m) + 1)
        self._goals: list[Point] = []
        for k in range(lanes):
            y = min(height_m - margin, margin + k * lane_m)
            ends = [(margin, y), (width_m - margin, y)]
            self._goals += ends if k % 2 == 0 else ends[::-1]
        self._next = 0

    def next_goal(self, here: Point, coverage: CoverageMap) -> Point | None:
        if coverage.fraction_seen() >= self.stop_fraction or self._next >= len(self._goals):
            return None
        goal = self._goals[self._next]
        self._next += 1
        return goal


class RandomWalkPlanner:
    name = "random"

    def __init__(self, width_m: float, height_m: float, seed: int, stop_fraction: float = 0.9) -> None:
        self.stop_fraction = stop_fraction
        self._size = (width_m, height_m)
        self._rng = random.Random(seed)

    def next_goal(self, here: Point, coverage: CoverageMap) -> Point | None:
        if coverage.fraction_seen() >= self.stop_fraction:
            return None
        heading = self._rng.uniform(-math.pi, math.pi)
        step = self._rng.uniform(3.0, 10.0)
        x = min(self._size[0] - 0.5, max(0.5, here[0] + step * math.cos(heading)))
        y = min(self._size[1] - 0.5, max(0.5, here[1] + step * math.sin(heading)))
        return x, y
