"""Store robot messages exactly once and apply what they say to robots and victims.

A batch is applied in the caller's one transaction: robots and observations (with their victims) it
touches are loaded in one query each, the message log, track points, vitals, transcripts and stream
events are written with one executemany per table, autoflush is off while the messages are applied,
and each changed victim or robot gets one stream event per batch. Payloads are encoded to JSON by
pydantic (``EncodedJson``), never dumped to dicts first: this loop runs thousands of times a second.
"""

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from datetime import datetime, timedelta
from typing import Any, cast

from sqlalchemy import Table, insert
from sqlalchemy.dialects.postgresql import insert as postgresql_insert
from sqlalchemy.dialects.sqlite import insert as sqlite_insert
from sqlalchemy.orm import Session

from artemis_hub.database.core import Base, EncodedJson
from artemis_hub.event.models import EventKind
from artemis_hub.event.service import emit_many, lock_event_order
from artemis_hub.observation import service as observations
from artemis_hub.observation.models import Observation
from artemis_hub.observation.service import PendingRecords
from artemis_hub.robot.models import Robot, RobotMessageRecord, TrackPoint
from artemis_hub.robot.service import apply_status, load_robots, read, touch_robot
from artemis_hub.victim.merge import auto_merge, separate_two_people
from artemis_hub.victim.models import Victim
from artemis_hub.victim.service import inputs_changed, refresh_position, summaries
from artemis_shared.messages import (
    PersonDetection,
    PoseSample,
    RobotMessage,
    RobotStatus,
    TrackSample,
    Transcript,
    VictimReport,
    VitalsReading,
)
from artemis_shared.timeutil import utc_now

EncounterMessage = PersonDetection | VitalsReading | Transcript | VictimReport


@dataclass(frozen=True)
class MergePolicy:
    radius_m: float = 2.0
    window: timedelta = timedelta(minutes=15)


@dataclass
class Batch:
    """What one batch has loaded and changed."""

    robots: dict[str, Robot]
    observations: dict[observations.ObservationKey, Observation]
    moved_robots: set[str] = field(default_factory=set)
    victims: list[Victim] = field(default_factory=list)
    tracks: dict[str, list[PoseSample]] = field(default_factory=dict)  # robot -> poses, in seq order
    records: PendingRecords = field(default_factory=PendingRecords)

    def touched(self, victim: Victim) -> None:
        if not any(v is victim for v in self.victims):
            self.victims.append(victim)


def insert_new(
    session: Session, messages: Sequence[RobotMessage], sent: Mapping[str, str] | None = None
) -> set[str]:
    """Log the messages; the ids of those not logged before. The unique key is the idempotency gate:
    with several hubs on one database, the first to insert a message applies it, the others skip it.
    ``sent``: message_id -> the JSON text it arrived as (already validated), logged as it is."""
    dialect = session.get_bind().dialect.name
    insert_fn = postgresql_insert if dialect == "postgresql" else sqlite_insert
    statement = (
        insert_fn(_table(RobotMessageRecord))
        .on_conflict_do_nothing(index_elements=["incident_id", "message_id"])
        .returning(RobotMessageRecord.message_id)
    )
    received_at, sent = utc_now(), sent or {}
    rows = [_record(m, received_at, sent.get(m.message_id)) for m in messages]
    return set(session.scalars(statement, rows))


def store_batch(
    session: Session,
    incident_id: str,
    messages: Sequence[RobotMessage],
    policy: MergePolicy | None = None,
    sent: Mapping[str, str] | None = None,
) -> list[RobotMessage]:
    """Store the messages not seen before (duplicates inside the batch too); return those stored.
    ``sent`` maps message ids to the JSON text they arrived as, if known (see ``insert_new``)."""
    unique = _unique_in_order(_with_bundled_parts(messages), incident_id)
    if not unique:
        return []
    new_ids = insert_new(session, unique, sent)
    fresh = [m for m in unique if m.message_id in new_ids]
    if not fresh:
        return []
    lock_event_order(session)  # before any robot or victim row (see event.service)
    with session.no_autoflush:
        batch = _load(session, incident_id, fresh)
        _touch_robots(session, incident_id, fresh, batch)
        for message in _newest_status_only(fresh):
            _apply(session, message, batch)
    batch.records.insert(session)
    _store_tracks(session, incident_id, batch)
    _settle(session, incident_id, batch, policy or MergePolicy())
    return fresh


def _table(model: type[Base]) -> Table:
    return cast(Table, model.__table__)


def _load(session: Session, incident_id: str, messages: Sequence[RobotMessage]) -> Batch:
    keys = {(m.robot_id, m.encounter_id) for m in messages if isinstance(m, EncounterMessage)}
    return Batch(
        robots=load_robots(session, incident_id, {m.robot_id for m in messages}),
        observations=observations.load_observations(session, incident_id, keys),
    )


def _unique_in_order(messages: Sequence[RobotMessage], incident_id: str) -> list[RobotMessage]:
    unique: dict[str, RobotMessage] = {}
    for message in messages:
        if message.incident_id == incident_id:
            unique.setdefault(message.message_id, message)
    return sorted(unique.values(), key=lambda m: (m.robot_id, m.seq))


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


def _record(message: RobotMessage, received_at: datetime, sent: str | None) -> dict[str, Any]:
    return {
        "incident_id": message.incident_id,
        "message_id": message.message_id,
        "robot_id": message.robot_id,
        "seq": message.seq,
        "kind": message.kind,
        "created_at": message.created_at,
        "received_at": received_at,
        "payload": _payload(message, sent),
    }


def _payload(message: RobotMessage, sent: str | None) -> EncodedJson:
    """The message as the robot sent it, less snapshot bytes (kept once, in the detection table);
    re-encoded only when it carries a snapshot or arrived some other way than as JSON text."""
    if isinstance(message, PersonDetection):
        return EncodedJson(message.model_dump_json(exclude={"snapshot": {"jpeg"}}))
    if isinstance(message, VictimReport):
        return EncodedJson(message.model_dump_json(exclude={"detection": {"snapshot": {"jpeg"}}}))
    return EncodedJson(sent if sent is not None else message.model_dump_json())


def _touch_robots(session: Session, incident_id: str, messages: Sequence[RobotMessage], batch: Batch) -> None:
    """Seen now, by the hub's clock: a robot's own may be anything (a Go1 keeps no time while off),
    and by it a robot whose clock was behind showed as silent, and one ahead as heard after it died."""
    now = utc_now()
    for robot_id in {message.robot_id for message in messages}:
        touch_robot(session, batch.robots, incident_id, robot_id, now)


def _newest_status_only(messages: Sequence[RobotMessage]) -> list[RobotMessage]:
    """Every message is logged, but of a robot's statuses in one batch only the newest is applied."""
    newest = {m.robot_id: m.seq for m in messages if isinstance(m, RobotStatus)}  # sorted by seq already
    return [m for m in messages if not isinstance(m, RobotStatus) or m.seq == newest[m.robot_id]]


def _apply(session: Session, message: RobotMessage, batch: Batch) -> None:
    match message:
        case RobotStatus():
            if apply_status(batch.robots[message.robot_id], message):
                batch.moved_robots.add(message.robot_id)
        case TrackSample():
            batch.tracks.setdefault(message.robot_id, []).extend(message.samples)
        case PersonDetection() | VitalsReading() | Transcript() | VictimReport():
            _apply_encounter(session, message, batch)
        case _:
            raise ValueError(f"unknown message kind {message.kind!r}")


def _apply_encounter(session: Session, message: EncounterMessage, batch: Batch) -> None:
    observation = observations.observation_for(session, batch.observations, message)
    match message:
        case PersonDetection():
            observations.record_detection(session, observation, message)
        case VitalsReading():
            observations.record_vitals(batch.records, observation, message)
            inputs_changed(observation.victim)
        case Transcript():
            observations.record_transcript(batch.records, observation, message)
            inputs_changed(observation.victim)
        case VictimReport():
            observations.record_report(session, observation, message)
            inputs_changed(observation.victim)
    batch.touched(observation.victim)


def _store_tracks(session: Session, incident_id: str, batch: Batch) -> None:
    """One executemany for every robot's points (tracks are a large share of a fleet's traffic) and
    one stream event per robot."""
    if not batch.tracks:
        return
    rows = [
        {
            "incident_id": incident_id,
            "robot_id": r,
            "t": s.t,
            "x_m": s.pose.x_m,
            "y_m": s.pose.y_m,
            "yaw_rad": s.pose.yaw_rad,
        }
        for r, samples in batch.tracks.items()
        for s in samples
    ]
    session.execute(insert(_table(TrackPoint)), rows)
    emit_many(session, incident_id, [(EventKind.TRACK, _track_event(r, s)) for r, s in batch.tracks.items()])


def _track_event(robot_id: str, samples: Sequence[PoseSample]) -> dict[str, Any]:
    points = [
        {"t": s.t.isoformat(), "x_m": s.pose.x_m, "y_m": s.pose.y_m, "yaw_rad": s.pose.yaw_rad}
        for s in samples
    ]
    return {"robot_id": robot_id, "points": points}


def _settle(session: Session, incident_id: str, batch: Batch, policy: MergePolicy) -> None:
    """After the batch: place victims, merge duplicates across robots, one stream event per change."""
    session.flush()
    survivors: list[Victim] = []
    for victim in batch.victims:
        refresh_position(victim)
        if victim.merged_into_id is None:
            for changed in [*separate_two_people(session, victim), victim]:
                survivor = auto_merge(session, changed, policy.radius_m, policy.window)
                if not any(s is survivor for s in survivors):
                    survivors.append(survivor)
    live = [v for v in survivors if v.merged_into_id is None]
    events: list[tuple[EventKind, Any]] = [
        (EventKind.VICTIM, EncodedJson(s.model_dump_json())) for s in summaries(session, live)
    ]
    events += [
        (EventKind.ROBOT, EncodedJson(read(batch.robots[r]).model_dump_json()))
        for r in sorted(batch.moved_robots)
    ]
    emit_many(session, incident_id, events)
