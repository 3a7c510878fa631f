"""Where the victim is: the robot's pose plus the ultrasonic range straight ahead at arrival."""

import math

from artemis_robot.localisation.dead_reckoning import Pose

RANGER_AHEAD_OF_CENTRE_M = 0.33  # the ranger sits at the front of the body
BODY_DEPTH_M = 0.05  # the echo comes from the near surface; the person's centre is a little beyond


def victim_position(pose: Pose, range_m: float, bearing_rad: float = 0.0) -> tuple[float, float]:
    reach = RANGER_AHEAD_OF_CENTRE_M + range_m + BODY_DEPTH_M
    heading = pose.yaw_rad + bearing_rad
    return pose.x_m + reach * math.cos(heading), pose.y_m + reach * math.sin(heading)


def location_uncertainty_m(distance_travelled_m: float, range_m: float) -> float:
    """A 1-sigma guess: dead-reckoning drift grows with distance, plus the ranger's and body's size."""
    return round(0.3 + 0.02 * distance_travelled_m + 0.02 * range_m, 2)
