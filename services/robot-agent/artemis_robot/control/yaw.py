"""The proportional yaw controller of Algorithm 1: turn rate proportional to the bearing error."""

import math


def wrap(angle_rad: float) -> float:
    """An angle in [-pi, pi]."""
    return math.remainder(angle_rad, math.tau)


def p_yaw_rate(bearing_rad: float, gain: float, max_rate_rad_s: float) -> float:
    """Yaw rate that turns the robot toward a bearing (positive = left), clamped to the body's limit."""
    if gain < 0 or max_rate_rad_s <= 0:
        raise ValueError("gain must be >= 0 and max_rate_rad_s > 0")
    return max(-max_rate_rad_s, min(max_rate_rad_s, gain * wrap(bearing_rad)))


def forward_speed(bearing_rad: float, cruise_m_s: float, turn_in_place_rad: float) -> float:
    """Walk forward only when roughly facing the target, slower the larger the error."""
    error = abs(wrap(bearing_rad))
    if error >= turn_in_place_rad:
        return 0.0
    return cruise_m_s * math.cos(error)
