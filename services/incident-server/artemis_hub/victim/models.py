"""Victims: one row per person, however many robots reported them."""

from datetime import datetime
from enum import StrEnum
from typing import Any

from pydantic import BaseModel, ConfigDict
from sqlalchemy import JSON, Float, ForeignKey, Integer, String, UniqueConstraint
from sqlalchemy.orm import Mapped, mapped_column, relationship

from artemis_hub.database.core import Base, UtcDateTime


class VictimState(StrEnum):
    UNASSESSED = "unassessed"  # no acuity yet (e.g. triage-api has no model loaded)
    AWAITING_TRIAGE = "awaiting_triage"  # triage-api unreachable; retried
    TRIAGED = "triaged"
    REACHED = "reached"
    TREATED = "treated"
    TRANSPORTED = "transported"
    DECEASED = "deceased"


class Victim(Base):
    __tablename__ = "victim"

    id: Mapped[int] = mapped_column(primary_key=True)
    incident_id: Mapped[str] = mapped_column(String(64), index=True)
    state: Mapped[str] = mapped_column(String(32), default=VictimState.UNASSESSED)
    found_at: Mapped[datetime] = mapped_column(UtcDateTime())
    updated_at: Mapped[datetime] = mapped_column(UtcDateTime())
    x_m: Mapped[float | None] = mapped_column(Float)
    y_m: Mapped[float | None] = mapped_column(Float)
    acuity: Mapped[int | None] = mapped_column(Integer)
    mci_category: Mapped[str | None] = mapped_column(String(16))
    report: Mapped[dict[str, Any] | None] = mapped_column(JSON)  # latest VictimReport as sent
    needs_triage: Mapped[bool] = mapped_column(default=False)
    report_version: Mapped[int] = mapped_column(Integer, default=0)  # bumps on every new report
    triage_error: Mapped[str | None] = mapped_column(String(500))

    observations: Mapped[list["Observation"]] = relationship(back_populates="victim")


class Observation(Base):
    """One robot's encounter with a person; several observations may be one victim."""

    __tablename__ = "observation"
    __table_args__ = (UniqueConstraint("incident_id", "robot_id", "encounter_id"),)

    id: Mapped[int] = mapped_column(primary_key=True)
    incident_id: Mapped[str] = mapped_column(String(64))
    robot_id: Mapped[str] = mapped_column(String(64))
    encounter_id: Mapped[str] = mapped_column(String(64))
    victim_id: Mapped[int] = mapped_column(ForeignKey("victim.id"), index=True)
    first_seen_at: Mapped[datetime] = mapped_column(UtcDateTime())

    victim: Mapped[Victim] = relationship(back_populates="observations")


class ObservationRead(BaseModel):
    model_config = ConfigDict(from_attributes=True)

    robot_id: str
    encounter_id: str
    first_seen_at: datetime


class VictimRead(BaseModel):
    model_config = ConfigDict(from_attributes=True)

    id: int
    incident_id: str
    state: VictimState
    found_at: datetime
    updated_at: datetime
    x_m: float | None
    y_m: float | None
    acuity: int | None
    mci_category: str | None
    triage_error: str | None
    observations: list[ObservationRead]
    report: dict[str, Any] | None
