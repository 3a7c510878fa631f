"""Tokens and message builders for hub tests (the tokens exist only in tests)."""

from typing import Any

from artemis_shared.messages import (
    ChiefComplaint,
    Measurement,
    PersonDetection,
    Pose2D,
    SitePoint,
    VictimReport,
    VitalsReading,
)

RESPONDER = "responder-token-0123456789"
EMS = "ems-token-0123456789abcdef"
ADMIN = "admin-token-0123456789abcd"
ROBOT = "robot-r1-token-0123456789"
TOKENS = f"responder:medic-1:{RESPONDER},ems-read:county-ems:{EMS},admin:ic:{ADMIN},robot:r1:{ROBOT}"
POSE = Pose2D(x_m=0, y_m=0, yaw_rad=0)
JPEG = b"\xff\xd8\xff\xe0" + bytes(100)


def bearer(token: str) -> dict[str, str]:
    return {"Authorization": f"Bearer {token}"}


def encounter(robot_id: str, name: str, incident_id: str = "inc") -> dict[str, Any]:
    return {"incident_id": incident_id, "robot_id": robot_id, "encounter_id": f"{robot_id}-{name}"}


def detection(
    robot_id: str, name: str, seq: int, x: float, y: float, incident_id: str = "inc", **extra: Any
) -> PersonDetection:
    return PersonDetection(
        **encounter(robot_id, name, incident_id),
        seq=seq,
        detector="blazepose",
        bearing_rad=0.0,
        range_m=1.0,
        robot_pose=POSE,
        position=SitePoint(x_m=x, y_m=y),
        confidence=0.9,
        **extra,
    )


def vitals(robot_id: str, name: str, seq: int, **values: float) -> VitalsReading:
    return VitalsReading(
        **encounter(robot_id, name),
        seq=seq,
        sensor="test",
        **{k: Measurement(value=v) for k, v in values.items()},
    )


def report(robot_id: str, name: str, seq: int, x: float, y: float, **extra: Any) -> VictimReport:
    complaint = extra.pop("complaint", None)
    return VictimReport(
        **encounter(robot_id, name),
        seq=seq,
        location=SitePoint(x_m=x, y_m=y),
        complaint=ChiefComplaint(text=complaint) if complaint else None,
        **extra,
    )
