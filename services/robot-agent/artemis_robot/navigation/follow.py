"""Walk to a goal along a grid path around the rubble seen so far, with an escape when blocked.

Each tick the rangefinder's echo is written into the coverage map's ``blocked`` layer
(``mark_echo``); the follower plans a shortest path on that layer grown by the robot's radius, or
not grown where only that margin closes the way (``grid_path.margins``), and replans whenever the
layer changed under its path or the goal moved. Between waypoints it steers with the P yaw
controller. A goal in the rubble gets a path to the open cell nearest it; standing there, the
follower says no way nearer is known, as it does when there is no path at all.

Escape behaviour: an echo nearer than ``backoff_m`` backs the robot off; an echo nearer than
``obstacle_m`` straight ahead stops forward motion (the echo has usually put that rubble on the
map, so the next plan goes round it); a robot that wants to walk forward, whether it commands it or
such an echo holds it, and does not move for ``stuck_s`` marks the ground ahead as blocked and
backs off. The hold alone is not enough: the site wall's echo falls outside the map and changes no
plan, and a robot once stood facing it for ten minutes, its waypoint on the grid's edge row between
mapped rubble and the wall.
"""

import math
from dataclasses import dataclass

import numpy as np

from artemis_robot.backend.base import VelocityCommand
from artemis_robot.control.yaw import forward_speed, p_yaw_rate, wrap
from artemis_robot.localisation.dead_reckoning import Pose
from artemis_robot.navigation.grid_path import inflate, margins, nearest_free, path_from, simplify, wavefront
from artemis_robot.search.coverage import CoverageMap

Point = tuple[float, float]


@dataclass(frozen=True)
class FollowConfig:
    cruise_m_s: float = 0.6
    yaw_gain: float = 1.5
    max_yaw_rate_rad_s: float = 1.0
    turn_in_place_rad: float = 0.7
    robot_radius_cells: int = 1  # the body (0.64 x 0.3 m) grown onto 0.5 m cells
    waypoint_m: float = 0.45
    reached_m: float = 0.8
    # On the last waypoint of a path that stops short of its goal: nearer than a waypoint is passed
    # (``waypoint_m``), as that cell may still bring the goal within ``reached_m``.
    path_end_m: float = 0.2
    obstacle_m: float = 0.8
    backoff_m: float = 0.35
    backoff_s: float = 0.8
    stuck_s: float = 3.0
    echo_trust_m: float = 2.0  # farther echoes are too wide (10 degree cone) to place on the map
    ranger_ahead_m: float = 0.33  # the ranger sits at the body's front


def mark_echo(coverage: CoverageMap, pose: Pose, range_m: float | None, cfg: FollowConfig) -> bool:
    """Put the rubble the ranger hit on the map; True when that cell was new."""
    if range_m is None or range_m > cfg.echo_trust_m:
        return False
    reach = range_m + cfg.ranger_ahead_m + coverage.cell_m / 2  # the echo is the rubble's near face
    cell = coverage.cell_of(
        pose.x_m + reach * math.cos(pose.yaw_rad), pose.y_m + reach * math.sin(pose.yaw_rad)
    )
    if cell is None or coverage.blocked[cell]:
        return False
    coverage.blocked[cell] = True
    return True


class PathFollower:
    def __init__(self, config: FollowConfig | None = None) -> None:
        self.config = config or FollowConfig()
        self._goal: Point | None = None
        self._waypoints: list[Point] = []
        self._planned_blocked = -1
        self._backoff_until = -1.0
        self._progress: tuple[float, float, float] | None = None  # (t, x, y) when last moving
        self._walking = False  # the last command wanted forward motion (perhaps held by an echo)

    @property
    def waypoints(self) -> tuple[Point, ...]:
        """What is left of the path last planned (site metres), the goal last."""
        return tuple(self._waypoints)

    def reached(self, pose: Pose, goal: Point) -> bool:
        return math.dist((pose.x_m, pose.y_m), goal) <= self.config.reached_m

    def command(
        self, t: float, pose: Pose, goal: Point, range_m: float | None, coverage: CoverageMap
    ) -> VelocityCommand | None:
        """The next velocity command toward goal; None when no path to it (or nearer it) is known."""
        cfg = self.config
        mark_echo(coverage, pose, range_m, cfg)
        if t < self._backoff_until:
            return VelocityCommand(-0.25, 0.0, 0.0)
        if range_m is not None and range_m < cfg.backoff_m:
            self._backoff_until = t + cfg.backoff_s
            return VelocityCommand(-0.25, 0.0, 0.0)
        self._check_stuck(t, pose, coverage)
        replan = goal != self._goal or self._path_invalid(coverage)
        if replan and not self._plan(pose, goal, coverage):
            return None
        if self._as_near_as_it_gets(pose):
            return None
        return self._steer(pose, range_m)

    def _as_near_as_it_gets(self, pose: Pose) -> bool:
        """At the end of a path that stops short of a goal in the rubble: no way nearer is known.

        Steered on at that last waypoint, the robot dithered round it until the goal timed out
        (45 s), never within ``reached_m`` of the goal.
        """
        if self._waypoints[-1] == self._goal or len(self._waypoints) > 1:
            return False
        return math.dist(self._waypoints[0], (pose.x_m, pose.y_m)) < self.config.path_end_m

    def _check_stuck(self, t: float, pose: Pose, coverage: CoverageMap) -> None:
        last = self._progress
        if last is None or not self._walking or math.dist(last[1:], (pose.x_m, pose.y_m)) > 0.15:
            self._progress = (t, pose.x_m, pose.y_m)
            return
        if t - last[0] > self.config.stuck_s:
            ahead = 0.6
            coverage.mark_blocked(
                pose.x_m + ahead * math.cos(pose.yaw_rad), pose.y_m + ahead * math.sin(pose.yaw_rad)
            )
            self._backoff_until = t + self.config.backoff_s
            self._progress = (t, pose.x_m, pose.y_m)

    def _path_invalid(self, coverage: CoverageMap) -> bool:
        return int(np.count_nonzero(coverage.blocked)) != self._planned_blocked or not self._waypoints

    def _plan(self, pose: Pose, goal: Point, coverage: CoverageMap) -> bool:
        """A path with the robot's margin round the rubble mapped, else one without (``margins``)."""
        self._goal, self._waypoints = goal, []
        self._planned_blocked = int(np.count_nonzero(coverage.blocked))
        return any(
            self._plan_with(pose, goal, coverage, radius)
            for radius in margins(self.config.robot_radius_cells)
        )

    def _plan_with(self, pose: Pose, goal: Point, coverage: CoverageMap, radius_cells: int) -> bool:
        free = ~inflate(coverage.blocked, radius_cells)
        here, there = coverage.cell_of(pose.x_m, pose.y_m), coverage.cell_of(*goal)
        start = nearest_free(free, here, 3) if here is not None else None
        end = nearest_free(free, there, 4) if there is not None else None
        if start is None or end is None:
            return False
        free[start] = True
        _dist, pred = wavefront(free, start)
        cells = path_from(pred, coverage.shape, start, end)
        if cells is None:
            return False
        self._waypoints = [coverage.centre_of(*c) for c in simplify(cells, free)[1:]]
        if end == there:
            self._waypoints.append(goal)
        # Empty when the robot already stands on the open cell nearest a goal inside the rubble: that
        # is no way nearer (once steered at its own position, it walked along the site's x axis).
        return bool(self._waypoints)

    def _steer(self, pose: Pose, range_m: float | None) -> VelocityCommand:
        cfg = self.config
        while (
            len(self._waypoints) > 1 and math.dist(self._waypoints[0], (pose.x_m, pose.y_m)) < cfg.waypoint_m
        ):
            self._waypoints.pop(0)
        target = self._waypoints[0]
        bearing = wrap(math.atan2(target[1] - pose.y_m, target[0] - pose.x_m) - pose.yaw_rad)
        speed = forward_speed(bearing, cfg.cruise_m_s, cfg.turn_in_place_rad)
        # Wanting to walk is what the stuck check watches, also when the echo below holds the robot:
        # an echo that changes no plan (the site wall's falls outside the map) would hold it for ever.
        self._walking = speed > 0.05
        if range_m is not None and range_m < cfg.obstacle_m and abs(bearing) < cfg.turn_in_place_rad:
            speed = 0.0  # rubble straight ahead: turn on the spot while the new plan takes effect
        return VelocityCommand(speed, 0.0, p_yaw_rate(bearing, cfg.yaw_gain, cfg.max_yaw_rate_rad_s))
