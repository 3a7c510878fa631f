"""The append-only change stream (what websockets replay) and the audit log (who did or read what)."""

from datetime import datetime
from enum import StrEnum
from typing import Any

from pydantic import BaseModel, ConfigDict
from sqlalchemy import JSON, BigInteger, Integer, String
from sqlalchemy.orm import Mapped, mapped_column

from artemis_hub.database.core import Base, UtcDateTime


class EventKind(StrEnum):
    VICTIM = "victim"  # a victim was created or changed (the payload is its summary)
    ROBOT = "robot"  # a robot's status (position, battery, mode)
    TRACK = "track"  # new track points of a robot
    MERGE = "merge"  # two victims became one, or a merge was undone
    SITE = "site"  # the site map (extent, rubble) was set


class Event(Base):
    """One change. ``id`` is the stream sequence number a reconnecting client resumes from."""

    __tablename__ = "event"

    id: Mapped[int] = mapped_column(BigInteger().with_variant(Integer, "sqlite"), primary_key=True)
    incident_id: Mapped[str] = mapped_column(String(64), index=True)
    at: Mapped[datetime] = mapped_column(UtcDateTime())
    kind: Mapped[str] = mapped_column(String(16))
    payload: Mapped[dict[str, Any]] = mapped_column(JSON)


class AuditEntry(Base):
    __tablename__ = "audit_log"

    id: Mapped[int] = mapped_column(BigInteger().with_variant(Integer, "sqlite"), primary_key=True)
    at: Mapped[datetime] = mapped_column(UtcDateTime())
    actor: Mapped[str] = mapped_column(String(100))
    role: Mapped[str] = mapped_column(String(16))
    action: Mapped[str] = mapped_column(String(32))  # "read", "write", "denied"
    method: Mapped[str] = mapped_column(String(8))
    path: Mapped[str] = mapped_column(String(500))
    status_code: Mapped[int] = mapped_column(Integer)
    victim_id: Mapped[int | None] = mapped_column(Integer, index=True)


class EventRead(BaseModel):
    model_config = ConfigDict(from_attributes=True)

    id: int
    at: datetime
    kind: EventKind
    payload: dict[str, Any]
