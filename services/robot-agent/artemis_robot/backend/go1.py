"""A thin backend for a real Unitree Go1: the legged SDK's high-level UDP plus an OpenCV camera.

The SDK (``unitree-legged-sdk``, the Python binding of Unitree's Go1 SDK 3.8) exchanges ``HighCmd``
(mode, gait, body-frame velocity, yaw rate) and ``HighState`` (IMU, foot sensors, the front
ultrasonic ``rangeObstacle``, battery) with the robot's controller at 192.168.123.161:8082. A
background thread keeps that exchange going at ``rate_hz`` (the controller stops the robot when
commands stop arriving). Only the high-level interface is used, exactly the level the simulated body
offers. Speech uses espeak-ng and arecord on the robot's computer.

What the installed binding does with a ``HighState`` (read from its machine code and checked by
tests/robot-agent/test_go1_backend.py against its own ``Recv``):

* a packet is ``HIGH_STATE_LENGTH`` = 1087 bytes, packed (no padding): head ``FE EF``, levelFlag
  ``EE``, SN, version, bandWidth, IMU (quaternion w x y z, gyroscope, accelerometer, rpy, int8
  temperature), 20 motor states of 38 bytes, BMS (34 bytes: SOC at +3, current, cycle, NTCs, 10 cell
  voltages), footForce[4] and footForceEst[4] (int16), mode, progress, gaitType, footRaiseHeight,
  position[3], bodyHeight, velocity[3], yawSpeed, rangeObstacle[4], footPosition2Body[4],
  footSpeed2Body[4], wirelessRemote[40], reserve, crc;
* the CRC (CRC-32/MPEG-2 over the first 270 little-endian words) of a high-level packet is stored
  *encrypted* (xor 0xEDCAB9DE and three byte swaps; ``SetSend("[encryptCRC]")`` does it). A state
  with a plain CRC is rejected (``Recv`` returns -3) and never reaches ``GetRecv``; ``Recv``
  returns 0 only when it accepted a new packet, -1 when none was waiting. The commands we send
  carry a plain CRC, as the SDK's ``SetSend(HighCmd)`` writes it.

Readings come from the latest accepted state and carry the time it arrived. When no state newer
than ``state_timeout_s`` arrives within ``state_timeout_s``, a reading raises
``Go1StateTimeoutError`` (a ``ControllerSilentError``: the agent stands by and waits, it does not
die): a silent controller must not look like a robot that stands still.

While the controller is silent the exchange goes on, because the Go1 answers commands with its
state and we must keep talking to hear it again; but what it is sent is the SDK's all-zero command
(mode 0, "idle, default stand"), not the agent's: a robot whose state we cannot see must not walk
on, nor keep stepping in place (walk mode at zero speed may), nor stand down or go limp (a Go1 lying
in rubble may not get up). The agent's velocity is zeroed too, so when state returns the robot moves again
only when the agent, which then hears it, commands it afresh.

The agent commands every tick. When it stops doing so for ``command_hold_s`` (a loop blocked on a
camera read, a hang, a crash on the way out) the Go1 is sent the stand too: the exchange thread
would otherwise re-send the last walk command, blind, for as long as the controller answers. And a
command is clamped to hard caps above every controller's own limits (``GO1_MAX_SPEED_M_S``,
``GO1_MAX_YAW_RATE_RAD_S``); one that is not a number stands the robot.

Tested only against a fake Go1 controller on 127.0.0.1 (tests/robot-agent/test_go1_backend.py).
"""

import math
import shutil
import subprocess
import threading
import time
from dataclasses import dataclass
from typing import Any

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

HIGHLEVEL = 0xEE
HIGH_STATE_BYTES, HIGH_CMD_BYTES = 1087, 129  # the SDK's HIGH_STATE_LENGTH / HIGH_CMD_LENGTH
STAND_MODE, WALK_MODE, TROT_GAIT = 0, 2, 1  # HighCmd.mode 0: idle in the default stand
GO1_RANGE_MAX_M = 1.5  # rangeObstacle reports up to about this; beyond it is "nothing"
# Above the agent's own limits (cruise 0.6, approach 0.45, sidestep 0.3 m/s; yaw 1.0 rad/s), so they
# never bind in normal running: only a fault upstream could ask for more near people and rubble.
GO1_MAX_SPEED_M_S, GO1_MAX_YAW_RATE_RAD_S = 1.0, 1.5
# As the simulator's camera timeout: no fresh command for this long, and the robot stands.
COMMAND_HOLD_S = 1.0
CAMERA_FOV_RAD = 1.74  # the Go1 head fisheye stereo pair, about 100 degrees after rectification
_DRAIN_MAX = 64  # Recv takes one datagram a call; read at most this many per exchange


class Go1StateTimeoutError(ControllerSilentError):
    pass


@dataclass(frozen=True)
class Go1State:
    """One accepted HighState, decoded."""

    t: float  # monotonic time it arrived
    mode: int
    gait_type: int
    position_m: tuple[float, float, float]  # the controller's own odometry
    velocity_m_s: tuple[float, float, float]
    yaw_speed_rad_s: float
    quaternion_wxyz: tuple[float, float, float, float]
    rpy_rad: tuple[float, float, float]
    gyro_rad_s: tuple[float, float, float]
    accel_m_s2: tuple[float, float, float]
    foot_force: tuple[int, int, int, int]
    range_obstacle_m: tuple[float, float, float, float]
    battery_soc_pct: int
    battery_current_ma: int
    cell_voltage_mv: tuple[int, ...]


def _floats3(values: Any) -> tuple[float, float, float]:
    v = [float(x) for x in values]
    return v[0], v[1], v[2]


def _floats4(values: Any) -> tuple[float, float, float, float]:
    v = [float(x) for x in values]
    return v[0], v[1], v[2], v[3]


def decode_state(state: Any, t: float) -> Go1State:
    """Copy an ``sdk.HighState`` into plain Python values."""
    foot = [int(x) for x in state.footForce]
    return Go1State(
        t=t,
        mode=int(state.mode),
        gait_type=int(state.gaitType),
        position_m=_floats3(state.position),
        velocity_m_s=_floats3(state.velocity),
        yaw_speed_rad_s=float(state.yawSpeed),
        quaternion_wxyz=_floats4(state.imu.quaternion),
        rpy_rad=_floats3(state.imu.rpy),
        gyro_rad_s=_floats3(state.imu.gyroscope),
        accel_m_s2=_floats3(state.imu.accelerometer),
        foot_force=(foot[0], foot[1], foot[2], foot[3]),
        range_obstacle_m=_floats4(state.rangeObstacle),
        battery_soc_pct=int(state.bms.SOC),
        battery_current_ma=int(state.bms.current),
        cell_voltage_mv=tuple(int(x) for x in state.bms.cell_vol),
    )


def within_limits(cmd: VelocityCommand) -> VelocityCommand:
    """The command clamped to the Go1's hard caps; a stand when any part is not a finite number."""
    parts = (cmd.vx_m_s, cmd.vy_m_s, cmd.yaw_rate_rad_s)
    if not all(math.isfinite(part) for part in parts):
        return VelocityCommand(0.0, 0.0, 0.0)

    def capped(value: float, cap: float) -> float:
        return max(-cap, min(cap, value))

    return VelocityCommand(
        capped(cmd.vx_m_s, GO1_MAX_SPEED_M_S),
        capped(cmd.vy_m_s, GO1_MAX_SPEED_M_S),
        capped(cmd.yaw_rate_rad_s, GO1_MAX_YAW_RATE_RAD_S),
    )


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
        state_timeout_s: float = 0.5,
        command_hold_s: float = COMMAND_HOLD_S,
    ) -> None:
        from unitree_legged_sdk import robot_interface as sdk  # type: ignore[import-untyped]  # only where a Go1 is really driven

        self.robot_id = robot_id
        self._sdk = sdk
        self._udp = sdk.UDP(HIGHLEVEL, local_port, robot_ip, robot_port)
        self._cmd = sdk.HighCmd()
        self._stand = sdk.HighCmd()  # all zero: mode 0, idle in the default stand
        self._state = sdk.HighState()
        self._udp.InitCmdData(self._cmd)
        self._udp.InitCmdData(self._stand)
        self._lock = threading.Lock()
        self._arrived = threading.Condition(self._lock)
        self._latest: Go1State | None = None
        self._silent = True  # not heard yet: stand, but keep a command given before the first state
        self._state_timeout = state_timeout_s
        self._robot = f"{robot_ip}:{robot_port}"
        self._period = 1.0 / rate_hz
        self._stop = threading.Event()
        self._camera_source = camera_source
        self._capture: Any = None
        self._fov = camera_fov_rad
        self._command_hold_s = command_hold_s
        self._commanded_at = time.monotonic()
        self.command(VelocityCommand(0.0, 0.0, 0.0))
        self._thread = threading.Thread(target=self._exchange, name="go1-udp", daemon=True)
        self._thread.start()

    def _exchange(self) -> None:
        while not self._stop.is_set():
            with self._arrived:
                self._receive()
                self._udp.SetSend(self._command_to_send())
                self._udp.Send()
            self._stop.wait(self._period)

    def _receive(self) -> None:
        """Take every state waiting (the controller may have answered several commands)."""
        fresh = False
        for _ in range(_DRAIN_MAX):
            if self._udp.Recv() != 0:
                break
            fresh = True
        if fresh:
            self._udp.GetRecv(self._state)
            self._latest = decode_state(self._state, time.monotonic())
            self._arrived.notify_all()

    def _heard(self) -> bool:
        return self._latest is not None and time.monotonic() - self._latest.t <= self._state_timeout

    def _command_to_send(self) -> Any:
        """The agent's command while we hear the controller; a stand while we do not (see the
        module's docstring)."""
        if self._heard():
            self._silent = False
            if time.monotonic() - self._commanded_at > self._command_hold_s:
                return self._stand  # the agent has stopped commanding: not the last walk, blind
            return self._cmd
        if not self._silent:  # it just went quiet: forget the motion, lest hearing it again restart it
            self._silent = True
            self._cmd.mode, self._cmd.gaitType = STAND_MODE, 0
            self._cmd.velocity = [0.0, 0.0]
            self._cmd.yawSpeed = 0.0
        return self._stand

    def state(self) -> Go1State:
        """The latest state, waiting up to ``state_timeout_s`` for one that is not older than that."""
        with self._arrived:
            if not self._arrived.wait_for(self._heard, self._state_timeout):
                raise Go1StateTimeoutError(self._silence())
            assert self._latest is not None
            return self._latest

    def controller_silence(self) -> Go1StateTimeoutError | None:
        with self._lock:
            return None if self._heard() else Go1StateTimeoutError(self._silence())

    def _silence(self) -> str:
        """How long the controller has been silent, for the operator's status."""
        if self._latest is None:
            return f"no state from the Go1 at {self._robot} yet (never heard it)"
        return f"no state from the Go1 at {self._robot} for {time.monotonic() - self._latest.t:.1f} s"

    # --- RobotBackend -----------------------------------------------------------------------

    def camera(self) -> CameraFrame:
        if self._capture is None:
            self._capture = cv2.VideoCapture(self._camera_source)
        ok, bgr = self._capture.read()
        if not ok:
            # An unplugged or crashed camera stays dead in this capture: open it afresh next time,
            # so the agent, which waits rather than dies, gets frames again when the camera is back.
            self._capture.release()
            self._capture = None
            raise CameraLostError(f"camera_source {self._camera_source!r} gave no frame")
        return CameraFrame(time.monotonic(), cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB), self._fov)

    def range(self) -> RangeReading:
        state = self.state()
        front = state.range_obstacle_m[0]
        value = front if 0.0 < front < GO1_RANGE_MAX_M else None
        return RangeReading(state.t, value, GO1_RANGE_MAX_M)

    def imu(self) -> ImuReading:
        state = self.state()
        legs = (state.velocity_m_s[0], state.velocity_m_s[1])  # the controller's leg odometry
        return ImuReading(state.t, state.gyro_rad_s, state.accel_m_s2, legs)

    def battery_pct(self) -> float:
        """The charge in the last state heard, without waiting for a fresh one: the agent's status
        while the controller is silent needs a figure too (its fault says how old)."""
        with self._lock:
            latest = self._latest
        soc = (latest or self.state()).battery_soc_pct
        return float(min(100, max(0, soc)))

    def command(self, cmd: VelocityCommand) -> None:
        """Walk at ``cmd``; an all-zero command stands the robot (mode 0) instead: in walk mode at
        zero speed a Go1 may keep stepping in place, and it stands still beside a victim for a
        whole interview, and while the agent starts."""
        cmd = within_limits(cmd)
        moving = (cmd.vx_m_s, cmd.vy_m_s, cmd.yaw_rate_rad_s) != (0.0, 0.0, 0.0)
        with self._lock:
            self._commanded_at = time.monotonic()
            self._cmd.mode = WALK_MODE if moving else STAND_MODE
            self._cmd.gaitType = TROT_GAIT if moving else 0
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
