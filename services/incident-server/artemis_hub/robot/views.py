"""REST: the fleet as last heard, and each robot's track (the path responders may follow)."""

from datetime import datetime
from typing import Annotated

from fastapi import APIRouter, HTTPException, Query

from artemis_hub.deps import Reader, SessionDep, SettingsDep
from artemis_hub.robot.models import RobotRead, TrackPointRead
from artemis_hub.robot.service import find, list_robots, read, track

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
