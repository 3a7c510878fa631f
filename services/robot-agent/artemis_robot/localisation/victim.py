"""Where the victim is: the robot's pose plus the ultrasonic range straight ahead at arrival."""

import math

from artemis_robot.localisation.dead_reckoning import Pose
from artemis_robot.localisation.drift import PoseCovariance
from artemis_shared.messages import MAX_LOCATION_UNCERTAINTY_M

RANGER_AHEAD_OF_CENTRE_M = 0.33  # the ranger sits at the front of the body
BODY_DEPTH_M = 0.05  # the echo comes from the near surface; the person's centre is a little beyond
# The echo is off whichever part of the person is nearest, and the robot may stand at a head, a
# side or the feet: the person's centre lies within about half a body length of where it points.
PERSON_EXTENT_SD_M = 0.3
RANGER_SD_M, RANGER_SD_PER_M = 0.01, 0.01  # an HC-SR04-class ranger


def victim_position(pose: Pose, range_m: float, bearing_rad: float = 0.0) -> tuple[float, float]:
    reach = RANGER_AHEAD_OF_CENTRE_M + range_m + BODY_DEPTH_M
    heading = pose.yaw_rad + bearing_rad
    return pose.x_m + reach * math.cos(heading), pose.y_m + reach * math.sin(heading)


def _drive_bound_m(uncertainty: PoseCovariance, driven_m: float) -> float:
    """How far apart (1-sigma) the reckoned and the true body can be, whatever the linearised
    covariance says: they left starts the start's spread apart and each went about ``driven_m``.
    Without the start's spread a robot set down by hand said 0 m before its first step."""
    return uncertainty.model.start_position_sd_m + 2 * driven_m


def pose_uncertainty_m(uncertainty: PoseCovariance, driven_m: float) -> float:
    """The robot's own 1-sigma, worst direction, bounded as below."""
    bound = _drive_bound_m(uncertainty, driven_m)
    return round(min(uncertainty.position_sd_m(), bound, MAX_LOCATION_UNCERTAINTY_M), 2)


def location_uncertainty_m(
    uncertainty: PoseCovariance, pose: Pose, range_m: float, driven_m: float, bearing_rad: float = 0.0
) -> float:
    """A 1-sigma, worst direction: the pose's drift carried out to the person, the ranger's
    noise, and the person's own extent."""
    reach = RANGER_AHEAD_OF_CENTRE_M + range_m + BODY_DEPTH_M
    along = math.hypot(RANGER_SD_M + RANGER_SD_PER_M * range_m, PERSON_EXTENT_SD_M)
    sd = uncertainty.point_ahead_sd_m(reach, pose.yaw_rad + bearing_rad, along, PERSON_EXTENT_SD_M)
    # Linearised, a heading lost altogether grows without bound (``_drive_bound_m``).
    bound = _drive_bound_m(uncertainty, driven_m) + reach + PERSON_EXTENT_SD_M
    return round(min(sd, bound, MAX_LOCATION_UNCERTAINTY_M), 2)
