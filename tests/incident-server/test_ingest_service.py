"""Ingest stores each message once, whatever the order or number of deliveries."""

import json
from collections.abc import Callable

from helpers.hub import JPEG, detection, report, vitals
from sqlalchemy import func, select
from sqlalchemy.orm import Session, sessionmaker

from artemis_hub.database.core import transaction
from artemis_hub.event.models import Event
from artemis_hub.ingest.service import store_batch
from artemis_hub.observation.models import DetectionRecord, VitalsRecord
from artemis_hub.robot.models import Robot, RobotMessageRecord
from artemis_hub.victim.merge import merge
from artemis_hub.victim.models import Merge, Victim, VictimState
from artemis_hub.victim.service import summary
from artemis_shared.messages import InterviewStatus, RobotMessage, RobotStatus, Snapshot


def _count(factory: sessionmaker[Session], model: type) -> int:
    with factory() as session:
        return int(session.scalar(select(func.count()).select_from(model)) or 0)


def _store(factory: sessionmaker[Session], messages: list[RobotMessage]) -> list[RobotMessage]:
    with transaction(factory) as session:
        return store_batch(session, "inc", messages)


def test_duplicates_in_and_across_batches_are_stored_once(
    session_factory: sessionmaker[Session], status_factory: Callable[..., RobotStatus]
) -> None:
    messages: list[RobotMessage] = [status_factory(seq) for seq in range(5)]
    assert len(_store(session_factory, [*messages, messages[0], messages[3]])) == 5
    assert _store(session_factory, messages) == []
    assert _count(session_factory, RobotMessageRecord) == 5


def test_a_late_status_never_rolls_the_robot_back(
    session_factory: sessionmaker[Session], status_factory: Callable[..., RobotStatus]
) -> None:
    _store(session_factory, [status_factory(7, battery_pct=40.0)])
    _store(session_factory, [status_factory(3, battery_pct=90.0)])
    with session_factory() as session:
        robot = session.scalars(select(Robot)).one()
        assert (robot.status_seq, robot.battery_pct, robot.x_m) == (7, 40.0, 7.0)
    assert _count(session_factory, RobotMessageRecord) == 2  # the late one is still logged


def test_a_status_tells_how_far_off_the_robot_may_be_and_an_older_robot_says_nothing(
    session_factory: sessionmaker[Session], status_factory: Callable[..., RobotStatus]
) -> None:
    _store(session_factory, [status_factory(1, pose_uncertainty_m=1.25)])
    with session_factory() as session:
        assert session.scalars(select(Robot)).one().pose_uncertainty_m == 1.25
    _store(session_factory, [status_factory(2)])  # a robot that keeps no covariance
    with session_factory() as session:
        assert session.scalars(select(Robot)).one().pose_uncertainty_m is None


def test_messages_for_another_incident_are_not_stored(
    session_factory: sessionmaker[Session], status_factory: Callable[..., RobotStatus]
) -> None:
    assert _store(session_factory, [status_factory(1, incident_id="other")]) == []
    assert _count(session_factory, RobotMessageRecord) == 0


def test_out_of_order_encounter_messages_make_one_victim_located_by_its_report(
    session_factory: sessionmaker[Session],
) -> None:
    messages: list[RobotMessage] = [
        report("r1", "e1", 3, 5.5, 4.5, age_years=30),
        vitals("r1", "e1", 2, spo2_pct=88),
        detection("r1", "e1", 1, 5.0, 5.0),
    ]
    _store(session_factory, messages)
    with session_factory() as session:
        victim = session.scalars(select(Victim)).one()
        assert (victim.x_m, victim.y_m) == (5.5, 4.5)  # the report's estimate beats the first sighting
        assert (victim.state, victim.needs_triage) == (VictimState.UNASSESSED, True)
        assert len(victim.observations) == 1


def test_a_late_older_report_moves_no_one_back(session_factory: sessionmaker[Session]) -> None:
    _store(session_factory, [report("r1", "e1", 12, 20, 20, location_uncertainty_m=0.5)])
    _store(session_factory, [report("r1", "e1", 10, 5, 5, location_uncertainty_m=8.0)])
    with session_factory() as session:
        found = summary(session, session.scalars(select(Victim)).one())
    # the newer report's place and uncertainty, together (not its uncertainty at the older place)
    assert (found.x_m, found.y_m, found.location_uncertainty_m) == (20, 20, 0.5)


def test_a_report_alone_carries_its_lost_parts(session_factory: sessionmaker[Session]) -> None:
    sighting = detection("r1", "e1", 1, 2, 2, snapshot=Snapshot(jpeg=JPEG))
    reading = vitals("r1", "e1", 2, heart_rate_bpm=120)
    _store(session_factory, [report("r1", "e1", 3, 2, 2, detection=sighting, vitals=[reading])])
    assert _count(session_factory, DetectionRecord) == _count(session_factory, VitalsRecord) == 1
    assert _store(session_factory, [sighting, reading]) == []  # the late originals are duplicates
    with session_factory() as session:
        assert session.scalars(select(DetectionRecord)).one().snapshot_jpeg == JPEG


def test_every_change_is_streamed_with_increasing_sequence(
    session_factory: sessionmaker[Session], status_factory: Callable[..., RobotStatus]
) -> None:
    _store(session_factory, [status_factory(1), detection("r1", "e1", 2, 1, 1)])
    _store(session_factory, [vitals("r1", "e1", 3, heart_rate_bpm=99)])
    with session_factory() as session:
        events = list(session.scalars(select(Event).order_by(Event.id)))
    assert [e.kind for e in events] == ["victim", "robot", "victim"]
    assert events[2].payload["id"] == events[0].payload["id"]
    assert [e.id for e in events] == sorted({e.id for e in events})


def test_two_robots_reporting_one_person_make_one_victim(session_factory: sessionmaker[Session]) -> None:
    _store(session_factory, [detection("r1", "a", 1, 10.0, 10.0)])
    _store(session_factory, [detection("r2", "b", 1, 11.0, 10.5), detection("r2", "c", 2, 20.0, 20.0)])
    with session_factory() as session:
        live = session.scalars(
            select(Victim).where(Victim.merged_into_id.is_(None)).order_by(Victim.id)
        ).all()
        assert len(live) == 2
        merged = live[0]
        assert {o.robot_id for o in merged.observations} == {"r1", "r2"}
        assert (merged.x_m, merged.y_m) == (10.5, 10.25)


def test_the_same_robot_never_merges_its_own_encounters(session_factory: sessionmaker[Session]) -> None:
    _store(session_factory, [detection("r1", "a", 1, 10.0, 10.0), detection("r1", "b", 2, 10.5, 10.0)])
    with session_factory() as session:
        assert len(session.scalars(select(Victim).where(Victim.merged_into_id.is_(None))).all()) == 2


def _logged(factory: sessionmaker[Session]) -> dict[str, object]:
    with factory() as session:
        return {r.message_id: r.payload for r in session.scalars(select(RobotMessageRecord))}


def test_the_log_keeps_a_message_as_it_arrived_but_never_its_snapshot_bytes(
    session_factory: sessionmaker[Session],
) -> None:
    as_sent = (
        '{"kind": "status", "incident_id": "inc", "robot_id": "r1", "seq": 4, "battery_pct": 50, "mode":'
        ' "idle", "pose": {"x_m": 1, "y_m": 2, "yaw_rad": 0}, "created_at": "2026-01-01T02:00:00+02:00"}'
    )
    status = RobotStatus.model_validate_json(as_sent)
    sighting = detection("r1", "e1", 5, 2, 2, snapshot=Snapshot(jpeg=JPEG))
    with transaction(session_factory) as session:
        store_batch(
            session, "inc", [status, sighting], sent={"r1:4": as_sent, "r1:5": sighting.model_dump_json()}
        )
    logged = _logged(session_factory)
    assert logged["r1:4"] == json.loads(as_sent)  # no message_id, the robot's own offset: as sent
    assert logged["r1:5"] == json.loads(sighting.model_dump_json(exclude={"snapshot": {"jpeg"}}))


def _interview_of_live_victim(factory: sessionmaker[Session]) -> InterviewStatus | None:
    with factory() as session:
        (victim,) = session.scalars(select(Victim).where(Victim.merged_into_id.is_(None))).all()
        return summary(session, victim).interview


def test_a_cut_interview_is_shown_until_another_robot_completes_one(
    session_factory: sessionmaker[Session],
) -> None:
    _store(session_factory, [report("r1", "a", 1, 10.0, 10.0, interview=InterviewStatus.CUT_SHORT)])
    assert _interview_of_live_victim(session_factory) is InterviewStatus.CUT_SHORT
    _store(session_factory, [report("r2", "b", 1, 10.5, 10.0, interview=InterviewStatus.COMPLETED)])
    assert _interview_of_live_victim(session_factory) is InterviewStatus.COMPLETED
    # A later robot that could not hold its interview takes nothing away from the finished one.
    _store(session_factory, [report("r3", "c", 1, 10.0, 10.5, interview=InterviewStatus.NOT_HELD)])
    assert _interview_of_live_victim(session_factory) is InterviewStatus.COMPLETED


def test_a_report_without_the_interview_field_leaves_it_unknown(
    session_factory: sessionmaker[Session],
) -> None:
    _store(session_factory, [report("r1", "a", 1, 10.0, 10.0)])
    assert _interview_of_live_victim(session_factory) is None


def _live(factory: sessionmaker[Session]) -> list[set[str]]:
    """The live victims, each as the robots that reported it."""
    with factory() as session:
        victims = session.scalars(select(Victim).where(Victim.merged_into_id.is_(None)).order_by(Victim.id))
        return [{o.robot_id for o in v.observations} for v in victims]


def test_two_robots_told_different_ages_keep_two_people_a_metre_apart(
    session_factory: sessionmaker[Session],
) -> None:
    _store(session_factory, [report("r1", "a", 1, 10.0, 10.0, age_years=30)])
    _store(session_factory, [report("r2", "b", 1, 11.0, 10.0, age_years=71)])
    assert _live(session_factory) == [{"r1"}, {"r2"}]
    _store(session_factory, [report("r3", "c", 1, 10.5, 10.0, age_years=33)])  # the first one again
    assert _live(session_factory) == [{"r1", "r3"}, {"r2"}]


def test_the_hub_undoes_its_merge_when_the_ages_given_later_disagree(
    session_factory: sessionmaker[Session],
) -> None:
    _store(session_factory, [detection("r1", "a", 1, 10.0, 10.0), detection("r2", "b", 1, 11.0, 10.0)])
    assert _live(session_factory) == [{"r1", "r2"}]  # two sightings 1 m apart: one person, so far
    _store(session_factory, [report("r1", "a", 2, 10.0, 10.0, age_years=30)])
    _store(session_factory, [report("r2", "b", 2, 11.0, 10.0, age_years=71)])
    assert _live(session_factory) == [{"r1"}, {"r2"}]
    with session_factory() as session:
        (merge,) = session.scalars(select(Merge)).all()
        assert (merge.undone_by, merge.undo_reason) == ("hub", "ages 71 and 30 were given: two people")
    _store(session_factory, [vitals("r2", "b", 3, heart_rate_bpm=90)])  # never merged again
    assert _live(session_factory) == [{"r1"}, {"r2"}]


def test_a_responders_merge_stands_whatever_ages_the_robots_heard(
    session_factory: sessionmaker[Session],
) -> None:
    _store(session_factory, [report("r1", "a", 1, 10.0, 10.0, age_years=30)])
    _store(session_factory, [report("r2", "b", 1, 20.0, 10.0, age_years=71)])
    with transaction(session_factory) as session:
        first, second = session.scalars(select(Victim).order_by(Victim.id)).all()
        merge(session, first, second, reason="one person: the robot misheard", actor="medic-1")
    _store(session_factory, [vitals("r2", "b", 2, heart_rate_bpm=90)])
    assert _live(session_factory) == [{"r1", "r2"}]
