"""Store robot messages exactly once and apply what they say to robots and victims."""

from collections.abc import Sequence

from sqlalchemy import select
from sqlalchemy.orm import Session

from artemis_hub.robot.models import RobotMessageRecord
from artemis_hub.robot.service import apply_status, touch_robot
from artemis_hub.victim.service import apply_detection, apply_report
from artemis_shared.messages import PersonDetection, RobotMessage, RobotStatus, VictimReport
from artemis_shared.timeutil import utc_now


def already_stored(session: Session, incident_id: str, message_ids: Sequence[str]) -> set[str]:
    rows = session.scalars(
        select(RobotMessageRecord.message_id).where(
            RobotMessageRecord.incident_id == incident_id,
            RobotMessageRecord.message_id.in_(message_ids),
        )
    )
    return set(rows)


def store_batch(session: Session, incident_id: str, messages: Sequence[RobotMessage]) -> list[RobotMessage]:
    """Store the messages not seen before (duplicates inside the batch too); return those stored."""
    seen = already_stored(session, incident_id, [m.message_id for m in messages])
    fresh: list[RobotMessage] = []
    for message in sorted(messages, key=lambda m: (m.robot_id, m.seq)):
        if message.message_id in seen or message.incident_id != incident_id:
            continue
        seen.add(message.message_id)
        session.add(_record(message))
        _apply(session, message)
        fresh.append(message)
    return fresh


def _record(message: RobotMessage) -> RobotMessageRecord:
    return RobotMessageRecord(
        incident_id=message.incident_id,
        message_id=message.message_id,
        robot_id=message.robot_id,
        seq=message.seq,
        kind=message.kind,
        created_at=message.created_at,
        received_at=utc_now(),
        payload=message.model_dump(mode="json"),
    )


def _apply(session: Session, message: RobotMessage) -> None:
    touch_robot(session, message.incident_id, message.robot_id, message.created_at)
    match message:
        case RobotStatus():
            apply_status(session, message)
        case PersonDetection():
            apply_detection(session, message)
        case VictimReport():
            apply_report(session, message)
        case _:
            pass  # track, vitals and transcripts are kept in the message log for now
