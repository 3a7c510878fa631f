"""Drive no faster than the camera is watched.

While searching, BlazePose looks at one region of a frame per tick (perception/detector.py: the
whole frame, then the three horizon tiles in turn), so the agent sees its whole view once every
``regions`` frames it processes: one scan. The search's speeds (0.6 m/s, 1 rad/s) suit the 15
frames/s the camera gives. On a loaded CPU the agent keeps up with fewer, and at 3 frames/s a robot
turning at 1 rad/s swings its view by a whole field of view within one scan: a person crosses the
view while the detector looks at other tiles, the ground is marked seen and nobody is reported.
A slow CI run on 2026-12-20 looked like that (both robots marked 93% of the site seen in 51 s and
reached nobody; idle, each reaches its victim in about 30 s), though its frame rate was not logged.

So a search command is scaled down, forward speed and turn together (the same path, driven
slower), until one scan turns the view by at most ``turn_per_scan_fov`` of its width and moves the
body by at most ``travel_per_scan_m``. At 15 frames/s neither limit binds; backing away from rubble
is never slowed.
"""

from dataclasses import dataclass

from artemis_robot.backend.base import VelocityCommand


@dataclass(frozen=True)
class PaceConfig:
    # A quarter of the view per scan: a person crossing it stays inside each horizon tile for about
    # two of that tile's looks.
    turn_per_scan_fov: float = 0.25
    travel_per_scan_m: float = 0.5  # a sixth of the camera footprint's depth (AgentConfig.see_range_m)
    smoothing: float = 0.2  # weight of the newest frame gap in the running mean


class FrameRate:
    """The running mean of the gaps between the frames the agent processed, in mission time."""

    def __init__(self, smoothing: float) -> None:
        if not 0.0 < smoothing <= 1.0:
            raise ValueError(f"smoothing must be in (0, 1], got {smoothing}")
        self._smoothing = smoothing
        self._last_t: float | None = None
        self.gap_s: float | None = None

    def frame(self, t: float) -> None:
        if self._last_t is not None and t > self._last_t:
            gap = t - self._last_t
            self.gap_s = gap if self.gap_s is None else self.gap_s + self._smoothing * (gap - self.gap_s)
        self._last_t = t

    def pause(self) -> None:
        """The next frame follows a stretch with no ticks (an interview): no gap is measured to it."""
        self._last_t = None


def paced(
    cmd: VelocityCommand, scan_s: float | None, horizontal_fov_rad: float, cfg: PaceConfig
) -> VelocityCommand:
    """``cmd`` scaled so one scan of ``scan_s`` turns and moves the robot no more than ``cfg`` allows."""
    if scan_s is None or scan_s <= 0.0 or cmd.vx_m_s < 0.0:
        return cmd
    speed = abs(complex(cmd.vx_m_s, cmd.vy_m_s))
    turn = abs(cmd.yaw_rate_rad_s)
    factor = 1.0
    if speed > 0.0:
        factor = min(factor, cfg.travel_per_scan_m / (speed * scan_s))
    if turn > 0.0:
        factor = min(factor, cfg.turn_per_scan_fov * horizontal_fov_rad / (turn * scan_s))
    if factor >= 1.0:
        return cmd
    return VelocityCommand(cmd.vx_m_s * factor, cmd.vy_m_s * factor, cmd.yaw_rate_rad_s * factor)
