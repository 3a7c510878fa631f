"""The Go1 backend against a fake Go1 controller on 127.0.0.1.

The fake reads the backend's ``HighCmd`` datagrams, "walks" as commanded and answers each with a
``HighState`` in the real layout. The state's CRC is written and encrypted by the installed SDK
itself (``UDP.SetSend(bytes)`` then ``SetSend("[encryptCRC]")``, sent to a socket of ours), so the
backend's ``Recv`` accepts it exactly as it would a Go1's; every field is then read back through the
SDK's own ``HighState``, which proves the layout below field by field.
"""

import math
import os
import signal
import socket
import struct
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field, replace
from pathlib import Path

import pytest

from artemis_robot.backend.base import VelocityCommand
from artemis_robot.mission.agent import AgentConfig
from artemis_shared.messages import RobotMessage, RobotMode, RobotStatus, TrackSample

sdk = pytest.importorskip("unitree_legged_sdk.robot_interface")
from helpers.go1_search import Go1WithBlankCamera, blank_search  # noqa: E402  (needs the SDK, above)

from artemis_robot.backend.go1 import (  # noqa: E402
    GO1_MAX_SPEED_M_S,
    GO1_MAX_YAW_RATE_RAD_S,
    HIGH_CMD_BYTES,
    HIGH_STATE_BYTES,
    STAND_MODE,
    TROT_GAIT,
    WALK_MODE,
    Go1Backend,
    Go1StateTimeoutError,
    within_limits,
)

LIFETIME_S = 15.0  # the fake controller stops by itself after this, whatever the test does


def unitree_crc32(words: tuple[int, ...]) -> int:
    """The SDK's CRC (polynomial 0x04C11DB7 over little-endian 32-bit words, MSB first)."""
    crc = 0xFFFFFFFF
    for data in words:
        bit = 1 << 31
        for _ in range(32):
            crc = ((crc << 1) & 0xFFFFFFFF) ^ 0x04C11DB7 if crc & 0x80000000 else (crc << 1) & 0xFFFFFFFF
            if data & bit:
                crc ^= 0x04C11DB7
            bit >>= 1
    return crc


def packet_crc(packet: bytes) -> int:
    n = len(packet) // 4 - 1
    return unitree_crc32(struct.unpack(f"<{n}I", packet[: 4 * n]))


@dataclass
class FakeState:
    quaternion: tuple[float, float, float, float] = (0.9238795, 0.0, 0.0, 0.3826834)
    gyro: tuple[float, float, float] = (0.11, -0.22, 0.33)
    accel: tuple[float, float, float] = (0.5, -0.6, 9.8)
    rpy: tuple[float, float, float] = (0.01, -0.02, 0.785)
    imu_temperature: int = 31
    soc: int = 77
    current_ma: int = -1500
    cells_mv: tuple[int, ...] = tuple(range(3300, 3310))
    foot_force: tuple[int, int, int, int] = (101, 99, 87, 120)
    mode: int = 1
    gait: int = 0
    position: tuple[float, float, float] = (0.0, 0.0, 0.0)
    velocity: tuple[float, float, float] = (0.0, 0.0, 0.0)
    yaw_speed: float = 0.0
    range_obstacle: tuple[float, float, float, float] = (0.9, 1.2, 0.6, 0.0)


def pack_high_state(s: FakeState) -> bytes:
    """A HighState in the SDK 3.8 layout (packed); the CRC word is left for the SDK to write."""
    imu = struct.pack("<4f3f3f3fb", *s.quaternion, *s.gyro, *s.accel, *s.rpy, s.imu_temperature)
    motor = struct.pack("<B7fb2I", 10, *([0.0] * 7), 25, 0, 0)
    bms = struct.pack("<4BiH2b2b10H", 1, 2, 3, s.soc, s.current_ma, 42, 20, 21, 30, 31, *s.cells_mv)
    body = struct.pack(
        "<4h4hBfBf3ff3ff4f",
        *s.foot_force,
        *s.foot_force,
        s.mode,
        0.0,
        s.gait,
        0.08,
        *s.position,
        0.28,
        *s.velocity,
        s.yaw_speed,
        *s.range_obstacle,
    )
    head = b"\xfe\xef\xee\x00" + struct.pack("<2I2IH", 1, 2, 3, 4, 5)
    packet = head + imu + motor * 20 + bms + body + bytes(48 + 48 + 40) + struct.pack("<II", 0, 0)
    assert len(packet) == HIGH_STATE_BYTES
    return packet


class SdkSealer:
    """Seals a raw HighState as a Go1 does, with the SDK's own CRC and encryption code."""

    def __init__(self) -> None:
        self._catch = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self._catch.bind(("127.0.0.1", 0))
        self._catch.settimeout(1.0)
        port = self._catch.getsockname()[1]
        self._udp = sdk.UDP(
            0, "127.0.0.1", port, HIGH_STATE_BYTES, HIGH_CMD_BYTES, False, sdk.RecvEnum.nonBlock
        )

    def seal(self, raw: bytes, *, encrypt: bool = True) -> bytes:
        self._udp.SetSend(raw)  # writes the plain CRC into the last word
        if encrypt:
            self._udp.SetSend("[encryptCRC]")  # encrypts the CRC of what is queued
        self._udp.Send()
        data, _ = self._catch.recvfrom(4096)
        return data

    def close(self) -> None:
        self._catch.close()


@dataclass(frozen=True)
class Command:
    mode: int
    gait: int
    vx: float
    vy: float
    yaw: float
    crc_ok: bool
    header_ok: bool


@dataclass
class FakeGo1:
    """A Go1 controller on 127.0.0.1: answers each valid HighCmd with a sealed HighState."""

    encrypt_crc: bool = True
    state: FakeState = field(default_factory=FakeState)
    answering: bool = True
    commands: list[Command] = field(default_factory=list)
    answers: int = 0

    def __post_init__(self) -> None:
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.settimeout(0.1)
        self.port = int(self.sock.getsockname()[1])
        self._sealer = SdkSealer()
        self._stop = threading.Event()
        self._lock = threading.Lock()
        self._thread = threading.Thread(target=self._serve, daemon=True)
        self._thread.start()

    def _serve(self) -> None:
        deadline, last = time.monotonic() + LIFETIME_S, time.monotonic()
        while not self._stop.is_set() and time.monotonic() < deadline:
            try:
                packet, sender = self.sock.recvfrom(4096)
            except TimeoutError:
                continue
            if len(packet) != HIGH_CMD_BYTES:
                continue
            mode, gait = packet[22], packet[23]
            vx, vy, yaw = struct.unpack_from("<3f", packet, 53)
            ok = packet_crc(packet) == struct.unpack("<I", packet[-4:])[0]
            cmd = Command(mode, gait, vx, vy, yaw, ok, packet[:3] == b"\xfe\xef\xee")
            now, dt = time.monotonic(), time.monotonic() - last
            last = now
            with self._lock:
                self.commands.append(cmd)
                if ok and mode == WALK_MODE:  # walk as told: body frame, yaw from the state's rpy
                    s = self.state
                    c, sn = math.cos(s.rpy[2]), math.sin(s.rpy[2])
                    x, y, z = s.position
                    self.state = replace(
                        s,
                        mode=mode,
                        gait=gait,
                        velocity=(vx, vy, 0.0),
                        yaw_speed=yaw,
                        gyro=(s.gyro[0], s.gyro[1], yaw),
                        position=(x + (c * vx - sn * vy) * dt, y + (sn * vx + c * vy) * dt, z),
                    )
                elif ok and mode == 0:  # idle in the default stand
                    s = self.state
                    self.state = replace(
                        s, mode=0, velocity=(0.0, 0.0, 0.0), yaw_speed=0.0, gyro=(s.gyro[0], s.gyro[1], 0.0)
                    )
                raw = pack_high_state(self.state)
                answer = self.answering
            if answer:
                self.sock.sendto(self._sealer.seal(raw, encrypt=self.encrypt_crc), sender)
                self.answers += 1

    def set(self, **changes: object) -> None:
        with self._lock:
            self.state = replace(self.state, **changes)  # type: ignore[arg-type]

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=2)
        self.sock.close()
        self._sealer.close()


def until(predicate: Callable[[], bool], timeout_s: float = 3.0) -> None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if predicate():
            return
        time.sleep(0.01)
    raise AssertionError(f"not within {timeout_s} s")


@pytest.fixture
def fake() -> Iterator[FakeGo1]:
    robot = FakeGo1()
    yield robot
    robot.close()


def connect(robot: FakeGo1) -> Go1Backend:
    return Go1Backend(
        "go1-test", robot_ip="127.0.0.1", robot_port=robot.port, local_port=0, state_timeout_s=0.5
    )


def test_the_sdk_seals_a_state_with_the_encrypted_crc32() -> None:
    sealer = SdkSealer()
    try:
        raw = pack_high_state(FakeState())
        plain, encrypted = sealer.seal(raw, encrypt=False), sealer.seal(raw)
    finally:
        sealer.close()
    assert plain[:-4] == raw[:-4] == encrypted[:-4]
    crc = packet_crc(plain)
    assert struct.unpack("<I", plain[-4:])[0] == crc
    b = bytearray(struct.pack("<I", crc ^ 0xEDCAB9DE))  # then bytes 1<->2, 0<->3, 0<->2
    for i, j in ((1, 2), (0, 3), (0, 2)):
        b[i], b[j] = b[j], b[i]
    assert encrypted[-4:] == bytes(b)


def test_velocity_commands_reach_the_robot_as_valid_high_cmd_packets(fake: FakeGo1) -> None:
    backend = connect(fake)
    try:
        backend.command(VelocityCommand(0.3, -0.1, 0.25))
        wanted = Command(WALK_MODE, TROT_GAIT, 0.3, -0.1, 0.25, True, True)
        f32 = struct.unpack("<3f", struct.pack("<3f", 0.3, -0.1, 0.25))
        until(lambda: any((c.vx, c.vy, c.yaw) == f32 and c.crc_ok for c in fake.commands))
        sent = next(c for c in fake.commands if (c.vx, c.vy, c.yaw) == f32)
        assert (sent.mode, sent.gait, sent.crc_ok, sent.header_ok) == (wanted.mode, wanted.gait, True, True)
    finally:
        backend.close()
    # Closing sends a stop, so the robot does not walk on when the agent goes away.
    until(lambda: fake.commands[-1].crc_ok and (fake.commands[-1].vx, fake.commands[-1].yaw) == (0.0, 0.0))


def test_a_stop_stands_the_robot_instead_of_walking_on_the_spot(fake: FakeGo1) -> None:
    """Walk mode at zero speed may keep a Go1 stepping: beside a victim, for a whole interview."""
    backend = connect(fake)
    try:
        backend.command(VelocityCommand(0.3, 0.0, 0.0))
        until(
            lambda: (
                bool(fake.commands) and fake.commands[-1].mode == WALK_MODE and fake.commands[-1].vx > 0.29
            )
        )
        backend.command(VelocityCommand(0.0, 0.0, 0.0))
        until(lambda: bool(fake.commands) and fake.commands[-1].mode == STAND_MODE)
        assert (fake.commands[-1].gait, fake.commands[-1].vx, fake.commands[-1].yaw) == (0, 0.0, 0.0)
        backend.command(VelocityCommand(0.0, 0.0, 0.2))  # turning on the spot is a walk
        until(
            lambda: (
                bool(fake.commands)
                and fake.commands[-1].mode == WALK_MODE
                and fake.commands[-1].gait == TROT_GAIT
            )
        )
    finally:
        backend.close()


def test_imu_range_and_battery_are_parsed_from_the_robots_high_state(fake: FakeGo1) -> None:
    backend = connect(fake)
    try:
        imu = backend.imu()
        assert imu.gyro_rad_s == pytest.approx((0.11, -0.22, 0.0), abs=1e-6)  # stands: commanded yaw 0
        assert imu.accel_m_s2 == pytest.approx((0.5, -0.6, 9.8), abs=1e-6)
        assert backend.range().range_m == pytest.approx(0.9, abs=1e-6)
        assert backend.battery_pct() == 77.0
        state = backend.state()
        assert state.quaternion_wxyz == pytest.approx((0.9238795, 0.0, 0.0, 0.3826834), abs=1e-6)
        assert state.rpy_rad == pytest.approx((0.01, -0.02, 0.785), abs=1e-6)
        assert state.foot_force == (101, 99, 87, 120)
        assert state.range_obstacle_m == pytest.approx((0.9, 1.2, 0.6, 0.0), abs=1e-6)
        assert (state.battery_current_ma, state.cell_voltage_mv) == (-1500, tuple(range(3300, 3310)))
        # Stood until it is heard, and by the agent's first (all-zero) command after: no walk mode.
        until(lambda: backend.state().mode == STAND_MODE)
        assert time.monotonic() - imu.t < 1.0  # readings carry the state's arrival time
    finally:
        backend.close()


@pytest.mark.parametrize("front_m", [0.0, 1.6, 4.0])
def test_a_range_outside_the_ultrasonic_reach_reads_as_nothing(fake: FakeGo1, front_m: float) -> None:
    fake.set(range_obstacle=(front_m, 0.5, 0.5, 0.0))
    backend = connect(fake)
    try:
        until(lambda: backend.state().range_obstacle_m[0] == pytest.approx(front_m))
        assert backend.range().range_m is None
    finally:
        backend.close()


def test_the_commanded_velocity_comes_back_in_the_robots_state(fake: FakeGo1) -> None:
    backend = connect(fake)
    try:
        backend.command(VelocityCommand(0.3, -0.1, 0.25))
        until(lambda: backend.state().velocity_m_s[:2] == pytest.approx((0.3, -0.1), abs=1e-6))
        state = backend.state()
        assert state.yaw_speed_rad_s == pytest.approx(0.25, abs=1e-6)
        assert backend.imu().gyro_rad_s[2] == pytest.approx(0.25, abs=1e-6)
        until(lambda: backend.state().position_m[0] > 0.01)  # the fake's odometry moved it forward
        backend.command(VelocityCommand(0.0, 0.0, 0.0))
        until(lambda: backend.state().velocity_m_s == (0.0, 0.0, 0.0))
    finally:
        backend.close()


def test_a_state_with_a_plain_crc_is_rejected_by_the_sdk() -> None:
    robot = FakeGo1(encrypt_crc=False)
    backend = connect(robot)
    try:
        until(lambda: robot.answers >= 5)
        with pytest.raises(Go1StateTimeoutError, match="never"):
            backend.imu()
    finally:
        backend.close()
        robot.close()


def test_a_controller_that_falls_silent_makes_readings_fail_not_freeze(fake: FakeGo1) -> None:
    backend = connect(fake)
    try:
        assert backend.battery_pct() == 77.0
        fake.answering = False
        # Until its latest state is older than state_timeout_s: an answer still on its way when the
        # fake fell silent (or one taken in late on a busy host) would make a fixed wait too short.
        until(lambda: backend.controller_silence() is not None)
        with pytest.raises(
            Go1StateTimeoutError, match=r"no state from the Go1 at 127\.0\.0\.1:\d+ for \d+\.\d s"
        ):
            backend.range()
        fake.answering = True
        assert backend.imu().accel_m_s2[2] == pytest.approx(9.8, abs=1e-6)  # it recovers
    finally:
        backend.close()


def test_no_robot_at_all_reads_as_a_timeout() -> None:
    peer = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    peer.bind(("127.0.0.1", 0))
    backend = Go1Backend(
        "go1-test", robot_ip="127.0.0.1", robot_port=peer.getsockname()[1], local_port=0, state_timeout_s=0.2
    )
    try:
        with pytest.raises(Go1StateTimeoutError, match="never"):
            backend.imu()
    finally:
        backend.close()
        peer.close()


# --- a controller that falls silent under a running agent ----------------------------------------


def test_a_silent_controller_is_sent_a_stand_and_not_walked_on_when_it_answers_again(fake: FakeGo1) -> None:
    backend = connect(fake)
    try:
        backend.command(VelocityCommand(0.3, 0.0, 0.2))
        until(lambda: bool(fake.commands) and fake.commands[-1].vx > 0.29)
        fake.answering = False
        until(lambda: fake.commands[-1].mode == 0)  # once the state is older than state_timeout_s
        stand = fake.commands[-1]
        assert (stand.vx, stand.vy, stand.yaw, stand.crc_ok, stand.header_ok) == (0.0, 0.0, 0.0, True, True)
        assert backend.battery_pct() == 77.0  # the last charge heard, for the agent's fault status
        heard_again = len(fake.commands)
        fake.answering = True
        until(lambda: len(fake.commands) > heard_again + 50)  # half a second of exchange, heard again
        assert backend.state().mode == STAND_MODE
        resumed = fake.commands[heard_again:]
        assert all(
            (c.mode, c.vx, c.vy, c.yaw) == (STAND_MODE, 0.0, 0.0, 0.0) for c in resumed
        )  # not walked on
        backend.command(VelocityCommand(0.3, 0.0, 0.0))
        until(lambda: fake.commands[-1].vx > 0.29)  # a fresh command is
    finally:
        backend.close()


def test_an_agent_that_stops_commanding_leaves_the_go1_standing_not_walking_blind(fake: FakeGo1) -> None:
    """A loop blocked on a camera read, or gone, must not leave its last walk re-sent at 100 Hz."""
    backend = Go1Backend(
        "go1-test", robot_ip="127.0.0.1", robot_port=fake.port, local_port=0, command_hold_s=0.3
    )
    try:
        backend.command(VelocityCommand(0.4, 0.0, 0.0))
        until(lambda: bool(fake.commands) and fake.commands[-1].vx > 0.39)
        until(lambda: fake.commands[-1].mode == STAND_MODE)  # no new command for 0.3 s
        assert (fake.commands[-1].vx, fake.commands[-1].yaw) == (0.0, 0.0)
        backend.command(VelocityCommand(0.4, 0.0, 0.0))  # the agent again: it walks again
        until(lambda: fake.commands[-1].vx > 0.39)
    finally:
        backend.close()


@pytest.mark.parametrize(
    ("asked", "sent"),
    [
        (
            VelocityCommand(9.0, -4.0, 7.0),
            VelocityCommand(GO1_MAX_SPEED_M_S, -GO1_MAX_SPEED_M_S, GO1_MAX_YAW_RATE_RAD_S),
        ),
        (VelocityCommand(math.nan, 0.0, 0.2), VelocityCommand(0.0, 0.0, 0.0)),
        (VelocityCommand(0.3, 0.0, math.inf), VelocityCommand(0.0, 0.0, 0.0)),
        (VelocityCommand(0.45, 0.1, -1.0), VelocityCommand(0.45, 0.1, -1.0)),  # the agent's own: as asked
    ],
)
def test_a_go1_is_never_sent_more_than_its_caps_or_anything_not_a_number(
    asked: VelocityCommand, sent: VelocityCommand
) -> None:
    assert within_limits(asked) == sent


def statuses(published: list[RobotMessage]) -> list[RobotStatus]:
    return [m for m in list(published) if isinstance(m, RobotStatus)]


@pytest.mark.timeout(30)
def test_a_mission_on_a_go1_whose_controller_falls_silent_stands_reports_it_and_goes_on(
    fake: FakeGo1,
) -> None:
    fake.set(range_obstacle=(0.0, 0.0, 0.0, 0.0))  # nothing ahead
    backend = Go1WithBlankCamera(
        "go1-test", robot_ip="127.0.0.1", robot_port=fake.port, local_port=0, state_timeout_s=0.3
    )
    published: list[RobotMessage] = []
    mission = blank_search(backend, published.append, AgentConfig(calibrate_s=0.3, camera_retry_s=0.2))
    stop, failures = threading.Event(), []

    def run() -> None:
        try:
            mission.run(stop)
        except BaseException as exc:
            failures.append(exc)

    runner = threading.Thread(target=run, daemon=True)
    runner.start()
    try:
        until(lambda: any(s.mode is RobotMode.SEARCHING for s in statuses(published)), 5)
        until(lambda: any(c.vx > 0 and c.mode == WALK_MODE for c in fake.commands), 5)  # it walks
        fake.answering = False
        until(lambda: len([s for s in statuses(published) if s.mode is RobotMode.FAULT]) >= 2, 5)
        faults = [s for s in statuses(published) if s.mode is RobotMode.FAULT]
        assert all(
            f.last_error and f.last_error.startswith("robot controller silent: no state") for f in faults
        )
        assert fake.commands[-1].mode == 0 and fake.commands[-1].vx == 0.0  # the robot is stood
        seen = len(published)
        fake.answering = True
        until(lambda: any(s.mode is not RobotMode.FAULT for s in statuses(published[seen:])), 5)
        back = next(s for s in statuses(published[seen:]) if s.mode is not RobotMode.FAULT)
        assert back.mode is RobotMode.SEARCHING and back.last_error is None
        until(lambda: any(isinstance(m, TrackSample) for m in published[seen:]), 5)
        first = next(m for m in published[seen:] if isinstance(m, TrackSample)).samples[0].pose
        held = faults[-1].pose
        assert (first.x_m, first.y_m, first.yaw_rad) == (
            held.x_m,
            held.y_m,
            held.yaw_rad,
        )  # nothing across the gap
        walking_again = len(fake.commands)
        until(lambda: any(c.vx > 0 and c.mode == WALK_MODE for c in fake.commands[walking_again:]), 5)
    finally:
        stop.set()
        runner.join(timeout=10)
        backend.close()
    assert not runner.is_alive() and failures == []


AGENT = Path(__file__).with_name("go1_agent.py")
# The tests folder, for ``helpers`` in the agent process, before whatever the environment has.
AGENT_PYTHONPATH = os.pathsep.join(
    filter(None, [str(Path(__file__).resolve().parents[1]), os.environ.get("PYTHONPATH")])
)


@pytest.mark.timeout(60)
def test_sigterm_while_the_controller_is_silent_stops_the_agent_cleanly(fake: FakeGo1) -> None:
    agent = subprocess.Popen(
        [sys.executable, str(AGENT), str(fake.port)],
        env={**os.environ, "PYTHONPATH": AGENT_PYTHONPATH},
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    lines: list[str] = []
    reader = threading.Thread(target=lambda: lines.extend(agent.stdout or []), daemon=True)
    reader.start()
    try:
        until(lambda: any("status searching" in line for line in lines), 20)
        fake.answering = False
        until(lambda: any("status fault robot controller silent" in line for line in lines), 10)
        agent.send_signal(signal.SIGTERM)
        assert agent.wait(timeout=15) == 0, "".join(lines)
    finally:
        if agent.poll() is None:
            agent.kill()
            agent.wait()
    reader.join(timeout=5)
    assert "stopped cleanly\n" in lines, "".join(lines)
    assert fake.commands[-1].crc_ok and (fake.commands[-1].vx, fake.commands[-1].yaw) == (0.0, 0.0)


def test_the_controller_is_asked_without_waiting_and_says_how_long_it_has_been_silent(fake: FakeGo1) -> None:
    backend = connect(fake)
    try:
        until(lambda: backend.controller_silence() is None)  # heard
        fake.answering = False
        until(lambda: backend.controller_silence() is not None)
        silence = backend.controller_silence()
        assert isinstance(silence, Go1StateTimeoutError)
        assert str(silence).startswith(f"no state from the Go1 at 127.0.0.1:{fake.port} for ")
        fake.answering = True
        until(lambda: backend.controller_silence() is None)  # heard again
    finally:
        backend.close()
