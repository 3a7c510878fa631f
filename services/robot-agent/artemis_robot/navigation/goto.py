"""Walk to a goal point with ultrasonic obstacle avoidance.

Head for the goal with the P yaw controller; when the ranger reports something nearer than
``obstacle_m``, stop, turn away for a moment (toward the goal's side) and walk on a little before
heading for the goal again. Small and stateful only in the avoidance timer.
"""

import math
from dataclasses import dataclass

from artemis_robot.backend.base import VelocityCommand
from artemis_robot.control.yaw import forward_speed, p_yaw_rate, wrap
from artemis_robot.localisation.dead_reckoning import Pose


@dataclass(frozen=True)
class GotoConfig:
    cruise_m_s: float = 0.6
    yaw_gain: float = 1.5
    max_yaw_rate_rad_s: float = 1.0
    turn_in_place_rad: float = 0.7
    obstacle_m: float = 0.8
    avoid_turn_s: float = 1.2
    avoid_walk_s: float = 1.5
    reached_m: float = 0.8


class Goto:
    def __init__(self, config: GotoConfig | None = None) -> None:
        self.config = config or GotoConfig()
        self._turn_until = -1.0
        self._walk_until = -1.0
        self._turn_sign = 1.0

    def reached(self, pose: Pose, goal: tuple[float, float]) -> bool:
        return math.dist((pose.x_m, pose.y_m), goal) <= self.config.reached_m

    def command(
        self, t: float, pose: Pose, goal: tuple[float, float], range_m: float | None
    ) -> VelocityCommand:
        cfg = self.config
        bearing = wrap(math.atan2(goal[1] - pose.y_m, goal[0] - pose.x_m) - pose.yaw_rad)
        if range_m is not None and range_m < cfg.obstacle_m and t >= self._turn_until:
            self._turn_sign = 1.0 if bearing >= 0 else -1.0
            self._turn_until = t + cfg.avoid_turn_s
            self._walk_until = self._turn_until + cfg.avoid_walk_s
        if t < self._turn_until:
            return VelocityCommand(0.0, 0.0, self._turn_sign * cfg.max_yaw_rate_rad_s)
        if t < self._walk_until:
            return VelocityCommand(cfg.cruise_m_s * 0.6, 0.0, 0.0)
        speed = forward_speed(bearing, cfg.cruise_m_s, cfg.turn_in_place_rad)
        return VelocityCommand(speed, 0.0, p_yaw_rate(bearing, cfg.yaw_gain, cfg.max_yaw_rate_rad_s))
