"""Zenoh key expressions: the one place that spells them.

artemis/<incident>/robot/<robot_id>/<stream>   a robot's published messages
artemis/<incident>/hub/ack/<robot_id>          the hub's HubAck after each commit
artemis/<incident>/hub/order/<robot_id>        the command post's RobotOrder (hold or not)
"""

from dataclasses import dataclass
from typing import Literal, get_args

from pydantic import TypeAdapter

from artemis_shared.messages import (
    AnyRobotMessage,
    PersonDetection,
    RobotMessage,
    RobotStatus,
    TrackSample,
    Transcript,
    VictimReport,
    VitalsReading,
)

Stream = Literal["status", "track", "detection", "vitals", "transcript", "report"]
STREAMS: tuple[Stream, ...] = get_args(Stream)

MESSAGE_FOR_STREAM: dict[Stream, type[RobotMessage]] = {
    "status": RobotStatus,
    "track": TrackSample,
    "detection": PersonDetection,
    "vitals": VitalsReading,
    "transcript": Transcript,
    "report": VictimReport,
}

_ROOT = "artemis"
_ANY_MESSAGE: TypeAdapter[AnyRobotMessage] = TypeAdapter(AnyRobotMessage)


def robot_key(incident_id: str, robot_id: str, stream: Stream) -> str:
    return f"{_ROOT}/{incident_id}/robot/{robot_id}/{stream}"


def key_for(message: RobotMessage) -> str:
    return f"{_ROOT}/{message.incident_id}/robot/{message.robot_id}/{message.kind}"


def all_robots(incident_id: str) -> str:
    return f"{_ROOT}/{incident_id}/robot/**"


def hub_ack_key(incident_id: str, robot_id: str) -> str:
    return f"{_ROOT}/{incident_id}/hub/ack/{robot_id}"


def hub_order_key(incident_id: str, robot_id: str) -> str:
    return f"{_ROOT}/{incident_id}/hub/order/{robot_id}"


@dataclass(frozen=True)
class RobotKey:
    incident_id: str
    robot_id: str
    stream: Stream


def parse_robot_key(key: str) -> RobotKey:
    """Split a robot key; ValueError if it is not one."""
    parts = key.split("/")
    if len(parts) != 5 or parts[0] != _ROOT or parts[2] != "robot" or parts[4] not in STREAMS:
        raise ValueError(f"not an ARTEMIS robot key: {key!r}")
    return RobotKey(incident_id=parts[1], robot_id=parts[3], stream=parts[4])


def decode_message(key: str, payload: bytes) -> RobotMessage:
    """Parse a payload and check it matches its key (raises ValidationError or ValueError)."""
    where = parse_robot_key(key)
    message = _ANY_MESSAGE.validate_json(payload)
    got = (message.incident_id, message.robot_id, message.kind)
    if got != (where.incident_id, where.robot_id, where.stream):
        raise ValueError(f"message {got} arrived on key {key!r}")
    return message


def encode_message(message: RobotMessage) -> bytes:
    return message.model_dump_json().encode()
