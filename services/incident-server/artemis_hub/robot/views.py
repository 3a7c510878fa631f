"""REST: the fleet as last heard, and each robot's track (the path responders may follow)."""

from datetime import datetime
from typing import Annotated

from fastapi import APIRouter, Body, HTTPException, Query

from artemis_hub.database.core import transaction
from artemis_hub.deps import Actor, FactoryDep, OrdersDep, Reader, SessionDep, SettingsDep
from artemis_hub.event.models import EventKind
from artemis_hub.event.service import emit, lock_event_order
from artemis_hub.robot.models import HoldRequest, RobotRead, TrackPointRead
from artemis_hub.robot.service import find, list_robots, order, read, standing_order, track

router = APIRouter(prefix="/robots", tags=["robots"])


@router.get("", response_model=list[RobotRead])
def read_robots(session: SessionDep, settings: SettingsDep, _who: Reader) -> list[RobotRead]:
    return [read(r) for r in list_robots(session, settings.incident_id)]


@router.get("/{robot_id}", response_model=RobotRead)
def read_robot(robot_id: str, session: SessionDep, settings: SettingsDep, _who: Reader) -> RobotRead:
    robot = find(session, settings.incident_id, robot_id)
    if robot is None:
        raise HTTPException(404, f"no robot {robot_id!r}")
    return read(robot)


@router.get("/{robot_id}/track", response_model=list[TrackPointRead])
def read_track(
    robot_id: str,
    session: SessionDep,
    settings: SettingsDep,
    _who: Reader,
    since: Annotated[datetime | None, Query(description="only points after this time")] = None,
    limit: Annotated[int, Query(ge=1, le=20_000)] = 5000,
) -> list[TrackPointRead]:
    if find(session, settings.incident_id, robot_id) is None:
        raise HTTPException(404, f"no robot {robot_id!r}")
    return [
        TrackPointRead.model_validate(p) for p in track(session, settings.incident_id, robot_id, since, limit)
    ]


@router.post("/hold", response_model=list[RobotRead])
def hold_fleet(
    factory: FactoryDep,
    settings: SettingsDep,
    orders: OrdersDep,
    who: Actor,
    body: Annotated[HoldRequest | None, Body()] = None,
) -> list[RobotRead]:
    """Hold every robot the hub knows (a hazard: stop the fleet). Over the radio: not an emergency stop."""
    return _order(factory, settings, orders, None, who.name, hold=True, reason=(body or HoldRequest()).reason)


@router.post("/release", response_model=list[RobotRead])
def release_fleet(
    factory: FactoryDep, settings: SettingsDep, orders: OrdersDep, who: Actor
) -> list[RobotRead]:
    """Release every robot the hub knows."""
    return _order(factory, settings, orders, None, who.name, hold=False, reason=None)


@router.post("/{robot_id}/hold", response_model=RobotRead)
def hold_robot(
    robot_id: str,
    factory: FactoryDep,
    settings: SettingsDep,
    orders: OrdersDep,
    who: Actor,
    body: Annotated[HoldRequest | None, Body()] = None,
) -> RobotRead:
    """Order the robot to stand still where it is until released (its status then says "held").
    Over the radio: not an emergency stop."""
    reason = (body or HoldRequest()).reason
    return _one(robot_id, _order(factory, settings, orders, robot_id, who.name, hold=True, reason=reason))


@router.post("/{robot_id}/release", response_model=RobotRead)
def release_robot(
    robot_id: str, factory: FactoryDep, settings: SettingsDep, orders: OrdersDep, who: Actor
) -> RobotRead:
    """Let a held robot go on with its mission."""
    return _one(robot_id, _order(factory, settings, orders, robot_id, who.name, hold=False, reason=None))


def _one(robot_id: str, views: list[RobotRead]) -> RobotRead:
    if not views:
        raise HTTPException(404, f"no robot {robot_id!r}")
    return views[0]


def _order(
    factory: FactoryDep,
    settings: SettingsDep,
    orders: OrdersDep,
    robot_id: str | None,
    actor: str,
    *,
    hold: bool,
    reason: str | None,
) -> list[RobotRead]:
    with transaction(factory) as session:
        lock_event_order(session)
        robots = order(session, settings.incident_id, robot_id, hold=hold, actor=actor, reason=reason)
        views = [read(r) for r in robots]
        for view in views:
            emit(session, settings.incident_id, EventKind.ROBOT, view.model_dump(mode="json"))
        sent = [standing_order(r) for r in robots]
    for standing in sent:  # after the commit: what a robot hears is what is stored
        orders.send(standing)
    return views
