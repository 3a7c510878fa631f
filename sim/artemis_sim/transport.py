"""The simulated robot's hardware on Zenoh: key expressions and wire formats.

    artemis/sim/robot/<robot_id>/camera    world -> agent  JPEG frame (header + bytes), camera rate
    artemis/sim/robot/<robot_id>/range     world -> agent  {"t", "range_m", "max_range_m"}
    artemis/sim/robot/<robot_id>/imu       world -> agent  {"t", "gyro", "accel"}
    artemis/sim/robot/<robot_id>/cmd_vel   agent -> world  {"vx", "vy", "yaw_rate"}
    artemis/sim/robot/<robot_id>/speaker   agent -> world  query {"text"} -> {"duration_s"}
    artemis/sim/robot/<robot_id>/mic       agent -> world  query {"seconds"} -> header + int16 PCM
    artemis/sim/robot/<robot_id>/touch     agent -> world  query -> {"victim_id"} (null: nobody)

Binary payloads are a 4-byte big-endian header length, a JSON header, then the raw bytes.
"""

import json
import struct
from typing import Any, Literal

Device = Literal["camera", "range", "imu", "cmd_vel", "mic", "speaker", "touch"]
_ROOT = "artemis/sim/robot"


def sim_key(robot_id: str, device: Device) -> str:
    return f"{_ROOT}/{robot_id}/{device}"


def pack(header: dict[str, Any], body: bytes) -> bytes:
    raw = json.dumps(header).encode()
    return struct.pack(">I", len(raw)) + raw + body


def unpack(payload: bytes) -> tuple[dict[str, Any], bytes]:
    """Split a binary payload; ValueError if it is not one."""
    if len(payload) < 4:
        raise ValueError("payload too short for a header")
    (size,) = struct.unpack(">I", payload[:4])
    if 4 + size > len(payload):
        raise ValueError("header length runs past the payload")
    header = json.loads(payload[4 : 4 + size])
    if not isinstance(header, dict):
        raise ValueError("header must be a JSON object")
    return header, payload[4 + size :]


def dumps(value: dict[str, Any]) -> bytes:
    return json.dumps(value).encode()


def loads(payload: bytes) -> dict[str, Any]:
    value = json.loads(payload)
    if not isinstance(value, dict):
        raise ValueError("payload must be a JSON object")
    return value
