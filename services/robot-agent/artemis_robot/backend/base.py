"""The one interface between the agent and a robot body.

The same agent code drives the MuJoCo world (over Zenoh, a separate process exactly as on a real
robot) and a Unitree Go1. Every reading carries the time it was taken, because the agent's dead
reckoning and the hub's tracks depend on it.
"""

from dataclasses import dataclass
from typing import Protocol

import numpy as np
import numpy.typing as npt


class SensorLostError(RuntimeError):
    """A part of the body gave no reading in time. Not fatal: the agent stands still, reports the
    fault (``what`` and the message) and waits for readings to return."""

    what = "sensor lost"  # how the operator's status names the fault


class CameraLostError(SensorLostError):
    """``camera()`` got no frame in time (a camera glitch on a robot in the field, or a simulated
    world that stopped first)."""

    what = "camera lost"


class ControllerSilentError(SensorLostError):
    """The body's controller, which gives the range, IMU and battery, sent no state in time (a UDP
    hiccup, a controller rebooting)."""

    what = "robot controller silent"


@dataclass(frozen=True)
class CameraFrame:
    t: float  # seconds, monotonic clock of the body
    rgb: npt.NDArray[np.uint8]  # H x W x 3
    horizontal_fov_rad: float


@dataclass(frozen=True)
class RangeReading:
    t: float
    range_m: float | None  # None: nothing within the sensor's reach
    max_range_m: float


@dataclass(frozen=True)
class ImuReading:
    t: float
    gyro_rad_s: tuple[float, float, float]
    accel_m_s2: tuple[float, float, float]
    # Leg odometry (forward, left m/s) when the body estimates it (the Go1's HighState.velocity);
    # dead reckoning then trusts it over the velocity command, which knows nothing of rubble.
    body_velocity_m_s: tuple[float, float] | None = None


@dataclass(frozen=True)
class VelocityCommand:
    """The Go1 high-level API's level: body-frame forward and lateral speed, yaw rate."""

    vx_m_s: float
    vy_m_s: float
    yaw_rate_rad_s: float


@dataclass(frozen=True)
class AudioClip:
    sample_rate_hz: int
    samples: npt.NDArray[np.int16]  # mono

    @property
    def duration_s(self) -> float:
        return len(self.samples) / self.sample_rate_hz


class RobotBackend(Protocol):
    robot_id: str

    def camera(self) -> CameraFrame:
        """The next frame; raises ``CameraLostError`` when none came within the body's timeout."""
        ...

    def range(self) -> RangeReading:
        """The latest range; raises ``ControllerSilentError`` when the body's controller went quiet."""
        ...

    def imu(self) -> ImuReading:
        """The latest IMU sample; raises ``ControllerSilentError`` like ``range``."""
        ...

    def controller_silence(self) -> ControllerSilentError | None:
        """Without waiting: why the controller is silent now, or None while it is heard. Beside a
        victim the agent reads neither range nor IMU for a whole interview; this is how it can
        tell the operator then, not a minute later."""
        ...

    def command(self, cmd: VelocityCommand) -> None: ...

    def speak(self, text: str) -> float:
        """Say text through the robot's speaker; returns how long the speech lasts (s)."""
        ...

    def listen(self, seconds: float) -> AudioClip:
        """Record the microphone for up to ``seconds``."""
        ...

    def close(self) -> None: ...
