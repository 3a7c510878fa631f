"""Sensor noise for the simulated robot: what a MEMS IMU and an ultrasonic ranger really do.

MuJoCo's sensors are exact, so the world adds the errors a real body has: gyro white noise plus a
bias that starts unknown (the agent calibrates it at rest) and then wanders as a random walk, which
is what makes dead reckoning drift; accelerometer noise and bias; and range noise that grows with
distance. Numbers are in the range of consumer MEMS parts (e.g. the Go1's BMI088 class) and
HC-SR04-like rangers. Leg odometry (the body velocity a legged robot's controller estimates from
its joints, the Go1's ``HighState.velocity``) gets a per-robot scale error and white noise: it
slips a little, but it knows when the body is not moving, which a velocity command cannot.
"""

import math
import random
from dataclasses import dataclass, field


@dataclass(frozen=True)
class ImuNoiseModel:
    gyro_white_rad_s: float = 0.004  # per sample
    gyro_initial_bias_rad_s: float = 0.003  # standard deviation of the turn-on bias
    gyro_bias_walk_rad_s_sqrt_s: float = 2e-4  # bias random walk
    accel_white_m_s2: float = 0.05
    accel_bias_m_s2: float = 0.05


@dataclass(frozen=True)
class RangeNoiseModel:
    fixed_m: float = 0.01
    proportional: float = 0.01


@dataclass
class ImuErrorState:
    """The errors of one IMU, advanced by elapsed time so the drift does not depend on call rate."""

    model: ImuNoiseModel
    rng: random.Random
    gyro_bias: list[float] = field(default_factory=list)
    accel_bias: list[float] = field(default_factory=list)
    last_t: float | None = None

    def __post_init__(self) -> None:
        if not self.gyro_bias:
            self.gyro_bias = [self.rng.gauss(0, self.model.gyro_initial_bias_rad_s) for _ in range(3)]
        if not self.accel_bias:
            self.accel_bias = [self.rng.gauss(0, self.model.accel_bias_m_s2) for _ in range(3)]

    def corrupt(
        self, t: float, gyro: tuple[float, float, float], accel: tuple[float, float, float]
    ) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
        """Noisy readings for true values at time t."""
        if self.last_t is not None and t > self.last_t:
            walk = self.model.gyro_bias_walk_rad_s_sqrt_s * math.sqrt(t - self.last_t)
            self.gyro_bias = [b + self.rng.gauss(0, walk) for b in self.gyro_bias]
        self.last_t = t
        g = tuple(
            v + b + self.rng.gauss(0, self.model.gyro_white_rad_s)
            for v, b in zip(gyro, self.gyro_bias, strict=True)
        )
        a = tuple(
            v + b + self.rng.gauss(0, self.model.accel_white_m_s2)
            for v, b in zip(accel, self.accel_bias, strict=True)
        )
        return (g[0], g[1], g[2]), (a[0], a[1], a[2])


@dataclass(frozen=True)
class OdometryNoiseModel:
    scale_sd: float = 0.03  # per-robot, per-axis scale error (feet slip, leg length)
    white_m_s: float = 0.02  # per sample


class OdometryErrorState:
    """One robot's leg-odometry errors: a fixed scale error per axis, then white noise."""

    def __init__(self, model: OdometryNoiseModel, rng: random.Random) -> None:
        self.model, self.rng = model, rng
        self.scale = (1 + rng.gauss(0, model.scale_sd), 1 + rng.gauss(0, model.scale_sd))

    def corrupt(self, velocity: tuple[float, float]) -> tuple[float, float]:
        white = self.model.white_m_s
        return (
            velocity[0] * self.scale[0] + self.rng.gauss(0, white),
            velocity[1] * self.scale[1] + self.rng.gauss(0, white),
        )


def noisy_range(true_m: float, model: RangeNoiseModel, rng: random.Random) -> float:
    return max(0.0, true_m + rng.gauss(0, model.fixed_m + model.proportional * true_m))
