"""Store robot messages exactly once and apply what they say to robots and victims.

Everything a batch changes is written, with its stream events, in the caller's one transaction.
"""

from collections.abc import Sequence
from dataclasses import dataclass, field
from datetime import timedelta

from sqlalchemy import select
from sqlalchemy.orm import Session

from artemis_hub.event.models import EventKind
from artemis_hub.event.service import emit
from artemis_hub.observation import service as observations
from artemis_hub.robot.models import RobotMessageRecord
from artemis_hub.robot.service import apply_status, record_track, robot_summary, touch_robot
from artemis_hub.victim.merge import auto_merge
from artemis_hub.victim.models import Victim
from artemis_hub.victim.service import emit_victim, inputs_changed, reobserve
from artemis_shared.messages import (
    PersonDetection,
    RobotMessage,
    RobotStatus,
    TrackSample,
    Transcript,
    VictimReport,
    VitalsReading,
)
from artemis_shared.timeutil import utc_now


@dataclass(frozen=True)
class MergePolicy:
    radius_m: float = 2.0
    window: timedelta = timedelta(minutes=15)


@dataclass
class BatchEffects:
    victims: dict[int, Victim] = field(default_factory=dict)
    robots: set[str] = field(default_factory=set)
    reports: int = 0


def already_stored(session: Session, incident_id: str, message_ids: Sequence[str]) -> set[str]:
    rows = session.scalars(
        select(RobotMessageRecord.message_id).where(
            RobotMessageRecord.incident_id == incident_id, RobotMessageRecord.message_id.in_(message_ids)
        )
    )
    return set(rows)


def store_batch(
    session: Session, incident_id: str, messages: Sequence[RobotMessage], policy: MergePolicy | None = None
) -> list[RobotMessage]:
    """Store the messages not seen before (duplicates inside the batch too); return those stored."""
    messages = _with_bundled_parts(messages)
    seen = already_stored(session, incident_id, [m.message_id for m in messages])
    effects, fresh = BatchEffects(), []
    for message in _unique_in_order(messages, seen, incident_id):
        session.add(_record(message))
        _apply(session, message, effects)
        fresh.append(message)
    _settle(session, incident_id, effects, policy or MergePolicy())
    return fresh


def _unique_in_order(
    messages: Sequence[RobotMessage], seen: set[str], incident_id: str
) -> list[RobotMessage]:
    unique: dict[str, RobotMessage] = {}
    for message in messages:
        if message.message_id not in seen and message.incident_id == incident_id:
            unique.setdefault(message.message_id, message)
    return sorted(unique.values(), key=lambda m: (m.robot_id, m.seq))


def _record(message: RobotMessage) -> RobotMessageRecord:
    return RobotMessageRecord(
        incident_id=message.incident_id,
        message_id=message.message_id,
        robot_id=message.robot_id,
        seq=message.seq,
        kind=message.kind,
        created_at=message.created_at,
        received_at=utc_now(),
        payload=_payload(message),
    )


def _payload(message: RobotMessage) -> dict[str, object]:
    """The message as JSON, less snapshot bytes (kept once, in the detection table)."""
    if isinstance(message, PersonDetection):
        return message.model_dump(mode="json", exclude={"snapshot": {"jpeg"}})
    if isinstance(message, VictimReport):
        return message.model_dump(mode="json", exclude={"detection": {"snapshot": {"jpeg"}}})
    return message.model_dump(mode="json")


def _with_bundled_parts(messages: Sequence[RobotMessage]) -> list[RobotMessage]:
    """A report bundles its detection, vitals, transcripts: kept even if their own sends were lost."""
    expanded: list[RobotMessage] = []
    for message in messages:
        if isinstance(message, VictimReport):
            expanded.extend(
                [*([message.detection] if message.detection else []), *message.vitals, *message.transcripts]
            )
        expanded.append(message)
    return expanded


def _apply(session: Session, message: RobotMessage, effects: BatchEffects) -> None:
    touch_robot(session, message.incident_id, message.robot_id, message.created_at)
    match message:
        case RobotStatus():
            if apply_status(session, message):
                effects.robots.add(message.robot_id)
        case TrackSample():
            points = record_track(session, message)
            emit(
                session,
                message.incident_id,
                EventKind.TRACK,
                {"robot_id": message.robot_id, "points": points},
            )
        case PersonDetection() | VitalsReading() | Transcript() | VictimReport():
            _apply_encounter(session, message, effects)
        case _:
            raise ValueError(f"unknown message kind {message.kind!r}")


def _apply_encounter(
    session: Session,
    message: PersonDetection | VitalsReading | Transcript | VictimReport,
    effects: BatchEffects,
) -> None:
    observation = observations.observation_for(session, message)
    match message:
        case PersonDetection():
            observations.record_detection(session, observation, message)
        case VitalsReading():
            observations.record_vitals(session, observation, message)
            inputs_changed(observation.victim)
        case Transcript():
            observations.record_transcript(session, observation, message)
            inputs_changed(observation.victim)
        case VictimReport():
            observations.record_report(session, observation, message)
            inputs_changed(observation.victim)
            effects.reports += 1
    victim = reobserve(session, observation)
    effects.victims[victim.id] = victim


def _settle(session: Session, incident_id: str, effects: BatchEffects, policy: MergePolicy) -> None:
    """After the batch: merge duplicates across robots, then one stream event per changed thing."""
    session.flush()
    survivors: dict[int, Victim] = {}
    for victim in effects.victims.values():
        if victim.merged_into_id is None:
            survivor = auto_merge(session, victim, policy.radius_m, policy.window)
            survivors[survivor.id] = survivor
    for victim in survivors.values():
        if victim.merged_into_id is None:
            emit_victim(session, victim)
    for robot_id in sorted(effects.robots):
        emit(session, incident_id, EventKind.ROBOT, robot_summary(session, incident_id, robot_id))
