"""REST: victims, most urgent first."""

from typing import Annotated

from fastapi import APIRouter, HTTPException, Query

from artemis_hub.deps import SessionDep, SettingsDep
from artemis_hub.victim.models import VictimRead
from artemis_hub.victim.service import get_victim, list_victims

router = APIRouter(prefix="/victims", tags=["victims"])


@router.get("", response_model=list[VictimRead])
def read_victims(
    session: SessionDep,
    settings: SettingsDep,
    limit: Annotated[int, Query(ge=1, le=500)] = 100,
    offset: Annotated[int, Query(ge=0)] = 0,
) -> list[VictimRead]:
    victims = list_victims(session, settings.incident_id, limit, offset)
    return [VictimRead.model_validate(v) for v in victims]


@router.get("/{victim_id}", response_model=VictimRead)
def read_victim(victim_id: int, session: SessionDep) -> VictimRead:
    victim = get_victim(session, victim_id)
    if victim is None:
        raise HTTPException(status_code=404, detail=f"no victim {victim_id}")
    return VictimRead.model_validate(victim)
