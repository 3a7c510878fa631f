"""The Go1 backend against a fake Go1 controller: a UDP socket on 127.0.0.1 that reads HighCmd."""

import socket
import struct
import time

import pytest

from artemis_robot.backend.base import VelocityCommand

sdk = pytest.importorskip("unitree_legged_sdk.robot_interface")
from artemis_robot.backend.go1 import Go1Backend  # noqa: E402

HIGH_CMD_BYTES = 129  # sizeof(HighCmd) in the Go1 SDK 3.8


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


def free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def receive_until(peer: socket.socket, wanted: bytes, timeout_s: float) -> bytes:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        data, _ = peer.recvfrom(4096)
        if wanted in data:
            return data
    raise AssertionError(f"no HighCmd carrying {wanted!r} within {timeout_s} s")


def test_velocity_commands_reach_the_robot_as_valid_high_cmd_packets() -> None:
    peer = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    peer.bind(("127.0.0.1", 0))
    peer.settimeout(2.0)
    backend = Go1Backend(
        "go1-test", robot_ip="127.0.0.1", robot_port=peer.getsockname()[1], local_port=free_udp_port()
    )
    try:
        backend.command(VelocityCommand(0.3, -0.1, 0.25))
        packet = receive_until(peer, struct.pack("<3f", 0.3, -0.1, 0.25), timeout_s=3.0)
        assert len(packet) == HIGH_CMD_BYTES
        words = struct.unpack(f"<{len(packet) // 4 - 1}I", packet[: (len(packet) // 4 - 1) * 4])
        assert unitree_crc32(words) == struct.unpack("<I", packet[-4:])[0]
        assert packet[0:2] == b"\xfe\xef" and packet[2] == 0xEE  # header and HIGHLEVEL flag
    finally:
        backend.close()
    # Closing sends a stop, so the robot does not walk on when the agent goes away.
    receive_until(peer, struct.pack("<3f", 0.0, 0.0, 0.0), timeout_s=3.0)
    peer.close()


def test_no_state_from_the_robot_reads_as_nothing_in_range() -> None:
    peer = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    peer.bind(("127.0.0.1", 0))
    backend = Go1Backend(
        "go1-test", robot_ip="127.0.0.1", robot_port=peer.getsockname()[1], local_port=free_udp_port()
    )
    try:
        assert backend.range().range_m is None
        assert backend.imu().gyro_rad_s == (0.0, 0.0, 0.0)
    finally:
        backend.close()
        peer.close()
