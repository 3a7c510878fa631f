"""REST: the fleet as last heard, and each robot's track (the path responders may follow)."""

from typing import Annotated

from fastapi import APIRouter, Body, Depends, HTTPException, Query

from artemis_hub.database.core import transaction
from artemis_hub.deps import Actor, FactoryDep, OrdersDep, Reader, SessionDep, SettingsDep
from artemis_hub.event.models import EventKind
from artemis_hub.event.service import emit, lock_event_order
from artemis_hub.robot.models import OrderChange, OrderRequest, RobotRead, TrackPointRead
from artemis_hub.robot.service import find, list_robots, order, read, standing_order, track
from artemis_shared.timeutil import UtcDatetime

router = APIRouter(prefix="/robots", tags=["robots"])
OrderBody = Annotated[OrderRequest | None, Body()]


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
    # aware, as every stored time is: a naive one names no instant (and the database refuses it)
    since: Annotated[UtcDatetime | None, Query(description="only points after this time")] = None,
    limit: Annotated[int, Query(ge=1, le=20_000)] = 5000,
) -> list[TrackPointRead]:
    if find(session, settings.incident_id, robot_id) is None:
        raise HTTPException(404, f"no robot {robot_id!r}")
    return [
        TrackPointRead.model_validate(p) for p in track(session, settings.incident_id, robot_id, since, limit)
    ]


class Orderer:
    """Gives the command post's orders: stored and audited in one transaction, then sent."""

    def __init__(self, factory: FactoryDep, settings: SettingsDep, orders: OrdersDep, who: Actor) -> None:
        self.factory, self.settings, self.orders, self.actor = factory, settings, orders, who.name

    def give(self, robot_id: str | None, change: OrderChange, body: OrderRequest | None) -> list[RobotRead]:
        """Order one robot, or every robot the hub knows (None); the robots as ordered."""
        reason = body.reason if body is not None else None
        with transaction(self.factory) as session:
            lock_event_order(session)
            incident = self.settings.incident_id
            robots = order(session, incident, robot_id, change=change, actor=self.actor, reason=reason)
            views = [read(r) for r in robots]
            for view in views:
                emit(session, incident, EventKind.ROBOT, view.model_dump(mode="json"))
            sent = [standing_order(r) for r in robots]
        for standing in sent:  # after the commit: what a robot hears is what is stored
            self.orders.send(standing)
        return views

    def give_one(self, robot_id: str, change: OrderChange, body: OrderRequest | None) -> RobotRead:
        views = self.give(robot_id, change, body)
        if not views:
            raise HTTPException(404, f"no robot {robot_id!r}")
        return views[0]


OrdererDep = Annotated[Orderer, Depends()]


@router.post("/hold", response_model=list[RobotRead])
def hold_fleet(orderer: OrdererDep, body: OrderBody = None) -> list[RobotRead]:
    """Hold every robot the hub knows (a hazard: stop the fleet). Over the radio: not an emergency stop."""
    return orderer.give(None, OrderChange.HOLD, body)


@router.post("/release", response_model=list[RobotRead])
def release_fleet(orderer: OrdererDep) -> list[RobotRead]:
    """End every robot's hold: each goes on with its search, or on its way back if it was ordered back."""
    return orderer.give(None, OrderChange.RELEASE, None)


@router.post("/return", response_model=list[RobotRead])
def return_fleet(orderer: OrdererDep, body: OrderBody = None) -> list[RobotRead]:
    """Call every robot back to where it started (the search is over, or the site must be cleared)."""
    return orderer.give(None, OrderChange.RETURN, body)


@router.post("/{robot_id}/hold", response_model=RobotRead)
def hold_robot(robot_id: str, orderer: OrdererDep, body: OrderBody = None) -> RobotRead:
    """Order the robot to stand still where it is until released (its status then says "held").
    Over the radio: not an emergency stop."""
    return orderer.give_one(robot_id, OrderChange.HOLD, body)


@router.post("/{robot_id}/release", response_model=RobotRead)
def release_robot(robot_id: str, orderer: OrdererDep) -> RobotRead:
    """End the robot's hold: it goes on with its search, or on its way back if it was ordered back."""
    return orderer.give_one(robot_id, OrderChange.RELEASE, None)


@router.post("/{robot_id}/return", response_model=RobotRead)
def return_robot(robot_id: str, orderer: OrdererDep, body: OrderBody = None) -> RobotRead:
    """Order the robot back to where it started, to stand by there ("returning", then "returned");
    this ends a hold. It goes back on its own, too, when its battery runs low or its search is done."""
    return orderer.give_one(robot_id, OrderChange.RETURN, body)


@router.post("/{robot_id}/search", response_model=RobotRead)
def search_robot(robot_id: str, orderer: OrdererDep, body: OrderBody = None) -> RobotRead:
    """Take back an order to return (and any hold): the robot searches again."""
    return orderer.give_one(robot_id, OrderChange.SEARCH, body)
