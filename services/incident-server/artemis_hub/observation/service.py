"""Record what a robot observed and attach it to the right victim."""

from collections import defaultdict
from dataclasses import dataclass, field
from datetime import datetime
from typing import Any, cast

from sqlalchemy import Table, insert, select
from sqlalchemy.orm import Session, selectinload

from artemis_hub.database.core import EncodedJson
from artemis_hub.observation.models import DetectionRecord, Observation, TranscriptRecord, VitalsRecord
from artemis_hub.victim.models import Victim, VictimState
from artemis_shared.messages import PersonDetection, SitePoint, Transcript, VictimReport, VitalsReading

_VITALS = (
    "heart_rate_bpm",
    "resp_rate_per_min",
    "spo2_pct",
    "systolic_bp_mmhg",
    "diastolic_bp_mmhg",
    "temperature_c",
)
# One measurement: a newer systolic paired with an older diastolic could be no real pressure at all
# (diastolic above systolic), so the newest reading with either supplies both.
_BLOOD_PRESSURE = ("systolic_bp_mmhg", "diastolic_bp_mmhg")
EncounterMessage = PersonDetection | VitalsReading | Transcript | VictimReport


ObservationKey = tuple[str, str]  # (robot_id, encounter_id)


@dataclass
class PendingRecords:
    """Vitals and transcripts of a batch, written with one executemany per table (not one ORM
    object each) once their observations, some new in this batch, have ids."""

    rows: dict[Table, list[tuple[Observation, dict[str, Any]]]] = field(
        default_factory=lambda: defaultdict(list)
    )

    def add(self, table: Table, observation: Observation, row: dict[str, Any]) -> None:
        self.rows[table].append((observation, row))

    def insert(self, session: Session) -> None:
        if not self.rows:
            return
        session.flush()  # new observations get their ids
        for table, pending in self.rows.items():
            session.execute(insert(table), [{**row, "observation_id": o.id} for o, row in pending])
        self.rows.clear()


def load_observations(
    session: Session, incident_id: str, keys: set[ObservationKey]
) -> dict[ObservationKey, Observation]:
    """The observations a batch touches, in one query."""
    if not keys:
        return {}
    robots = {robot for robot, _encounter in keys}
    rows = session.scalars(
        select(Observation)
        .where(Observation.incident_id == incident_id, Observation.robot_id.in_(robots))
        .where(Observation.encounter_id.in_({encounter for _robot, encounter in keys}))
        .options(selectinload(Observation.victim).selectinload(Victim.observations))
    )
    return {(o.robot_id, o.encounter_id): o for o in rows if (o.robot_id, o.encounter_id) in keys}


def observation_for(
    session: Session, known: dict[ObservationKey, Observation], message: EncounterMessage
) -> Observation:
    """The observation of this robot's encounter; a new victim if the encounter is new."""
    key = (message.robot_id, message.encounter_id)
    if key not in known:
        known[key] = _new_observation(session, message)
    observation = known[key]
    observation.last_seen_at = max(observation.last_seen_at, message.created_at)
    return observation


def _new_observation(session: Session, message: EncounterMessage) -> Observation:
    at = message.created_at
    victim = Victim(
        incident_id=message.incident_id,
        state=VictimState.UNASSESSED,
        found_at=at,
        updated_at=at,
        needs_triage=False,
        inputs_version=0,
    )
    observation = Observation(
        incident_id=message.incident_id,
        robot_id=message.robot_id,
        encounter_id=message.encounter_id,
        victim=victim,
        first_seen_at=at,
        last_seen_at=at,
        report_seq=-1,
    )
    session.add_all([victim, observation])
    return observation


def _place(observation: Observation, point: SitePoint | None, source: str) -> bool:
    """Set the observation's position; a report's estimate is never replaced by a first sighting's."""
    if point is None or (source == "detection" and observation.position_source == "report"):
        return False
    observation.x_m, observation.y_m, observation.position_source = point.x_m, point.y_m, source
    return True


def record_detection(session: Session, observation: Observation, detection: PersonDetection) -> bool:
    snapshot = detection.snapshot.jpeg if detection.snapshot else None
    session.add(
        DetectionRecord(
            observation=observation,
            message_id=detection.message_id,
            created_at=detection.created_at,
            detector=detection.detector,
            confidence=detection.confidence,
            bearing_rad=detection.bearing_rad,
            range_m=detection.range_m,
            x_m=detection.position.x_m if detection.position else None,
            y_m=detection.position.y_m if detection.position else None,
            snapshot_jpeg=snapshot,
            landmarks=[lm.model_dump() for lm in detection.landmarks] if detection.landmarks else None,
        )
    )
    return _place(observation, detection.position, "detection")


def record_vitals(pending: PendingRecords, observation: Observation, reading: VitalsReading) -> None:
    present = {name for name in _VITALS if getattr(reading, name) is not None}
    row: dict[str, Any] = {
        "message_id": reading.message_id,
        "created_at": reading.created_at,
        "sensor": reading.sensor,
        "measurements": EncodedJson(reading.model_dump_json(include=present)),  # value, quality, reason
    }
    for name in _VITALS:
        measurement = getattr(reading, name)
        row[name] = measurement.value if measurement is not None else None
    pending.add(_table(VitalsRecord), observation, row)


def record_transcript(pending: PendingRecords, observation: Observation, transcript: Transcript) -> None:
    row = {
        "message_id": transcript.message_id,
        "created_at": transcript.created_at,
        "question_id": transcript.question_id,
        "question": transcript.question,
        "recognised_text": transcript.recognised_text,
        "stt_engine": transcript.stt_engine,
        "stt_confidence": transcript.stt_confidence,
        "responded": transcript.responded,
    }
    pending.add(_table(TranscriptRecord), observation, row)


def _table(model: type[VitalsRecord] | type[TranscriptRecord]) -> Table:
    return cast(Table, model.__table__)


def record_report(session: Session, observation: Observation, report: VictimReport) -> bool:
    """Keep the newest report (by seq); its bundled parts are stored by the ingest like any message."""
    if report.seq < observation.report_seq:
        # An older report arriving late: the newer one's position stands, as its uncertainty does.
        return False
    observation.report = report.model_dump(mode="json", exclude={"detection", "vitals", "transcripts"})
    observation.report_seq = report.seq
    return _place(observation, report.location, "report")


def latest_vitals(session: Session, observation_ids: list[int]) -> dict[str, tuple[datetime, float]]:
    """The newest value of each vital across observations; blood pressure as one pair.

    Within one observation (one robot) the newest is the highest seq: that robot's wall clock may
    step back (a Go1 keeps no time while off), and a reading dated before it would never count.
    Only across robots, which share no seq, do their clocks decide."""
    rows = session.scalars(select(VitalsRecord).where(VitalsRecord.observation_id.in_(observation_ids)))
    by_observation: dict[int, list[VitalsRecord]] = defaultdict(list)
    for row in rows:
        by_observation[row.observation_id].append(row)
    latest: dict[str, tuple[datetime, float]] = {}
    for _observation, readings in sorted(by_observation.items()):  # a tie goes the same way every pass
        own = _newest_of(sorted(readings, key=lambda r: (_seq(r.message_id), r.id)))
        _keep_later(latest, own)
    return latest


def _seq(message_id: str) -> int:
    return int(message_id.rsplit(":", 1)[1])  # a message id is robot_id:seq (artemis_shared.messages)


def _newest_of(readings: list[VitalsRecord]) -> dict[str, tuple[datetime, float]]:
    """The last value of each vital in the order given; blood pressure from the last reading with either."""
    latest: dict[str, tuple[datetime, float]] = {}
    for row in readings:
        if any(getattr(row, name) is not None for name in _BLOOD_PRESSURE):
            for name in _BLOOD_PRESSURE:
                latest.pop(name, None)
        for name in _VITALS:
            value = getattr(row, name)
            if value is not None:
                latest[name] = (row.created_at, value)
    return latest


def _keep_later(latest: dict[str, tuple[datetime, float]], other: dict[str, tuple[datetime, float]]) -> None:
    """Take another robot's values where they are the later ones; its blood pressure as a pair."""
    for name in [n for n in other if n not in _BLOOD_PRESSURE]:
        if name not in latest or other[name][0] >= latest[name][0]:
            latest[name] = other[name]
    theirs = max((other[n][0] for n in _BLOOD_PRESSURE if n in other), default=None)
    ours = max((latest[n][0] for n in _BLOOD_PRESSURE if n in latest), default=None)
    if theirs is not None and (ours is None or theirs >= ours):
        for name in _BLOOD_PRESSURE:
            latest.pop(name, None)
            if name in other:
                latest[name] = other[name]
