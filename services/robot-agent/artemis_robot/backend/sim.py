"""Backends for the simulated robot.

* ``ZenohSimBackend`` — the real arrangement: the world is another process, sensors and commands
  travel over Zenoh on ``artemis/sim/robot/<robot_id>/...`` (artemis_sim.transport). ``camera()``
  waits for a frame newer than the last one it returned, which paces the agent at camera rate.
* ``LockstepSimBackend`` — the same world in this process, advanced by one camera period at
  each ``camera()`` call. Simulated time then does not depend on how fast this CPU is, which makes
  tests and benchmarks reproducible; everything else (rendering, noise, physics) is the same.
"""

import threading
from typing import Any, Literal

import cv2
import numpy as np

from artemis_robot.backend.base import (
    AudioClip,
    CameraFrame,
    CameraLostError,
    ControllerSilentError,
    ImuReading,
    RangeReading,
    VelocityCommand,
)
from artemis_sim.mjcf import RANGE_MAX_M
from artemis_sim.transport import dumps, loads, sim_key, unpack
from artemis_sim.world import World


class LockstepSimBackend:
    def __init__(self, world: World, robot_id: str, camera_hz: float = 15.0) -> None:
        self.robot_id = robot_id
        self.world = world
        self._period = 1.0 / camera_hz

    def camera(self) -> CameraFrame:
        self.world.step(self._period)
        return CameraFrame(self.world.time_s, self.world.render(self.robot_id), self.world.camera_fov_rad())

    def range(self) -> RangeReading:
        return RangeReading(self.world.time_s, self.world.range_m(self.robot_id), RANGE_MAX_M)

    def imu(self) -> ImuReading:
        sample = self.world.imu(self.robot_id)
        return ImuReading(sample.t, sample.gyro_rad_s, sample.accel_m_s2, sample.body_velocity_m_s)

    def controller_silence(self) -> ControllerSilentError | None:
        return None  # the world is the controller: it answers every read it is asked

    def command(self, cmd: VelocityCommand) -> None:
        self.world.set_command(self.robot_id, cmd.vx_m_s, cmd.vy_m_s, cmd.yaw_rate_rad_s)

    def speak(self, text: str) -> float:
        duration = self.world.on_speech(self.robot_id, text)
        self.world.step(duration)
        return duration

    def listen(self, seconds: float) -> AudioClip:
        clip = self.world.listen(self.robot_id, seconds)
        self.world.step(seconds)
        return AudioClip(clip.sample_rate_hz, clip.samples)

    def victim_in_front(self) -> str | None:
        """The simulator's victim the robot is truly beside, for the simulated vitals sensor only."""
        victim = self.world.victim_in_front(self.robot_id)
        return victim.victim_id if victim else None

    def close(self) -> None:
        self.command(VelocityCommand(0.0, 0.0, 0.0))


class SensorTimeoutError(RuntimeError):
    pass


class CameraTimeoutError(SensorTimeoutError, CameraLostError):
    pass


class ZenohSimBackend:
    def __init__(
        self, session: Any, robot_id: str, timeout_s: float = 5.0, camera_timeout_s: float | None = None
    ) -> None:
        self.robot_id = robot_id
        self._zenoh = session
        self._timeout = timeout_s
        # The agent stops the robot when the camera times out, so a mission sets this short: the
        # robot drives blind until it expires. Default: the same as every other sensor's.
        self._camera_timeout = timeout_s if camera_timeout_s is None else camera_timeout_s
        self._cond = threading.Condition()
        self._frame: CameraFrame | None = None
        self._frame_count = 0
        self._returned = 0
        self._range: RangeReading | None = None
        self._imu: ImuReading | None = None
        self._battery_pct: float | None = None  # the world's simulated pack, with each IMU sample
        self._cmd = session.declare_publisher(sim_key(robot_id, "cmd_vel"))
        self._subs = [
            session.declare_subscriber(sim_key(robot_id, "camera"), self._on_camera),
            session.declare_subscriber(sim_key(robot_id, "range"), self._on_range),
            session.declare_subscriber(sim_key(robot_id, "imu"), self._on_imu),
        ]

    def _on_camera(self, sample: Any) -> None:
        header, jpeg = unpack(sample.payload.to_bytes())
        bgr = cv2.imdecode(np.frombuffer(jpeg, dtype=np.uint8), cv2.IMREAD_COLOR)
        if bgr is None:
            return
        frame = CameraFrame(
            float(header["t"]),
            np.asarray(cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB), dtype=np.uint8),
            float(header["fov"]),
        )
        with self._cond:
            self._frame, self._frame_count = frame, self._frame_count + 1
            self._cond.notify_all()

    def _on_range(self, sample: Any) -> None:
        value = loads(sample.payload.to_bytes())
        reading = RangeReading(float(value["t"]), value["range_m"], float(value["max_range_m"]))
        with self._cond:
            self._range = reading
            self._cond.notify_all()

    def _on_imu(self, sample: Any) -> None:
        value = loads(sample.payload.to_bytes())
        g, a, v = value["gyro"], value["accel"], value.get("velocity")
        legs = (float(v[0]), float(v[1])) if v else None  # an older world sends none
        reading = ImuReading(float(value["t"]), (g[0], g[1], g[2]), (a[0], a[1], a[2]), legs)
        battery = value.get("battery_pct")  # an older world sends none
        with self._cond:
            self._imu = reading
            self._battery_pct = None if battery is None else float(battery)
            self._cond.notify_all()

    def camera(self) -> CameraFrame:
        with self._cond:
            if not self._cond.wait_for(lambda: self._frame_count > self._returned, self._camera_timeout):
                raise CameraTimeoutError(
                    f"no camera frame from the world for {self.robot_id} in {self._camera_timeout} s"
                )
            self._returned = self._frame_count
            assert self._frame is not None
            return self._frame

    def range(self) -> RangeReading:
        with self._cond:
            if not self._cond.wait_for(lambda: self._range is not None, self._timeout):
                raise SensorTimeoutError(f"no range reading for {self.robot_id} in {self._timeout} s")
            assert self._range is not None
            return self._range

    def imu(self) -> ImuReading:
        with self._cond:
            if not self._cond.wait_for(lambda: self._imu is not None, self._timeout):
                raise SensorTimeoutError(f"no IMU reading for {self.robot_id} in {self._timeout} s")
            assert self._imu is not None
            return self._imu

    def controller_silence(self) -> ControllerSilentError | None:
        return None  # a world that stops sends no frames either: that shows as the camera lost

    def battery_pct(self) -> float | None:
        """The charge the world last told (None: not yet told, or a world without a battery)."""
        with self._cond:
            return self._battery_pct

    def command(self, cmd: VelocityCommand) -> None:
        self._cmd.put(dumps({"vx": cmd.vx_m_s, "vy": cmd.vy_m_s, "yaw_rate": cmd.yaw_rate_rad_s}))

    def _query(
        self, device: Literal["speaker", "mic", "touch"], request: dict[str, Any], timeout_s: float
    ) -> bytes:
        replies = self._zenoh.get(sim_key(self.robot_id, device), payload=dumps(request), timeout=timeout_s)
        for reply in replies:
            if reply.ok is not None:
                return bytes(reply.ok.payload.to_bytes())
        raise SensorTimeoutError(f"the world did not answer {device} for {self.robot_id}")

    def speak(self, text: str) -> float:
        return float(loads(self._query("speaker", {"text": text}, self._timeout))["duration_s"])

    def listen(self, seconds: float) -> AudioClip:
        header, body = unpack(self._query("mic", {"seconds": seconds}, self._timeout + seconds))
        return AudioClip(int(header["sample_rate_hz"]), np.frombuffer(body, dtype="<i2").astype(np.int16))

    def victim_in_front(self) -> str | None:
        """The simulator's victim the robot is truly beside, for the simulated vitals sensor only."""
        victim_id = loads(self._query("touch", {}, self._timeout))["victim_id"]
        return None if victim_id is None else str(victim_id)

    def close(self) -> None:
        self.command(VelocityCommand(0.0, 0.0, 0.0))
        for sub in self._subs:
            sub.undeclare()
        self._cmd.undeclare()
