"""A thin backend for a real Unitree Go1: the legged SDK's high-level UDP plus an OpenCV camera.

The SDK (``unitree-legged-sdk``, the Python binding of Unitree's Go1 SDK 3.8) exchanges ``HighCmd``
(mode, gait, body-frame velocity, yaw rate) and ``HighState`` (IMU, foot sensors, the front
ultrasonic ``rangeObstacle``, battery) with the robot's controller at 192.168.123.161:8082. A
background thread keeps that exchange going at ``rate_hz`` (the controller stops the robot when
commands stop arriving). Only the high-level interface is used, exactly the level the simulated body
offers. Speech uses espeak-ng and arecord on the robot's computer.

Tested only against a fake UDP peer on 127.0.0.1 (tests/robot-agent/test_go1_backend.py).
"""

import shutil
import subprocess
import threading
import time
from typing import Any

import cv2
import numpy as np

from artemis_robot.backend.base import AudioClip, CameraFrame, ImuReading, RangeReading, VelocityCommand

HIGHLEVEL = 0xEE
WALK_MODE, TROT_GAIT = 2, 1
GO1_RANGE_MAX_M = 1.5  # rangeObstacle reports up to about this; beyond it is "nothing"
CAMERA_FOV_RAD = 1.74  # the Go1 head fisheye stereo pair, about 100 degrees after rectification


class Go1Backend:
    def __init__(
        self,
        robot_id: str,
        *,
        robot_ip: str = "192.168.123.161",
        robot_port: int = 8082,
        local_port: int = 8080,
        camera_source: int | str = 0,
        camera_fov_rad: float = CAMERA_FOV_RAD,
        rate_hz: float = 100.0,
    ) -> None:
        from unitree_legged_sdk import robot_interface as sdk  # type: ignore[import-untyped]  # only where a Go1 is really driven

        self.robot_id = robot_id
        self._sdk = sdk
        self._udp = sdk.UDP(HIGHLEVEL, local_port, robot_ip, robot_port)
        self._cmd = sdk.HighCmd()
        self._state = sdk.HighState()
        self._udp.InitCmdData(self._cmd)
        self._lock = threading.Lock()
        self._state_t = 0.0
        self._period = 1.0 / rate_hz
        self._stop = threading.Event()
        self._camera_source = camera_source
        self._capture: Any = None
        self._fov = camera_fov_rad
        self.command(VelocityCommand(0.0, 0.0, 0.0))
        self._thread = threading.Thread(target=self._exchange, name="go1-udp", daemon=True)
        self._thread.start()

    def _exchange(self) -> None:
        while not self._stop.is_set():
            with self._lock:
                self._udp.Recv()
                before = self._udp_state_count()
                self._udp.GetRecv(self._state)
                if before is None or self._udp_state_count() != before:
                    self._state_t = time.monotonic()
                self._udp.SetSend(self._cmd)
                self._udp.Send()
            self._stop.wait(self._period)

    def _udp_state_count(self) -> int | None:
        return None  # the binding exposes no receive counter; GetRecv copies the last good packet

    # --- RobotBackend -----------------------------------------------------------------------

    def camera(self) -> CameraFrame:
        if self._capture is None:
            self._capture = cv2.VideoCapture(self._camera_source)
        ok, bgr = self._capture.read()
        if not ok:
            raise RuntimeError(f"camera_source {self._camera_source!r} gave no frame")
        return CameraFrame(time.monotonic(), cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB), self._fov)

    def range(self) -> RangeReading:
        with self._lock:
            front = float(self._state.rangeObstacle[0])
        value = front if 0.0 < front < GO1_RANGE_MAX_M else None
        return RangeReading(time.monotonic(), value, GO1_RANGE_MAX_M)

    def imu(self) -> ImuReading:
        with self._lock:
            g = list(self._state.imu.gyroscope)
            a = list(self._state.imu.accelerometer)
        return ImuReading(time.monotonic(), (g[0], g[1], g[2]), (a[0], a[1], a[2]))

    def battery_pct(self) -> float:
        with self._lock:
            return float(min(100, max(0, self._state.bms.SOC)))

    def command(self, cmd: VelocityCommand) -> None:
        with self._lock:
            self._cmd.mode = WALK_MODE
            self._cmd.gaitType = TROT_GAIT
            self._cmd.velocity = [cmd.vx_m_s, cmd.vy_m_s]
            self._cmd.yawSpeed = cmd.yaw_rate_rad_s

    def speak(self, text: str) -> float:
        started = time.monotonic()
        if shutil.which("espeak-ng") is None:
            raise RuntimeError("speak needs espeak-ng on the robot (apt-get install espeak-ng)")
        subprocess.run(["espeak-ng", "-s", "150", text], check=True, timeout=60)
        return time.monotonic() - started

    def listen(self, seconds: float) -> AudioClip:
        if shutil.which("arecord") is None:
            raise RuntimeError("listen needs arecord on the robot (apt-get install alsa-utils)")
        raw = subprocess.run(
            [
                "arecord",
                "-q",
                "-f",
                "S16_LE",
                "-r",
                "16000",
                "-c",
                "1",
                "-t",
                "raw",
                "-d",
                str(max(1, round(seconds))),
            ],
            check=True,
            capture_output=True,
            timeout=seconds + 10,
        ).stdout
        return AudioClip(16_000, np.frombuffer(raw, dtype="<i2").astype(np.int16))

    def close(self) -> None:
        self.command(VelocityCommand(0.0, 0.0, 0.0))
        time.sleep(3 * self._period)  # let the stop command go out
        self._stop.set()
        self._thread.join(timeout=2)
        if self._capture is not None:
            self._capture.release()
