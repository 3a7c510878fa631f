"""Robot state from status messages (late ones never roll it back) and their tracks."""

from datetime import datetime

from sqlalchemy import select
from sqlalchemy.orm import Session

from artemis_hub.robot.models import OrderChange, Robot, RobotRead, TrackPoint
from artemis_shared.messages import RobotOrder, RobotStatus
from artemis_shared.timeutil import utc_now


def find(session: Session, incident_id: str, robot_id: str) -> Robot | None:
    return session.scalar(select(Robot).where(Robot.incident_id == incident_id, Robot.robot_id == robot_id))


def load_robots(session: Session, incident_id: str, robot_ids: set[str]) -> dict[str, Robot]:
    query = select(Robot).where(Robot.incident_id == incident_id, Robot.robot_id.in_(robot_ids))
    return {r.robot_id: r for r in session.scalars(query)}


def touch_robot(
    session: Session, known: dict[str, Robot], incident_id: str, robot_id: str, seen_at: datetime
) -> Robot:
    """The robot (created on first contact) with its last-seen time moved forward."""
    robot = known.get(robot_id)
    if robot is None:
        robot = known[robot_id] = Robot(
            incident_id=incident_id, robot_id=robot_id, last_seen_at=seen_at, status_seq=-1
        )
        session.add(robot)
    robot.last_seen_at = max(robot.last_seen_at, seen_at)
    return robot


def apply_status(robot: Robot, status: RobotStatus) -> bool:
    """Apply a status unless a newer one is already applied; True if it changed the robot."""
    if status.seq <= robot.status_seq:
        return False
    robot.status_seq = status.seq
    robot.x_m, robot.y_m, robot.yaw_rad = status.pose.x_m, status.pose.y_m, status.pose.yaw_rad
    robot.battery_pct = status.battery_pct
    robot.mode = status.mode
    robot.last_error = status.last_error
    robot.pose_uncertainty_m = status.pose_uncertainty_m
    return True


def order(
    session: Session,
    incident_id: str,
    robot_id: str | None,
    *,
    change: OrderChange,
    actor: str,
    reason: str | None,
) -> list[Robot]:
    """Change the standing order of one robot, or of every robot the hub knows (``robot_id`` None: a
    hazard, stop the fleet; the end of the search, call it back). The rows are locked so two hubs
    ordering at once still give each change its own revision; an unknown robot gives an empty list."""
    query = select(Robot).where(Robot.incident_id == incident_id)
    if robot_id is not None:
        query = query.where(Robot.robot_id == robot_id)
    robots = list(session.scalars(query.order_by(Robot.robot_id).with_for_update()))
    for robot in robots:
        robot.hold, robot.return_to_start = change.applied(robot.hold, robot.return_to_start)
        robot.order_by = actor
        robot.order_reason = (reason or "").strip() or None
        robot.order_at = utc_now()
        robot.order_revision += 1
    return robots


def standing_order(robot: Robot) -> RobotOrder:
    return RobotOrder(
        incident_id=robot.incident_id,
        robot_id=robot.robot_id,
        hold=robot.hold,
        return_to_start=robot.return_to_start,
        revision=robot.order_revision,
        ordered_by=robot.order_by,
        reason=robot.order_reason,
        ordered_at=robot.order_at or utc_now(),
    )


def ordered_robots(session: Session, incident_id: str, robot_ids: set[str]) -> list[RobotOrder]:
    """The standing orders of those robots that were ever given one (to send again)."""
    query = select(Robot).where(
        Robot.incident_id == incident_id, Robot.robot_id.in_(robot_ids), Robot.order_revision > 0
    )
    return [standing_order(r) for r in session.scalars(query)]


def read(robot: Robot) -> RobotRead:
    age = (utc_now() - robot.last_seen_at).total_seconds()
    return RobotRead.model_validate(robot).model_copy(update={"status_age_s": round(age, 1)})


def list_robots(session: Session, incident_id: str) -> list[Robot]:
    query = select(Robot).where(Robot.incident_id == incident_id).order_by(Robot.robot_id)
    return list(session.scalars(query))


def track(
    session: Session, incident_id: str, robot_id: str, since: datetime | None, limit: int
) -> list[TrackPoint]:
    where = [TrackPoint.incident_id == incident_id, TrackPoint.robot_id == robot_id]
    if since is not None:
        where.append(TrackPoint.t > since)
    return list(session.scalars(select(TrackPoint).where(*where).order_by(TrackPoint.t).limit(limit)))
