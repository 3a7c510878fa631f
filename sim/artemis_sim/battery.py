"""The simulated robot's battery: a charge that falls linearly with world time, idle or walking.

A Go1's pack lasts 1-2.5 h, the more it walks the shorter; the model takes one endurance for both
(default 90 min). It is there so the agent's low-battery return can run in the simulated world
(a test sets the endurance to a minute) and the tablet shows a charge that falls; it is not a
model of a real pack's discharge curve.
"""

DEFAULT_ENDURANCE_S = 90 * 60.0


def charge_pct(world_time_s: float, endurance_s: float = DEFAULT_ENDURANCE_S) -> float:
    """Per cent left after ``world_time_s`` of a full pack that lasts ``endurance_s``."""
    if endurance_s <= 0:
        raise ValueError(f"battery endurance must be positive, got {endurance_s} s")
    return max(0.0, 100.0 * (1.0 - world_time_s / endurance_s))
