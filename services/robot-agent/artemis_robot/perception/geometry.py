"""Pure camera geometry: bearing from an image column, range from an apparent size."""

import math

# Distance between BlazePose's shoulder landmarks on the victim figures, calibrated on rendered
# frames at known distances (the photos' shoulders span less of the panel than a real adult's).
SHOULDER_WIDTH_M = 0.21


def focal_px(width_px: int, horizontal_fov_rad: float) -> float:
    return (width_px / 2) / math.tan(horizontal_fov_rad / 2)


def bearing_from_column(x_px: float, width_px: int, horizontal_fov_rad: float) -> float:
    """Bearing of an image column relative to the optical axis, positive to the left (CCW)."""
    return -math.atan((x_px - width_px / 2) / focal_px(width_px, horizontal_fov_rad))


def range_from_size(size_px: float, true_size_m: float, width_px: int, horizontal_fov_rad: float) -> float:
    """Pinhole range of an object of known size; raises ValueError for a size of zero pixels."""
    if size_px <= 0:
        raise ValueError("size_px must be positive")
    return true_size_m * focal_px(width_px, horizontal_fov_rad) / size_px


def site_point(pose: tuple[float, float, float], bearing_rad: float, range_m: float) -> tuple[float, float]:
    """Where something lies in the site frame, seen from pose (x, y, yaw) at bearing and range."""
    x, y, yaw = pose
    return x + range_m * math.cos(yaw + bearing_rad), y + range_m * math.sin(yaw + bearing_rad)
