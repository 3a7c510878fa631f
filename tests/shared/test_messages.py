"""Contract tests: every message round-trips, impossible values are refused with the field named."""

import base64
import re
from datetime import UTC, datetime, timedelta, timezone

import pytest
from pydantic import ValidationError

from artemis_shared.keys import (
    decode_message,
    encode_message,
    hub_order_key,
    key_for,
    parse_robot_key,
    robot_key,
)
from artemis_shared.messages import (
    ChiefComplaint,
    HubAck,
    Landmark,
    Measurement,
    PersonDetection,
    Pose2D,
    PoseSample,
    RobotMessage,
    RobotOrder,
    RobotStatus,
    SitePoint,
    Snapshot,
    TrackSample,
    Transcript,
    VictimReport,
    VitalsReading,
)

JPEG = b"\xff\xd8\xff\xe0" + b"\x00" * 64
BASE = {"incident_id": "inc-1", "robot_id": "go1-a"}
POSE = Pose2D(x_m=3.0, y_m=-2.5, yaw_rad=1.0)


def _detection(seq: int = 2) -> PersonDetection:
    return PersonDetection(
        **BASE,
        seq=seq,
        encounter_id="go1-a-e1",
        detector="blazepose",
        bearing_rad=0.2,
        range_m=1.4,
        range_source="rangefinder",
        robot_pose=POSE,
        position=SitePoint(x_m=4.0, y_m=-2.0),
        confidence=0.9,
        landmarks=[Landmark(x=0.5, y=0.5, z=0.0, visibility=0.9)] * 33,
        snapshot=Snapshot(jpeg=JPEG),
    )


def _vitals(seq: int = 3) -> VitalsReading:
    return VitalsReading(
        **BASE,
        seq=seq,
        encounter_id="go1-a-e1",
        sensor="sim",
        heart_rate_bpm=Measurement(value=112, quality=0.8),
        resp_rate_per_min=Measurement(value=24),
        spo2_pct=Measurement(absent_reason="error"),
        systolic_bp_mmhg=Measurement(value=95),
        diastolic_bp_mmhg=Measurement(value=60),
        temperature_c=Measurement(value=36.4),
    )


def _transcript(seq: int = 4) -> Transcript:
    return Transcript(
        **BASE,
        seq=seq,
        encounter_id="go1-a-e1",
        question_id="where-hurts",
        question="Where does it hurt?",
        recognised_text="my chest hurts",
        stt_engine="faster-whisper-base",
        stt_confidence=0.7,
        responded=True,
    )


def every_message() -> list[RobotMessage]:
    t0 = datetime(2026, 1, 1, tzinfo=UTC)
    return [
        RobotStatus(**BASE, seq=0, pose=POSE, battery_pct=77.5, mode="searching", last_error=None),
        TrackSample(
            **BASE, seq=1, samples=[PoseSample(t=t0 + timedelta(seconds=i), pose=POSE) for i in range(3)]
        ),
        _detection(),
        _vitals(),
        _transcript(),
        VictimReport(
            **BASE,
            seq=5,
            encounter_id="go1-a-e1",
            location=SitePoint(x_m=4, y_m=-2),
            location_uncertainty_m=0.8,
            detection=_detection(),
            vitals=[_vitals()],
            transcripts=[_transcript()],
            complaint=ChiefComplaint(text="my chest hurts", category="chest_pain", confidence=0.9),
            interview="completed",
            mental_status="alert",
            follows_commands=True,
            ambulatory=False,
            age_years=54,
            pain_0_10=7,
            injury=False,
        ),
    ]


@pytest.mark.parametrize("message", every_message(), ids=lambda m: m.kind)
def test_every_message_round_trips_through_its_zenoh_key(message: RobotMessage) -> None:
    key = key_for(message)
    assert parse_robot_key(key).stream == message.kind
    assert decode_message(key, encode_message(message)) == message


def test_message_id_is_derived_from_robot_and_seq() -> None:
    status = every_message()[0]
    assert status.message_id == "go1-a:0"


def test_a_message_id_that_disagrees_with_robot_and_seq_is_refused() -> None:
    with pytest.raises(ValidationError, match="message_id must be"):
        RobotStatus(**BASE, seq=1, message_id="go1-a:2", pose=POSE, battery_pct=50, mode="idle")


def test_timestamps_are_normalised_to_utc_and_naive_ones_refused() -> None:
    eastern = datetime(2026, 1, 1, 12, tzinfo=timezone(timedelta(hours=-5)))
    status = RobotStatus(**BASE, seq=1, pose=POSE, battery_pct=50, mode="idle", created_at=eastern)
    assert status.created_at == datetime(2026, 1, 1, 17, tzinfo=UTC)
    assert status.created_at.utcoffset() == timedelta(0)
    with pytest.raises(ValidationError, match="created_at"):
        RobotStatus(**BASE, seq=1, pose=POSE, battery_pct=50, mode="idle", created_at=datetime(2026, 1, 1))


@pytest.mark.parametrize("created_at", ["9999-12-31T23:59:59-01:00", "0001-01-01T00:00:00+01:00"])
def test_a_time_out_of_range_in_utc_is_refused_naming_the_field(created_at: str) -> None:
    status = RobotStatus(**BASE, seq=1, pose=POSE, battery_pct=50, mode="idle")
    raw = status.model_dump(mode="json") | {"created_at": created_at}
    with pytest.raises(ValidationError) as caught:  # not an OverflowError, which nothing catches
        RobotStatus.model_validate(raw)
    assert caught.value.errors()[0]["loc"] == ("created_at",)


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("heart_rate_bpm", 351),
        ("spo2_pct", 100.5),
        ("resp_rate_per_min", -1),
        ("systolic_bp_mmhg", 400),
        ("diastolic_bp_mmhg", -5),
        ("temperature_c", 55),
    ],
)
def test_impossible_vitals_are_refused_naming_the_field_and_range(field: str, value: float) -> None:
    with pytest.raises(ValidationError) as caught:
        VitalsReading(**BASE, seq=1, encounter_id="e", sensor="s", **{field: Measurement(value=value)})
    error = caught.value.errors()[0]
    assert error["loc"][0] == field
    assert "allowed range" in error["msg"]


@pytest.mark.parametrize(
    ("field", "value"), [("heart_rate_bpm", 0), ("resp_rate_per_min", 0), ("spo2_pct", 62)]
)
def test_grave_but_possible_vitals_pass(field: str, value: float) -> None:
    reading = VitalsReading(**BASE, seq=1, encounter_id="e", sensor="s", **{field: Measurement(value=value)})
    measurement = getattr(reading, field)
    assert measurement is not None and measurement.value == value


def test_diastolic_above_systolic_is_refused() -> None:
    with pytest.raises(ValidationError, match="diastolic_bp_mmhg must not exceed"):
        VitalsReading(
            **BASE,
            seq=1,
            encounter_id="e",
            sensor="s",
            systolic_bp_mmhg=Measurement(value=80),
            diastolic_bp_mmhg=Measurement(value=90),
        )


def test_a_measurement_needs_a_value_or_a_reason_for_its_absence() -> None:
    with pytest.raises(ValidationError, match="either value or absent_reason"):
        Measurement()
    with pytest.raises(ValidationError, match="either value or absent_reason"):
        Measurement(value=80, absent_reason="error")


@pytest.mark.parametrize("bad", [{"battery_pct": 101}, {"seq": -1}, {"robot_id": "a/b"}, {"robot_id": "r*"}])
def test_status_field_errors_name_the_field(bad: dict[str, object]) -> None:
    fields = {**BASE, "seq": 1, "pose": POSE, "battery_pct": 50, "mode": "idle"} | bad
    with pytest.raises(ValidationError) as caught:
        RobotStatus(**fields)  # type: ignore[arg-type]
    assert caught.value.errors()[0]["loc"][0] == next(iter(bad))


def test_unknown_fields_are_refused() -> None:
    with pytest.raises(ValidationError, match="extra"):
        RobotStatus(**BASE, seq=1, pose=POSE, battery_pct=50, mode="idle", colour="red")  # type: ignore[call-arg]


def test_snapshot_must_be_a_jpeg_of_bounded_size() -> None:
    assert Snapshot(jpeg=base64.b64encode(JPEG).decode()).jpeg == JPEG  # type: ignore[arg-type]
    with pytest.raises(ValidationError, match="JPEG"):
        Snapshot(jpeg=b"\x89PNG\r\n")
    with pytest.raises(ValidationError, match="at most"):
        Snapshot(jpeg=JPEG + b"\x00" * 600_000)
    with pytest.raises(ValidationError, match="exactly one"):
        Snapshot()


def test_track_samples_must_be_in_time_order() -> None:
    t0 = datetime(2026, 1, 1, tzinfo=UTC)
    samples = [PoseSample(t=t0 + timedelta(seconds=s), pose=POSE) for s in (0, 2, 1)]
    with pytest.raises(ValidationError, match="time order"):
        TrackSample(**BASE, seq=1, samples=samples)


def test_a_report_cannot_bundle_another_persons_vitals() -> None:
    other = VitalsReading(
        **BASE, seq=9, encounter_id="someone-else", sensor="s", heart_rate_bpm=Measurement(value=70)
    )
    with pytest.raises(ValidationError, match="belongs to another encounter"):
        VictimReport(
            **BASE, seq=10, encounter_id="go1-a-e1", location=SitePoint(x_m=0, y_m=0), vitals=[other]
        )


def _elsewhere(part: RobotMessage, same: str) -> RobotMessage:
    """The part as another incident's, or another robot's, would send it."""
    return type(part).model_validate(part.model_dump() | {same: "elsewhere", "message_id": ""})


@pytest.mark.parametrize("same", ["incident_id", "robot_id"])
@pytest.mark.parametrize("part", ["detection", "vitals", "transcripts"])
def test_a_bundled_part_of_another_incident_or_robot_is_refused_naming_the_field(
    part: str, same: str
) -> None:
    # The hub stores each part under its own incident: one of another incident's was stored there,
    # or (a report of another incident) its parts were stored here while the report was not.
    own = {"detection": _detection(seq=2), "vitals": _vitals(seq=3), "transcripts": _transcript(seq=4)}[part]
    bundled = _elsewhere(own, same)
    field = "detection" if part == "detection" else f"{part}[0]"
    with pytest.raises(
        ValidationError, match=rf"{re.escape(field)}\.{same} 'elsewhere' is not the report's '{BASE[same]}'"
    ):
        VictimReport(
            **BASE,
            seq=10,
            encounter_id="go1-a-e1",
            location=SitePoint(x_m=0, y_m=0),
            **{part: bundled if part == "detection" else [bundled]},  # type: ignore[arg-type]
        )


@pytest.mark.parametrize(("part", "field"), [("detection", "detection"), ("vitals", "vitals[0]")])
def test_a_bundled_part_with_a_seq_not_below_the_reports_is_refused_naming_it(part: str, field: str) -> None:
    bundled = {"detection": _detection(seq=10), "vitals": [_vitals(seq=10)]}[part]
    with pytest.raises(
        ValidationError, match=rf"{re.escape(field)}\.seq must be lower than the report's seq 10"
    ):
        VictimReport(
            **BASE, seq=10, encounter_id="go1-a-e1", location=SitePoint(x_m=0, y_m=0), **{part: bundled}
        )


def test_two_bundled_parts_sharing_a_seq_are_refused_naming_both() -> None:
    # The hub stores a part once per message id: the second of the two was acked and lost.
    with pytest.raises(ValidationError, match=r"detection\.seq 4 is also vitals\[1\]\.seq"):
        VictimReport(
            **BASE,
            seq=10,
            encounter_id="go1-a-e1",
            location=SitePoint(x_m=0, y_m=0),
            vitals=[_vitals(seq=3), _vitals(seq=4)],
            detection=_detection(seq=4),
        )
    VictimReport(  # the same parts, each with its own seq
        **BASE,
        seq=10,
        encounter_id="go1-a-e1",
        location=SitePoint(x_m=0, y_m=0),
        vitals=[_vitals(seq=3), _vitals(seq=4)],
        detection=_detection(seq=5),
    )


def test_an_unknown_interview_status_is_refused_naming_the_field() -> None:
    with pytest.raises(ValidationError, match=r"interview\n.*'completed', 'timed_out', 'cut_short'"):
        VictimReport(
            **BASE, seq=11, encounter_id="go1-a-e1", location=SitePoint(x_m=0, y_m=0), interview="partial"
        )


def test_a_nul_character_in_free_text_is_refused_naming_the_field() -> None:
    heard = {"encounter_id": "e1", "question_id": "age", "question": "How old are you?", "responded": True}
    with pytest.raises(ValidationError, match=r"recognised_text\n.*must not contain NUL"):
        Transcript(**BASE, seq=12, **heard, recognised_text="I am\x0030", stt_engine="whisper")
    with pytest.raises(ValidationError, match=r"complaint.text\n.*must not contain NUL"):
        VictimReport(
            **BASE,
            seq=13,
            encounter_id="e1",
            location=SitePoint(x_m=0, y_m=0),
            complaint={"text": "chest\x00"},
        )


def test_a_message_on_the_wrong_key_is_refused() -> None:
    status = every_message()[0]
    wrong = robot_key("inc-1", "another-robot", "status")
    with pytest.raises(ValueError, match="arrived on key"):
        decode_message(wrong, encode_message(status))
    with pytest.raises(ValueError, match="not an ARTEMIS robot key"):
        parse_robot_key("artemis/inc-1/robot/go1-a/teleport")


def test_hub_ack_round_trips() -> None:
    ack = HubAck(robot_id="go1-a", seqs=[1, 2, 5], hub_id="hub-1")
    assert HubAck.model_validate_json(ack.model_dump_json()) == ack


def test_a_robot_order_names_what_is_wrong_and_travels_on_its_own_key() -> None:
    with pytest.raises(ValidationError, match=r"revision\n.*greater than or equal to 0"):
        RobotOrder(incident_id="inc-1", robot_id="go1-a", hold=True, revision=-1)
    with pytest.raises(ValidationError, match=r"robot_id\n.*pattern"):
        RobotOrder(incident_id="inc-1", robot_id="go1/a", hold=True, revision=1)
    order = RobotOrder(incident_id="inc-1", robot_id="go1-a", hold=True, revision=3, reason="medics there")
    assert RobotOrder.model_validate_json(order.model_dump_json()) == order
    assert hub_order_key("inc-1", "go1-a") == "artemis/inc-1/hub/order/go1-a"
