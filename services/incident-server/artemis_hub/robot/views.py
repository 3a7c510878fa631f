"""REST: the fleet as last heard."""

from fastapi import APIRouter

from artemis_hub.deps import SessionDep, SettingsDep
from artemis_hub.robot.models import RobotRead
from artemis_hub.robot.service import list_robots

router = APIRouter(prefix="/robots", tags=["robots"])


@router.get("", response_model=list[RobotRead])
def read_robots(session: SessionDep, settings: SettingsDep) -> list[RobotRead]:
    return [RobotRead.model_validate(r) for r in list_robots(session, settings.incident_id)]
