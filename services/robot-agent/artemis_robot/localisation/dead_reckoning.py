"""Dead reckoning: heading from the gyro, translation from leg odometry (else the command).

The gyro gives the heading far better than integrating commanded yaw. Translation comes from the
body's own velocity estimate when it has one (the Go1's leg odometry, HighState.velocity; the
simulated body's noisy equivalent): a robot pushing against rubble it has not seen is then known
not to move. Without one, the velocity command held over the interval is integrated, and every
push against rubble becomes drift. The gyro's turn-on bias is estimated while the robot stands
still at the start (``calibrate``); what is left of it, and leg slip, is the drift that
bench/bench_localisation.py measures. Each step also grows the pose's error covariance
(``localisation.drift``), so the robot can say how far off it may be.
"""

import math
from collections.abc import Sequence
from dataclasses import dataclass

from artemis_robot.backend.base import VelocityCommand
from artemis_robot.localisation.drift import DriftModel, PoseCovariance


@dataclass(frozen=True)
class Pose:
    x_m: float
    y_m: float
    yaw_rad: float


def gyro_bias(still_yaw_rates: Sequence[float]) -> float:
    """The mean yaw rate of a body that stands still is its gyro bias."""
    if not still_yaw_rates:
        raise ValueError("still_yaw_rates: need at least one sample")
    return sum(still_yaw_rates) / len(still_yaw_rates)


class DeadReckoner:
    def __init__(self, start: Pose, gyro_bias_rad_s: float = 0.0, drift: DriftModel | None = None) -> None:
        self.pose = start
        self.bias = gyro_bias_rad_s
        self.uncertainty = PoseCovariance(drift or DriftModel())
        self.distance_m = 0.0
        self._t: float | None = None
        self._cmd = VelocityCommand(0.0, 0.0, 0.0)
        self._legs: tuple[float, float] | None = None

    def update(
        self,
        t: float,
        yaw_rate_rad_s: float,
        command: VelocityCommand,
        body_velocity_m_s: tuple[float, float] | None = None,
    ) -> Pose:
        """Advance to time t with the gyro's yaw rate and, when known, the measured body velocity;
        ``command`` is what was sent just now."""
        if self._t is not None and t > self._t:
            dt = t - self._t
            yaw_mid = self.pose.yaw_rad + (yaw_rate_rad_s - self.bias) * dt / 2
            c, s = math.cos(yaw_mid), math.sin(yaw_mid)
            vx, vy = self._velocity_over_interval(body_velocity_m_s)
            self.pose = Pose(
                x_m=self.pose.x_m + (c * vx - s * vy) * dt,
                y_m=self.pose.y_m + (s * vx + c * vy) * dt,
                yaw_rad=math.remainder(self.pose.yaw_rad + (yaw_rate_rad_s - self.bias) * dt, math.tau),
            )
            self.distance_m += math.hypot(vx, vy) * dt
            self.uncertainty.predict(dt, yaw_mid, (vx, vy))
        self._t = t
        self._cmd, self._legs = command, body_velocity_m_s
        return self.pose

    def hold(self, t: float) -> None:
        """The body stood still until t (beside a victim): nothing to integrate, whatever the
        gyro's noise would add over a long gap."""
        if self._t is not None:
            self.uncertainty.stand(t - self._t)
        self._t = t
        self._cmd, self._legs = VelocityCommand(0.0, 0.0, 0.0), None

    def calibrate(self, t: float, still_yaw_rates: Sequence[float]) -> None:
        """The body stood still until t, these readings taken meanwhile: learn the bias afresh, and
        how well it is now known (after the old one wandered over the stand, not before)."""
        self.hold(t)
        self.bias = gyro_bias(still_yaw_rates)
        self.uncertainty.calibrated(len(still_yaw_rates))

    def _velocity_over_interval(self, measured: tuple[float, float] | None) -> tuple[float, float]:
        if measured is None:
            return self._cmd.vx_m_s, self._cmd.vy_m_s
        before = self._legs or measured  # trapezoid between the last two measurements
        return (before[0] + measured[0]) / 2, (before[1] + measured[1]) / 2
