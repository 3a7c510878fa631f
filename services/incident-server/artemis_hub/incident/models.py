"""Incidents and what is known of their site (extent and rubble, in the local metric frame)."""

from datetime import datetime
from typing import Any

from pydantic import BaseModel, ConfigDict, Field
from sqlalchemy import JSON, String
from sqlalchemy.orm import Mapped, mapped_column

from artemis_hub.database.core import Base, UtcDateTime


class Incident(Base):
    __tablename__ = "incident"

    id: Mapped[str] = mapped_column(String(64), primary_key=True)
    name: Mapped[str] = mapped_column(String(200))
    created_at: Mapped[datetime] = mapped_column(UtcDateTime())
    site: Mapped[dict[str, Any] | None] = mapped_column(JSON)


class Obstacle(BaseModel):
    x_min_m: float
    y_min_m: float
    x_max_m: float
    y_max_m: float


class SiteMap(BaseModel):
    """Known ground: the frame's extent and rubble boxes (from a survey, a scene file or a drone)."""

    width_m: float = Field(gt=0, le=100_000)
    height_m: float = Field(gt=0, le=100_000)
    obstacles: list[Obstacle] = Field(default_factory=list, max_length=10_000)


class IncidentRead(BaseModel):
    model_config = ConfigDict(from_attributes=True)

    id: str
    name: str
    created_at: datetime
    site: SiteMap | None


class CasualtyCount(BaseModel):
    """How many people, and how badly hurt, as a command post reports it (METHANE's "N")."""

    incident_id: str
    as_of: datetime
    # Every live report but places a responder found empty, as the tablet's board counts them.
    people: int
    immediate: int
    delayed: int
    minor: int
    expectant_or_dead: int  # START black, and anyone a responder marked deceased
    not_triaged: int
    by_state: dict[str, int]  # every victim state, zeros included (not_found: places found empty)
    possible_duplicate_pairs: int  # reports the hub offers as maybe one person (possible-duplicates)
    people_at_fewest: int  # if every such pair is one person
