"""Robots of the fleet, as the hub last heard from them, and the raw message log."""

from datetime import datetime
from enum import StrEnum
from typing import Annotated, Any

from pydantic import BaseModel, ConfigDict, Field
from sqlalchemy import JSON, BigInteger, Float, Index, Integer, String, UniqueConstraint
from sqlalchemy.orm import Mapped, mapped_column

from artemis_hub.database.core import Base, UtcDateTime
from artemis_shared.messages import NulFree


class Robot(Base):
    __tablename__ = "robot"
    __table_args__ = (UniqueConstraint("incident_id", "robot_id"),)

    id: Mapped[int] = mapped_column(primary_key=True)
    incident_id: Mapped[str] = mapped_column(String(64), index=True)
    robot_id: Mapped[str] = mapped_column(String(64))
    last_seen_at: Mapped[datetime] = mapped_column(UtcDateTime())
    x_m: Mapped[float | None] = mapped_column(Float)
    y_m: Mapped[float | None] = mapped_column(Float)
    yaw_rad: Mapped[float | None] = mapped_column(Float)
    battery_pct: Mapped[float | None] = mapped_column(Float)
    mode: Mapped[str | None] = mapped_column(String(32))
    last_error: Mapped[str | None] = mapped_column(String(500))
    pose_uncertainty_m: Mapped[float | None] = mapped_column(Float)  # the robot's own 1-sigma
    status_seq: Mapped[int] = mapped_column(BigInteger, default=-1)
    # The command post's standing order (artemis_shared.messages.RobotOrder): hold where it is,
    # go back to where it started, both (held on the way back), or neither (search).
    hold: Mapped[bool] = mapped_column(default=False)
    return_to_start: Mapped[bool] = mapped_column(default=False)
    order_revision: Mapped[int] = mapped_column(BigInteger, default=0)  # 0: never ordered
    order_by: Mapped[str | None] = mapped_column(String(100))
    order_reason: Mapped[str | None] = mapped_column(String(200))
    order_at: Mapped[datetime | None] = mapped_column(UtcDateTime())


class RobotMessageRecord(Base):
    """Every message stored exactly once: the unique key is what makes replays harmless."""

    __tablename__ = "robot_message"
    __table_args__ = (UniqueConstraint("incident_id", "message_id"),)

    id: Mapped[int] = mapped_column(primary_key=True)
    incident_id: Mapped[str] = mapped_column(String(64))
    message_id: Mapped[str] = mapped_column(String(140))
    robot_id: Mapped[str] = mapped_column(String(64), index=True)
    seq: Mapped[int] = mapped_column(BigInteger)
    kind: Mapped[str] = mapped_column(String(16))
    created_at: Mapped[datetime] = mapped_column(UtcDateTime())
    received_at: Mapped[datetime] = mapped_column(UtcDateTime())
    payload: Mapped[dict[str, Any]] = mapped_column(JSON)


class TrackPoint(Base):
    """One dead-reckoned pose: together, the robot's path, which responders may take as clear ground."""

    __tablename__ = "track_point"

    id: Mapped[int] = mapped_column(BigInteger().with_variant(Integer, "sqlite"), primary_key=True)
    incident_id: Mapped[str] = mapped_column(String(64))
    robot_id: Mapped[str] = mapped_column(String(64))
    t: Mapped[datetime] = mapped_column(UtcDateTime())
    x_m: Mapped[float] = mapped_column(Float)
    y_m: Mapped[float] = mapped_column(Float)
    yaw_rad: Mapped[float] = mapped_column(Float)

    __table_args__ = (Index("ix_track_point_robot_t", "incident_id", "robot_id", "t"),)


class TrackPointRead(BaseModel):
    model_config = ConfigDict(from_attributes=True)

    t: datetime
    x_m: float
    y_m: float
    yaw_rad: float


class RobotRead(BaseModel):
    model_config = ConfigDict(from_attributes=True)

    robot_id: str
    incident_id: str
    last_seen_at: datetime
    x_m: float | None
    y_m: float | None
    yaw_rad: float | None
    battery_pct: float | None
    mode: str | None
    last_error: str | None
    pose_uncertainty_m: float | None = None  # 1-sigma, worst direction: how far off x_m, y_m may be
    hold: bool  # ordered to hold; ``mode`` "held" once the robot has stopped for it
    return_to_start: bool  # ordered back to its start; ``mode`` "returning", then "returned" there
    order_by: str | None
    order_reason: str | None
    order_at: datetime | None
    status_age_s: float | None = None


class OrderRequest(BaseModel):
    reason: Annotated[str, Field(max_length=200, description="why (kept with the order)"), NulFree] | None = (
        None
    )


class OrderChange(StrEnum):
    """What one tap on the command post changes in a robot's standing order."""

    HOLD = "hold"  # stand where it is (a robot on its way back stays ordered back)
    RELEASE = "release"  # the hold ends: it goes on with its search, or on its way back
    RETURN = "return"  # go back to where it started (ends a hold: the operator wants it moving)
    SEARCH = "search"  # neither held nor ordered back: search again

    def applied(self, hold: bool, return_to_start: bool) -> tuple[bool, bool]:
        """The order (hold, return_to_start) after this change."""
        if self is OrderChange.HOLD:
            return True, return_to_start
        if self is OrderChange.RELEASE:
            return False, return_to_start
        return False, self is OrderChange.RETURN
