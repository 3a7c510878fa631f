"""Robot state from status messages; out-of-order statuses never roll the state back."""

from datetime import datetime

from sqlalchemy import select
from sqlalchemy.orm import Session

from artemis_hub.robot.models import Robot
from artemis_shared.messages import RobotStatus


def get_or_create(session: Session, incident_id: str, robot_id: str, seen_at: datetime) -> Robot:
    robot = session.scalar(select(Robot).where(Robot.incident_id == incident_id, Robot.robot_id == robot_id))
    if robot is None:
        robot = Robot(incident_id=incident_id, robot_id=robot_id, last_seen_at=seen_at, status_seq=-1)
        session.add(robot)
        session.flush()
    return robot


def touch_robot(session: Session, incident_id: str, robot_id: str, seen_at: datetime) -> Robot:
    robot = get_or_create(session, incident_id, robot_id, seen_at)
    robot.last_seen_at = max(robot.last_seen_at, seen_at)
    return robot


def apply_status(session: Session, status: RobotStatus) -> None:
    robot = get_or_create(session, status.incident_id, status.robot_id, status.created_at)
    if status.seq <= robot.status_seq:
        return  # an older status arrived late
    robot.status_seq = status.seq
    robot.x_m, robot.y_m, robot.yaw_rad = status.pose.x_m, status.pose.y_m, status.pose.yaw_rad
    robot.battery_pct = status.battery_pct
    robot.mode = status.mode
    robot.last_error = status.last_error


def list_robots(session: Session, incident_id: str) -> list[Robot]:
    return list(
        session.scalars(select(Robot).where(Robot.incident_id == incident_id).order_by(Robot.robot_id))
    )
