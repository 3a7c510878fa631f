"""REST: incidents, their site map, the responders' route and the FHIR bundle for EMS."""

from typing import Annotated

from fastapi import APIRouter, HTTPException, Query
from sqlalchemy import select
from sqlalchemy.orm import Session

from artemis_hub.database.core import transaction
from artemis_hub.deps import Admin, FactoryDep, Reader, SessionDep, SettingsDep
from artemis_hub.event.models import EventKind
from artemis_hub.event.service import emit
from artemis_hub.fhir.service import bundle, victim_resources
from artemis_hub.incident.models import CasualtyCount, Incident, IncidentRead, SiteMap
from artemis_hub.incident.service import casualty_count, set_site
from artemis_hub.route.models import RouteRead, plan_for
from artemis_hub.victim.duplicates import possible_pairs
from artemis_hub.victim.models import RESPONDER_STATES, DuplicatePair, VictimState
from artemis_hub.victim.service import detail, list_victims
from artemis_shared.timeutil import utc_now

router = APIRouter(prefix="/incidents", tags=["incidents"])
current_router = APIRouter(tags=["incidents"])


def _incident(session: Session, incident_id: str) -> Incident:
    incident = session.get(Incident, incident_id)
    if incident is None:
        raise HTTPException(404, f"no incident {incident_id!r}")
    return incident


@current_router.get("/incident", response_model=IncidentRead)
def read_current_incident(session: SessionDep, settings: SettingsDep, _who: Reader) -> IncidentRead:
    """The incident this hub serves."""
    return IncidentRead.model_validate(_incident(session, settings.incident_id))


@router.get("", response_model=list[IncidentRead])
def read_incidents(session: SessionDep, _who: Reader) -> list[IncidentRead]:
    return [
        IncidentRead.model_validate(i)
        for i in session.scalars(select(Incident).order_by(Incident.created_at))
    ]


@router.get("/{incident_id}", response_model=IncidentRead)
def read_incident(incident_id: str, session: SessionDep, _who: Reader) -> IncidentRead:
    return IncidentRead.model_validate(_incident(session, incident_id))


@router.put("/{incident_id}/site", response_model=IncidentRead)
def put_site(incident_id: str, site: SiteMap, factory: FactoryDep, _who: Admin) -> IncidentRead:
    with transaction(factory) as session:
        incident = _incident(session, incident_id)
        set_site(session, incident, site)
        emit(session, incident.id, EventKind.SITE, site.model_dump(mode="json"))
        return IncidentRead.model_validate(incident)


def _parse_point(text: str) -> tuple[float, float]:
    try:
        x, y = (float(part) for part in text.split(","))
    except ValueError:
        raise HTTPException(422, "from must be 'x,y' in site metres, e.g. from=3.5,-2") from None
    if not all(abs(v) <= 100_000 for v in (x, y)):
        raise HTTPException(422, "from is outside the site frame (|x|, |y| <= 100000 m)")
    return x, y


@router.get("/{incident_id}/route", response_model=RouteRead)
def read_route(
    incident_id: str,
    session: SessionDep,
    _who: Reader,
    start: Annotated[str, Query(alias="from", description="responder position 'x,y' in site metres")],
) -> RouteRead:
    """Most urgent first, then the shortest walk; round the site's known rubble where it is set."""
    incident = _incident(session, incident_id)
    victims, _total = list_victims(session, incident_id, states=None, limit=10_000, offset=0)
    waiting = [v for v in victims if v.state not in RESPONDER_STATES and v.x_m is not None]
    site = SiteMap.model_validate(incident.site) if incident.site is not None else None
    return plan_for(_parse_point(start), waiting, site)


@router.get("/{incident_id}/casualties", response_model=CasualtyCount)
def read_casualties(
    incident_id: str, session: SessionDep, settings: SettingsDep, _who: Reader
) -> CasualtyCount:
    """How many people by START colour and state, and how few there may be if the reports offered
    as possible duplicates are one person each: what EMS asks first."""
    _incident(session, incident_id)
    return casualty_count(session, incident_id, hint_radius_m=settings.duplicate_hint_radius_m)


@router.get("/{incident_id}/possible-duplicates", response_model=list[DuplicatePair])
def read_possible_duplicates(
    incident_id: str, session: SessionDep, settings: SettingsDep, _who: Reader
) -> list[DuplicatePair]:
    """Pairs of live victims that may be one person reported twice, nearest first: each one's
    detail says the same (possible_duplicates); a responder merges them or keeps them apart."""
    _incident(session, incident_id)
    return possible_pairs(session, incident_id, floor_m=settings.duplicate_hint_radius_m)


@router.get("/{incident_id}/fhir")
def read_incident_fhir(incident_id: str, session: SessionDep, _who: Reader) -> dict[str, object]:
    _incident(session, incident_id)
    victims, _total = list_victims(session, incident_id, states=None, limit=10_000, offset=0)
    people = [v for v in victims if v.state != VictimState.NOT_FOUND]  # no patient where no one was
    resources = [r for v in people for r in victim_resources(detail(session, v))]
    return bundle(resources, f"incident-{incident_id}", utc_now().isoformat(), incident_id)
