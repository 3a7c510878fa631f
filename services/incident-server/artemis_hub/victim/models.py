"""Victims: one row per person, however many robots reported them, and the merges between them."""

from datetime import datetime
from enum import StrEnum
from typing import Annotated, Any, Generic, Self, TypeVar

from pydantic import BaseModel, Field, field_validator, model_validator
from sqlalchemy import JSON, Float, ForeignKey, Integer, String
from sqlalchemy.orm import Mapped, mapped_column, relationship

from artemis_hub.database.core import Base, UtcDateTime
from artemis_hub.observation.models import Observation
from artemis_shared.messages import InterviewStatus, NulFree
from artemis_shared.triage import MciCategory


class VictimState(StrEnum):
    UNASSESSED = "unassessed"  # no acuity yet (no inputs, or triage-api has no model)
    AWAITING_TRIAGE = "awaiting_triage"  # triage-api unreachable: retried until it answers
    TRIAGED = "triaged"
    REACHED = "reached"
    TREATED = "treated"
    TRANSPORTED = "transported"
    DECEASED = "deceased"
    # A responder went there and found no one: a false detection, or the person moved on. Kept with
    # its history, off the route and the casualty counts; a later find nearby is a new victim.
    NOT_FOUND = "not_found"


# Gone from the site, or never there: whoever a robot reports at that place now is someone else.
NOT_HERE = (VictimState.TRANSPORTED, VictimState.NOT_FOUND)

RESPONDER_STATES = (
    VictimState.REACHED,
    VictimState.TREATED,
    VictimState.TRANSPORTED,
    VictimState.DECEASED,
    VictimState.NOT_FOUND,
)
PRE_TRIAGE_STATES = (VictimState.UNASSESSED, VictimState.AWAITING_TRIAGE)
REASON_MAX = 1000  # a responder's reason, as the request accepts it and the database keeps it whole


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
    acuity_source: Mapped[str | None] = mapped_column(String(16))  # "model" or "responder"
    needs_triage: Mapped[bool] = mapped_column(default=False)
    inputs_version: Mapped[int] = mapped_column(Integer, default=0)  # bumps when triage inputs change
    triage_error: Mapped[str | None] = mapped_column(String(500))
    merged_into_id: Mapped[int | None] = mapped_column(ForeignKey("victim.id"), index=True)

    observations: Mapped[list[Observation]] = relationship(back_populates="victim", order_by=Observation.id)


class Merge(Base):
    """Victim ``absorbed`` was folded into ``survivor``; ``observation_ids`` say what moved, for an undo."""

    __tablename__ = "victim_merge"

    id: Mapped[int] = mapped_column(primary_key=True)
    incident_id: Mapped[str] = mapped_column(String(64))
    survivor_id: Mapped[int] = mapped_column(ForeignKey("victim.id"))
    absorbed_id: Mapped[int] = mapped_column(ForeignKey("victim.id"))
    observation_ids: Mapped[list[int]] = mapped_column(JSON)
    reason: Mapped[str] = mapped_column(String(REASON_MAX))
    actor: Mapped[str] = mapped_column(String(100))
    at: Mapped[datetime] = mapped_column(UtcDateTime())
    undone_at: Mapped[datetime | None] = mapped_column(UtcDateTime())
    undone_by: Mapped[str | None] = mapped_column(String(100))
    undo_reason: Mapped[str | None] = mapped_column(String(REASON_MAX))  # the responder's, or the hub's


class StateChangeRecord(Base):
    """A responder's mark on a victim (reached, deceased, undone …): who, when, from what, and any
    note. Rows are never updated; together they are the victim's care log."""

    __tablename__ = "victim_state_change"

    id: Mapped[int] = mapped_column(primary_key=True)
    victim_id: Mapped[int] = mapped_column(ForeignKey("victim.id"), index=True)
    at: Mapped[datetime] = mapped_column(UtcDateTime())
    from_state: Mapped[str] = mapped_column(String(32))
    to_state: Mapped[str] = mapped_column(String(32))
    actor: Mapped[str] = mapped_column(String(100))
    note: Mapped[str | None] = mapped_column(String(500))
    merge_id: Mapped[int | None] = mapped_column(ForeignKey("victim_merge.id"))  # a mark a merge carried


# --- API schemas ------------------------------------------------------------------------------


class ObservationRead(BaseModel):
    id: int
    robot_id: str
    encounter_id: str
    first_seen_at: datetime
    last_seen_at: datetime
    x_m: float | None
    y_m: float | None


class VitalsRead(BaseModel):
    id: int
    observation_id: int
    created_at: datetime
    sensor: str
    heart_rate_bpm: float | None
    resp_rate_per_min: float | None
    spo2_pct: float | None
    systolic_bp_mmhg: float | None
    diastolic_bp_mmhg: float | None
    temperature_c: float | None
    measurements: dict[str, Any]


class TranscriptRead(BaseModel):
    id: int
    observation_id: int
    created_at: datetime
    question_id: str
    question: str
    recognised_text: str | None
    stt_engine: str
    stt_confidence: float | None
    responded: bool


class DetectionRead(BaseModel):
    id: int
    observation_id: int
    created_at: datetime
    detector: str
    confidence: float
    bearing_rad: float
    range_m: float | None
    x_m: float | None
    y_m: float | None
    snapshot_url: str | None


class AssessmentRead(BaseModel):
    id: int
    created_at: datetime
    source: str
    acuity: int
    mci_category: str
    probabilities: dict[str, float] | None
    rules_fired: list[str]
    model_name: str | None
    model_version: str | None
    actor: str | None
    reason: str | None


class StateChangeRead(BaseModel):
    id: int
    at: datetime
    from_state: VictimState
    to_state: VictimState
    actor: str
    note: str | None


class MergeRead(BaseModel):
    id: int
    survivor_id: int
    absorbed_id: int
    reason: str
    actor: str
    at: datetime
    undone_at: datetime | None
    undone_by: str | None
    undo_reason: str | None  # why it was undone (None: before the hub kept it, or no reason given)


class VictimSummary(BaseModel):
    """What the list, the map and the stream show of a victim."""

    id: int
    incident_id: str
    state: VictimState
    found_at: datetime
    updated_at: datetime
    x_m: float | None
    y_m: float | None
    # The robots' own 1-sigma, worst direction, of how far off x_m, y_m may be (their pose covariance;
    # it grows with time and distance since the start); None when a position has no such guess (a
    # sighting's, an older robot's).
    location_uncertainty_m: float | None
    acuity: int | None
    mci_category: MciCategory | None
    acuity_source: str | None
    triage_error: str | None
    robots: list[str]
    complaint: str | None
    complaint_category: str | None
    mental_status: str | None
    interview: InterviewStatus | None  # the best any robot got: "completed" if one finished
    snapshot_url: str | None
    merged_into_id: int | None


class PossibleDuplicate(BaseModel):
    """Another report that may be this person, for a responder to merge or keep apart."""

    victim_id: int
    distance_m: float
    within_m: float  # how far apart the two may lie and still be one person (the robots' own 2-sigma)
    same_robot: bool  # a robot that reported this victim reported that one too: it came back
    acuity: int | None
    robots: list[str]


class DuplicatePair(BaseModel):
    """Two live reports that may be one person (the list's flags; the detail names the other's level)."""

    victim_ids: tuple[int, int]  # lower id first
    distance_m: float
    within_m: float
    same_robot: bool


class VictimDetail(VictimSummary):
    observations: list[ObservationRead]
    vitals: list[VitalsRead]
    transcripts: list[TranscriptRead]
    detections: list[DetectionRead]
    assessments: list[AssessmentRead]
    merges: list[MergeRead]  # merges into or out of this victim, undone ones included
    # Other reports that may be this person (victim/duplicates.py), nearest first; never merged by the hub.
    possible_duplicates: list[PossibleDuplicate]
    state_changes: list[StateChangeRead]  # responders' marks, oldest first
    age_years: float | None
    pain_0_10: int | None
    follows_commands: bool | None
    ambulatory: bool | None
    injury: bool | None


T = TypeVar("T")


class Page(BaseModel, Generic[T]):
    items: list[T]
    total: int
    limit: int
    offset: int


# --- responder actions -----------------------------------------------------------------------

Reason = Annotated[
    str, Field(min_length=3, max_length=REASON_MAX, description="why: kept in the history"), NulFree
]


class AcuityConfirm(BaseModel):
    reason: Annotated[str, Field(max_length=REASON_MAX), NulFree] | None = None
    # The level the responder saw: a new triage just before the tap would otherwise be recorded
    # as confirmed by someone who never saw it.
    acuity: int | None = Field(
        default=None, ge=1, le=5, description="the level confirmed; 409 if the victim's is no longer it"
    )


class AcuityOverride(BaseModel):
    acuity: int = Field(ge=1, le=5)
    mci_category: MciCategory
    reason: Reason


Note = Annotated[
    str,
    Field(max_length=500, description="optional: what the responder saw or did (kept in the care log)"),
    NulFree,
]


class StateChange(BaseModel):
    state: VictimState = Field(description="reached, treated, transported, deceased or not_found")
    note: Note | None = None

    # A malformed request, whatever the victim's state: 422 naming the field, not a 409 conflict
    # that tells a tablet to reload and try again.
    @field_validator("state")
    @classmethod
    def _a_responders_mark(cls, state: VictimState) -> VictimState:
        if state not in RESPONDER_STATES:
            raise ValueError(f"state {state.value!r} is set by triage, not by a responder")
        return state


class Reopen(BaseModel):
    note: Note | None = None


class MergeRequest(BaseModel):
    other_victim_id: int = Field(ge=1, le=2**31 - 1, description="the victim to fold into this one")
    reason: Reason


class KeepApartRequest(BaseModel):
    other_victim_id: int = Field(ge=1, le=2**31 - 1, description="the report that is someone else")
    reason: Reason


class SplitRequest(BaseModel):
    merge_id: int | None = Field(default=None, ge=1, le=2**31 - 1, description="undo this merge")
    observation_id: int | None = Field(
        default=None, ge=1, le=2**31 - 1, description="or move one observation to a new victim"
    )
    reason: Reason

    @model_validator(mode="after")
    def _exactly_one(self) -> Self:
        if (self.merge_id is None) == (self.observation_id is None):
            raise ValueError("give exactly one of merge_id or observation_id")
        return self
