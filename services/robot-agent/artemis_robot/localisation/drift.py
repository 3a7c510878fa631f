"""How far the dead-reckoned pose may be off: the error covariance, grown step by step.

The reckoner's errors have four causes, each with a state here:

* the gyro's bias left after calibration (``b``), which turns into heading error (``theta``) as time
  passes, and which wanders as a random walk until the next calibration;
* the gyro's white noise, integrated into the heading at every step;
* leg odometry's scale error per body axis (``sx``, ``sy``: a fixed few percent per robot) and its
  white noise, which turn into position error as the body moves.

Heading error turns every later metre driven into lateral error, so the position error grows faster
than the distance: with the bias walk, the heading's spread grows as t^1.5. This is the prediction
step of an extended Kalman filter on the error state (as in PythonRobotics' EKF localisation), with
no correction step: the robot has nothing to fix its position by. The noise parameters are the
robot's belief about its sensors (``DriftModel``); bench/bench_localisation.py checks how often the
simulated robots' true error falls within the sigma this gives.
"""

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

X, Y, THETA, BIAS, SCALE_X, SCALE_Y = range(6)


@dataclass(frozen=True)
class DriftModel:
    """The sensors' errors as the robot believes them (1-sigma each).

    The defaults are the consumer-MEMS, BMI088-class figures the simulated IMU and legs are built
    with (artemis_sim.noise); a real body's should come from its own gyro's Allan variance and a
    measured walk, since a guess that is too small makes the stated uncertainty a false comfort.
    """

    gyro_white_rad_s: float = 0.004  # per sample
    gyro_initial_bias_rad_s: float = 0.003  # before any calibration
    gyro_bias_walk_rad_s_sqrt_s: float = 2e-4
    odometry_scale_sd: float = 0.03  # per body axis, fixed per robot
    odometry_white_m_s: float = 0.02  # per sample
    start_position_sd_m: float = 0.0  # where it was set down (exact in the simulator)
    start_heading_sd_rad: float = 0.0  # which way it was pointed


Matrix = npt.NDArray[np.float64]


class PoseCovariance:
    """The covariance of (x, y, heading, gyro bias, odometry scale x, y) errors of a reckoned pose."""

    def __init__(self, model: DriftModel) -> None:
        self.model = model
        self.p: Matrix = np.zeros((6, 6))
        self.p[X, X] = self.p[Y, Y] = model.start_position_sd_m**2
        self.p[THETA, THETA] = model.start_heading_sd_rad**2
        self.p[BIAS, BIAS] = model.gyro_initial_bias_rad_s**2
        self.p[SCALE_X, SCALE_X] = self.p[SCALE_Y, SCALE_Y] = model.odometry_scale_sd**2

    def predict(self, dt: float, yaw_rad: float, body_velocity_m_s: tuple[float, float]) -> None:
        """One step of the reckoner: dt seconds at this heading and body velocity."""
        c, s = math.cos(yaw_rad), math.sin(yaw_rad)
        vx, vy = body_velocity_m_s
        step = np.eye(6)
        # A heading error swings the step driven; a scale error stretches it along its own axis.
        step[X, THETA], step[Y, THETA] = (-s * vx - c * vy) * dt, (c * vx - s * vy) * dt
        step[X, SCALE_X], step[X, SCALE_Y] = c * vx * dt, -s * vy * dt
        step[Y, SCALE_X], step[Y, SCALE_Y] = s * vx * dt, c * vy * dt
        step[THETA, BIAS] = dt
        m = self.model
        noise = np.zeros((6, 6))
        noise[X, X] = noise[Y, Y] = (m.odometry_white_m_s * dt) ** 2
        noise[THETA, THETA] = (m.gyro_white_rad_s * dt) ** 2
        noise[BIAS, BIAS] = m.gyro_bias_walk_rad_s_sqrt_s**2 * dt
        self.p = step @ self.p @ step.T + noise

    def stand(self, seconds: float) -> None:
        """The body stood still and nothing was integrated; only the bias wandered on."""
        self.p[BIAS, BIAS] += self.model.gyro_bias_walk_rad_s_sqrt_s**2 * max(0.0, seconds)

    def calibrated(self, samples: int) -> None:
        """The bias was just re-learnt from ``samples`` still readings: what is left of it is their
        white noise averaged, and owes nothing to the old estimate."""
        self.p[BIAS, :] = self.p[:, BIAS] = 0.0
        self.p[BIAS, BIAS] = self.model.gyro_white_rad_s**2 / max(1, samples)

    @property
    def heading_sd_rad(self) -> float:
        return math.sqrt(self.p[THETA, THETA])

    def position_sd_m(self) -> float:
        """The 1-sigma along the worst direction: a circle of twice it holds at least 86% of the
        errors a Gaussian of this covariance makes."""
        return _major_sd(self.p[:2, :2])

    def point_ahead_sd_m(
        self, reach_m: float, heading_rad: float, along_sd_m: float, across_sd_m: float
    ) -> float:
        """The 1-sigma, worst direction, of a point ``reach_m`` ahead along ``heading_rad``: the pose's
        errors carried out along the lever, plus the point's own spread along and across it."""
        c, s = math.cos(heading_rad), math.sin(heading_rad)
        lever = np.zeros((2, 6))
        lever[:, X : Y + 1] = np.eye(2)
        lever[:, THETA] = (-reach_m * s, reach_m * c)
        along, across = np.array([[c], [s]]), np.array([[-s], [c]])
        own = along_sd_m**2 * (along @ along.T) + across_sd_m**2 * (across @ across.T)
        return _major_sd(lever @ self.p @ lever.T + own)


def _major_sd(cov: Matrix) -> float:
    return math.sqrt(max(0.0, float(np.linalg.eigvalsh(cov)[-1])))
