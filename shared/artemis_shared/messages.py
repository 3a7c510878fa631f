"""Messages a robot publishes on Zenoh (one class per stream), the hub's acknowledgement, and the
command post's standing order to a robot.

Every robot message carries the robot's id, a per-robot monotonically increasing ``seq`` and a
``message_id`` derived from both, so the hub can store each message exactly once however often
the radio link replays it. Impossible values are rejected here, at the contract, with the field
named in the error, so no service downstream ever sees them.
"""

import base64
import binascii
import math
from enum import StrEnum
from typing import Annotated, Any, Literal, Self

from pydantic import (
    AfterValidator,
    BaseModel,
    ConfigDict,
    Field,
    PlainSerializer,
    PlainValidator,
    StringConstraints,
    ValidationInfo,
    field_validator,
    model_validator,
)

from artemis_shared import SCHEMA_VERSION
from artemis_shared.limits import AGE_LIMIT, PAIN_LIMIT, VITAL_LIMITS, check_vital
from artemis_shared.timeutil import UtcDatetime, utc_now


def refuse_nul(text: str) -> str:
    """PostgreSQL text cannot hold a NUL character: refused at the contract with the field named,
    never met later as a database error that loses the whole batch it came in."""
    if "\x00" in text:
        raise ValueError("must not contain NUL characters")
    return text


NulFree = AfterValidator(refuse_nul)  # on every free-text field a service stores

# Ids become Zenoh key segments, so they must never contain '/', '*', '$', '?' or '#'.
Identifier = Annotated[str, StringConstraints(pattern=r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,63}$")]
Seq = Annotated[int, Field(ge=0, lt=2**63)]
Metres = Annotated[float, Field(allow_inf_nan=False, ge=-100_000, le=100_000)]
Radians = Annotated[float, Field(allow_inf_nan=False, ge=-math.pi, le=math.pi)]
Fraction = Annotated[float, Field(ge=0.0, le=1.0)]
MAX_SNAPSHOT_BYTES = 512 * 1024
MAX_LOCATION_UNCERTAINTY_M = 1000.0  # beyond any site: "anywhere"


def message_id_for(robot_id: str, seq: int) -> str:
    return f"{robot_id}:{seq}"


class Contract(BaseModel):
    """Base of every contract: unknown fields are errors, values are immutable."""

    model_config = ConfigDict(extra="forbid", frozen=True)


class RobotMessage(Contract):
    kind: str  # the stream name; each message class fixes it to a Literal
    schema_version: Literal[1] = SCHEMA_VERSION
    incident_id: Identifier
    robot_id: Identifier
    seq: Seq
    # Derived when absent. Checked by a field validator, which sees robot_id and seq already
    # validated: a model validator in "before" mode would make pydantic turn every JSON payload
    # into Python dicts first and validate those, ~40% more time per message at the hub.
    message_id: str = Field(default="", validate_default=True)
    created_at: UtcDatetime = Field(default_factory=utc_now)

    @field_validator("message_id")
    @classmethod
    def _message_id_is_robot_and_seq(cls, value: str, info: ValidationInfo) -> str:
        if "robot_id" not in info.data or "seq" not in info.data:
            return value  # robot_id or seq is invalid, and already reported
        expected = message_id_for(info.data["robot_id"], info.data["seq"])
        if value and value != expected:
            raise ValueError(f"message_id must be {expected!r} (robot_id:seq), got {value!r}")
        return expected


# --- shared value types -------------------------------------------------------------------


class Pose2D(Contract):
    """A pose in the incident's local site frame (metres, x east, y north, yaw CCW from x)."""

    x_m: Metres
    y_m: Metres
    yaw_rad: Radians


class SitePoint(Contract):
    x_m: Metres
    y_m: Metres


class RobotMode(StrEnum):
    IDLE = "idle"
    SEARCHING = "searching"
    APPROACHING = "approaching"
    INTERVIEWING = "interviewing"
    RETURNING = "returning"  # driving back to where it started (ordered back, battery low, search done)
    TELEOP = "teleop"
    HELD = "held"  # standing still on the command post's order (RobotOrder) until released
    RETURNED = "returned"  # back where it started, standing by (a search done says DONE instead)
    FAULT = "fault"
    DONE = "done"


class MentalStatus(StrEnum):
    """AVPU: the responsiveness scale the robot's interview can judge."""

    ALERT = "alert"
    VERBAL = "verbal"
    PAIN = "pain"
    UNRESPONSIVE = "unresponsive"


class InterviewStatus(StrEnum):
    """How far the robot's interview got. Anything short of COMPLETED means some questions were
    never asked, so an unknown answer is "not asked", not "did not answer": a responder asks in person."""

    COMPLETED = "completed"  # the script ran to its end (a silent victim ends it early, by design)
    TIMED_OUT = "timed_out"  # the time budget ran out before the last question
    CUT_SHORT = "cut_short"  # the robot was stopped mid-interview: no verdict on responsiveness
    NOT_HELD = "not_held"  # no interview (speaker or microphone failed, or no voice): no verdict


# --- status and track ---------------------------------------------------------------------


class RobotStatus(RobotMessage):
    kind: Literal["status"] = "status"
    pose: Pose2D
    battery_pct: Annotated[float, Field(ge=0, le=100)]
    mode: RobotMode
    last_error: Annotated[str, StringConstraints(max_length=500), NulFree] | None = None
    # How far off the pose (and so the track just walked) may be: 1-sigma, worst direction, from
    # the robot's pose covariance; None from a body that keeps none (the scripted replay's).
    pose_uncertainty_m: Annotated[float, Field(ge=0, le=MAX_LOCATION_UNCERTAINTY_M)] | None = None


class PoseSample(Contract):
    t: UtcDatetime
    pose: Pose2D
    source: Literal["imu", "odometry", "fused", "scripted"] = "fused"


class TrackSample(RobotMessage):
    """A batch of dead-reckoned poses: the robot's path, which responders may take as clear."""

    kind: Literal["track"] = "track"
    samples: Annotated[list[PoseSample], Field(min_length=1, max_length=2000)]

    @model_validator(mode="after")
    def _samples_in_time_order(self) -> Self:
        times = [s.t for s in self.samples]
        if times != sorted(times):
            raise ValueError("samples must be in time order")
        return self


# --- detection ------------------------------------------------------------------------------


def _decode_jpeg(value: Any) -> bytes:
    raw = base64.b64decode(value, validate=True) if isinstance(value, str) else value
    if not isinstance(raw, bytes):
        raise ValueError("must be base64 text or bytes")
    if len(raw) > MAX_SNAPSHOT_BYTES:
        raise ValueError(f"must be at most {MAX_SNAPSHOT_BYTES} bytes")
    if not raw.startswith(b"\xff\xd8\xff"):
        raise ValueError("must be a JPEG image")
    return raw


def _validate_jpeg(value: Any) -> bytes:
    try:
        return _decode_jpeg(value)
    except binascii.Error as exc:
        raise ValueError(f"is not valid base64: {exc}") from exc


JpegBytes = Annotated[
    bytes,
    PlainValidator(_validate_jpeg),
    PlainSerializer(lambda b: base64.b64encode(b).decode("ascii"), return_type=str),
]


class Landmark(Contract):
    """One BlazePose landmark, image-normalised x/y in [0, 1] (may leave the frame slightly)."""

    x: Annotated[float, Field(ge=-1, le=2)]
    y: Annotated[float, Field(ge=-1, le=2)]
    z: Annotated[float, Field(allow_inf_nan=False)]
    visibility: Fraction


class Snapshot(Contract):
    """A JPEG of the person: inline bytes (base64 in JSON) or a reference the hub can resolve."""

    jpeg: JpegBytes | None = None
    ref: Annotated[str, StringConstraints(max_length=500), NulFree] | None = None

    @model_validator(mode="after")
    def _one_of(self) -> Self:
        if (self.jpeg is None) == (self.ref is None):
            raise ValueError("exactly one of jpeg or ref must be given")
        return self


class PersonDetection(RobotMessage):
    kind: Literal["detection"] = "detection"
    encounter_id: Identifier  # the robot's own id for this person; links detection, vitals, report
    detector: Literal["blazepose", "hog", "scripted"]
    bearing_rad: Radians  # relative to the robot's heading, positive to the left
    range_m: Annotated[float, Field(ge=0, le=200)] | None = None
    range_source: Literal["rangefinder", "image", "none"] = "none"
    robot_pose: Pose2D
    position: SitePoint | None = None
    confidence: Fraction
    landmarks: Annotated[list[Landmark], Field(min_length=33, max_length=33)] | None = None
    snapshot: Snapshot | None = None


# --- vitals ---------------------------------------------------------------------------------


class AbsentReason(StrEnum):
    """Why a value is missing: FHIR's data-absent-reason codes that a sensor can honestly give."""

    NOT_PERFORMED = "not-performed"
    ERROR = "error"
    UNKNOWN = "unknown"
    NOT_APPLICABLE = "not-applicable"


class Measurement(Contract):
    """A value with its quality, or no value with the reason it is absent."""

    value: Annotated[float, Field(allow_inf_nan=False)] | None = None
    quality: Fraction | None = None
    absent_reason: AbsentReason | None = None

    @model_validator(mode="after")
    def _value_or_reason(self) -> Self:
        if (self.value is None) == (self.absent_reason is None):
            raise ValueError("give either value or absent_reason, not both or neither")
        return self


class VitalsReading(RobotMessage):
    kind: Literal["vitals"] = "vitals"
    encounter_id: Identifier
    sensor: Annotated[str, StringConstraints(min_length=1, max_length=100), NulFree]
    heart_rate_bpm: Measurement | None = None
    resp_rate_per_min: Measurement | None = None
    spo2_pct: Measurement | None = None
    systolic_bp_mmhg: Measurement | None = None
    diastolic_bp_mmhg: Measurement | None = None
    temperature_c: Measurement | None = None

    @field_validator(*VITAL_LIMITS)
    @classmethod
    def _possible(cls, reading: Measurement | None, info: ValidationInfo) -> Measurement | None:
        if reading is not None and reading.value is not None:
            check_vital(info.field_name or "", reading.value)
        return reading

    @model_validator(mode="after")
    def _diastolic_below_systolic(self) -> Self:
        sys_v = self.systolic_bp_mmhg.value if self.systolic_bp_mmhg else None
        dia_v = self.diastolic_bp_mmhg.value if self.diastolic_bp_mmhg else None
        if sys_v is not None and dia_v is not None and dia_v > sys_v:
            raise ValueError("diastolic_bp_mmhg must not exceed systolic_bp_mmhg")
        return self


# --- interview ------------------------------------------------------------------------------


class Transcript(RobotMessage):
    kind: Literal["transcript"] = "transcript"
    encounter_id: Identifier
    question_id: Identifier
    question: Annotated[str, StringConstraints(min_length=1, max_length=500), NulFree]
    recognised_text: Annotated[str, StringConstraints(max_length=2000), NulFree] | None = None
    stt_engine: Annotated[str, StringConstraints(min_length=1, max_length=100), NulFree]
    stt_confidence: Fraction | None = None
    responded: bool


class ChiefComplaint(Contract):
    text: Annotated[str, StringConstraints(max_length=2000), NulFree]
    category: Annotated[str, StringConstraints(max_length=100), NulFree] | None = None
    confidence: Fraction | None = None


class VictimReport(RobotMessage):
    """The robot's whole assessment of one person, self-contained so it survives lost streams."""

    kind: Literal["report"] = "report"
    encounter_id: Identifier
    location: SitePoint
    # 1-sigma in the worst direction, from the robot's pose covariance and the person's extent
    location_uncertainty_m: Annotated[float, Field(ge=0, le=MAX_LOCATION_UNCERTAINTY_M)] | None = None
    detection: PersonDetection | None = None
    vitals: list[VitalsReading] = Field(default_factory=list, max_length=50)
    transcripts: list[Transcript] = Field(default_factory=list, max_length=50)
    complaint: ChiefComplaint | None = None
    interview: InterviewStatus | None = None  # None: from a robot older than this field
    mental_status: MentalStatus | None = None
    follows_commands: bool | None = None
    ambulatory: bool | None = None
    age_years: Annotated[float, Field(ge=AGE_LIMIT.low, le=AGE_LIMIT.high)] | None = None
    pain_0_10: Annotated[int, Field(ge=PAIN_LIMIT.low, le=PAIN_LIMIT.high)] | None = None
    injury: bool | None = None

    @model_validator(mode="after")
    def _parts_are_about_this_person(self) -> Self:
        seen: dict[int, str] = {}
        for field_name, part in self._bundled_parts():
            # The hub stores each part under its own incident_id: one of another incident's would be
            # stored there (or, for a report of another incident, its parts of this one stored here).
            for same in ("incident_id", "robot_id"):
                if (theirs := getattr(part, same)) != (ours := getattr(self, same)):
                    raise ValueError(f"{field_name}.{same} {theirs!r} is not the report's {ours!r}")
            if part.encounter_id != self.encounter_id:
                raise ValueError(f"{part.kind} {part.message_id} belongs to another encounter")
            # Each part was sent before its report. One sharing the report's message_id would be
            # stored in its place (stored once per id) and the report acked yet never stored.
            if part.seq >= self.seq:
                raise ValueError(f"{field_name}.seq must be lower than the report's seq {self.seq}")
            # Parts are stored once per message id, so a second part with the same seq was dropped.
            if (first := seen.setdefault(part.seq, field_name)) != field_name:
                raise ValueError(f"{field_name}.seq {part.seq} is also {first}.seq: each part has its own")
        return self

    def _bundled_parts(self) -> list[tuple[str, PersonDetection | VitalsReading | Transcript]]:
        parts: list[tuple[str, PersonDetection | VitalsReading | Transcript]] = [
            (f"vitals[{i}]", reading) for i, reading in enumerate(self.vitals)
        ]
        parts += [(f"transcripts[{i}]", heard) for i, heard in enumerate(self.transcripts)]
        return parts + ([("detection", self.detection)] if self.detection is not None else [])


AnyRobotMessage = Annotated[
    RobotStatus | TrackSample | PersonDetection | VitalsReading | Transcript | VictimReport,
    Field(discriminator="kind"),
]


class RobotOrder(Contract):
    """The command post's standing order for one robot: hold (stand still where it is), return to
    where it started (``return_to_start``: the staging point, where it is fetched or its battery
    swapped), or neither: search. A hold outranks a return, so a robot held on its way back stands
    until released and then goes on back.

    A state, not an event: the hub sends it when it changes and again after every batch holding a
    status of that robot, so a robot that missed one still gets it within a status period, and
    ``revision`` (raised on every change) lets the robot ignore an older one arriving late. A hold
    travels over the radio: it is not an emergency stop, which stays on the robot itself.
    """

    schema_version: Literal[1] = SCHEMA_VERSION
    incident_id: Identifier
    robot_id: Identifier
    hold: bool
    return_to_start: bool = False  # absent in orders of hubs from before the return order
    revision: Annotated[int, Field(ge=0, lt=2**63)]
    ordered_by: Annotated[str, StringConstraints(max_length=100), NulFree] | None = None
    reason: Annotated[str, StringConstraints(max_length=200), NulFree] | None = None
    ordered_at: UtcDatetime = Field(default_factory=utc_now)


class HubAck(Contract):
    """The hub's word that these seqs of one robot are durably committed (sent after commit)."""

    schema_version: Literal[1] = SCHEMA_VERSION
    robot_id: Identifier
    seqs: Annotated[list[Seq], Field(max_length=10_000)]
    hub_id: Identifier
    committed_at: UtcDatetime = Field(default_factory=utc_now)
