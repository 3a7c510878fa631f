"""One robot's encounter with a person and everything it recorded there.

Records hang off the observation, not the victim, so that merging two victims (the same person seen
by two robots) or undoing that merge only moves observations and never rewrites a measurement.
"""

from datetime import datetime
from typing import TYPE_CHECKING, Any

from sqlalchemy import JSON, Float, ForeignKey, LargeBinary, String, UniqueConstraint
from sqlalchemy.orm import Mapped, mapped_column, relationship

from artemis_hub.database.core import Base, UtcDateTime

if TYPE_CHECKING:
    from artemis_hub.victim.models import Victim


class Observation(Base):
    __tablename__ = "observation"
    __table_args__ = (UniqueConstraint("incident_id", "robot_id", "encounter_id"),)

    id: Mapped[int] = mapped_column(primary_key=True)
    incident_id: Mapped[str] = mapped_column(String(64))
    robot_id: Mapped[str] = mapped_column(String(64))
    encounter_id: Mapped[str] = mapped_column(String(64))
    victim_id: Mapped[int] = mapped_column(ForeignKey("victim.id"), index=True)
    first_seen_at: Mapped[datetime] = mapped_column(UtcDateTime())
    last_seen_at: Mapped[datetime] = mapped_column(UtcDateTime())
    x_m: Mapped[float | None] = mapped_column(Float)
    y_m: Mapped[float | None] = mapped_column(Float)
    position_source: Mapped[str | None] = mapped_column(String(16))  # "report" beats "detection"
    report: Mapped[dict[str, Any] | None] = mapped_column(JSON)  # the latest VictimReport, as sent
    report_seq: Mapped[int] = mapped_column(default=-1)

    victim: Mapped["Victim"] = relationship(back_populates="observations")


class DetectionRecord(Base):
    __tablename__ = "detection"

    id: Mapped[int] = mapped_column(primary_key=True)
    observation_id: Mapped[int] = mapped_column(ForeignKey("observation.id"), index=True)
    observation: Mapped[Observation] = relationship()
    message_id: Mapped[str] = mapped_column(String(140))
    created_at: Mapped[datetime] = mapped_column(UtcDateTime())
    detector: Mapped[str] = mapped_column(String(32))
    confidence: Mapped[float] = mapped_column(Float)
    bearing_rad: Mapped[float] = mapped_column(Float)
    range_m: Mapped[float | None] = mapped_column(Float)
    x_m: Mapped[float | None] = mapped_column(Float)
    y_m: Mapped[float | None] = mapped_column(Float)
    landmarks: Mapped[list[dict[str, float]] | None] = mapped_column(JSON)
    snapshot_jpeg: Mapped[bytes | None] = mapped_column(LargeBinary)  # kept with the record: one commit


class VitalsRecord(Base):
    __tablename__ = "vitals"

    id: Mapped[int] = mapped_column(primary_key=True)
    observation_id: Mapped[int] = mapped_column(ForeignKey("observation.id"), index=True)
    observation: Mapped[Observation] = relationship()
    message_id: Mapped[str] = mapped_column(String(140))
    created_at: Mapped[datetime] = mapped_column(UtcDateTime())
    sensor: Mapped[str] = mapped_column(String(100))
    heart_rate_bpm: Mapped[float | None] = mapped_column(Float)
    resp_rate_per_min: Mapped[float | None] = mapped_column(Float)
    spo2_pct: Mapped[float | None] = mapped_column(Float)
    systolic_bp_mmhg: Mapped[float | None] = mapped_column(Float)
    diastolic_bp_mmhg: Mapped[float | None] = mapped_column(Float)
    temperature_c: Mapped[float | None] = mapped_column(Float)
    measurements: Mapped[dict[str, Any]] = mapped_column(JSON)  # value, quality or absent reason per vital


class TranscriptRecord(Base):
    __tablename__ = "transcript"

    id: Mapped[int] = mapped_column(primary_key=True)
    observation_id: Mapped[int] = mapped_column(ForeignKey("observation.id"), index=True)
    observation: Mapped[Observation] = relationship()
    message_id: Mapped[str] = mapped_column(String(140))
    created_at: Mapped[datetime] = mapped_column(UtcDateTime())
    question_id: Mapped[str] = mapped_column(String(64))
    question: Mapped[str] = mapped_column(String(500))
    recognised_text: Mapped[str | None] = mapped_column(String(2000))
    stt_engine: Mapped[str] = mapped_column(String(100))
    stt_confidence: Mapped[float | None] = mapped_column(Float)
    responded: Mapped[bool]
