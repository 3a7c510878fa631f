"""Ingest stores each message once, whatever the order or number of deliveries."""

from collections.abc import Callable

from sqlalchemy import func, select
from sqlalchemy.orm import Session, sessionmaker

from artemis_hub.database.core import transaction
from artemis_hub.ingest.service import store_batch
from artemis_hub.robot.models import Robot, RobotMessageRecord
from artemis_hub.victim.models import Victim, VictimState
from artemis_shared.messages import PersonDetection, Pose2D, RobotStatus, SitePoint, VictimReport

POSE = Pose2D(x_m=0, y_m=0, yaw_rad=0)


def _count(factory: sessionmaker[Session], model: type) -> int:
    with factory() as session:
        return int(session.scalar(select(func.count()).select_from(model)) or 0)


def test_duplicates_in_and_across_batches_are_stored_once(
    session_factory: sessionmaker[Session], status_factory: Callable[..., RobotStatus]
) -> None:
    messages = [status_factory(seq) for seq in range(5)]
    with transaction(session_factory) as session:
        assert len(store_batch(session, "inc", [*messages, messages[0], messages[3]])) == 5
    with transaction(session_factory) as session:
        assert store_batch(session, "inc", messages) == []
    assert _count(session_factory, RobotMessageRecord) == 5


def test_a_late_status_never_rolls_the_robot_back(
    session_factory: sessionmaker[Session], status_factory: Callable[..., RobotStatus]
) -> None:
    with transaction(session_factory) as session:
        store_batch(session, "inc", [status_factory(7, battery_pct=40.0)])
    with transaction(session_factory) as session:
        store_batch(session, "inc", [status_factory(3, battery_pct=90.0)])
    with session_factory() as session:
        robot = session.scalars(select(Robot)).one()
        assert (robot.status_seq, robot.battery_pct, robot.x_m) == (7, 40.0, 7.0)
    assert _count(session_factory, RobotMessageRecord) == 2  # the late one is still logged


def test_messages_for_another_incident_are_not_stored(
    session_factory: sessionmaker[Session], status_factory: Callable[..., RobotStatus]
) -> None:
    with transaction(session_factory) as session:
        assert store_batch(session, "inc", [status_factory(1, incident_id="other")]) == []
    assert _count(session_factory, RobotMessageRecord) == 0


def test_detection_then_report_make_one_victim_that_needs_triage(
    session_factory: sessionmaker[Session],
) -> None:
    ids = {"incident_id": "inc", "robot_id": "r1", "encounter_id": "r1-e1"}
    detection = PersonDetection(
        **ids,
        seq=1,
        detector="scripted",
        bearing_rad=0,
        robot_pose=POSE,
        position=SitePoint(x_m=5, y_m=5),
        confidence=1,
    )
    report = VictimReport(**ids, seq=2, location=SitePoint(x_m=5.5, y_m=4.5), age_years=30)
    with transaction(session_factory) as session:
        store_batch(session, "inc", [report, detection])  # out of order on purpose
    with session_factory() as session:
        victim = session.scalars(select(Victim)).one()
        assert (victim.x_m, victim.y_m) == (5.5, 4.5)  # the report's location wins
        assert victim.state == VictimState.UNASSESSED
        assert victim.needs_triage
        assert len(victim.observations) == 1
