"""Is a sighting someone already reached? A line-of-sight test, pure geometry."""

import math
from collections.abc import Iterable


def sight_passes_near(
    origin: tuple[float, float],
    heading_rad: float,
    reach_m: float,
    people: Iterable[tuple[float, float]],
    radius_m: float,
) -> bool:
    """True when the ray from ``origin`` along ``heading_rad``, out to ``reach_m``, passes within
    ``radius_m`` of any of ``people``.

    The whole ray is checked, not the one point at the estimated range: the image range is too
    rough close by (shoulders leave the frame) to say which point the person is at.
    """
    ux, uy = math.cos(heading_rad), math.sin(heading_rad)
    for px, py in people:
        dx, dy = px - origin[0], py - origin[1]
        along = min(reach_m, max(0.0, dx * ux + dy * uy))
        if math.hypot(dx - along * ux, dy - along * uy) < radius_m:
            return True
    return False
