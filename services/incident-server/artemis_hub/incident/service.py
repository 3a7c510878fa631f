"""The incident this hub serves: created on first start, its site map set by an admin."""

from sqlalchemy.orm import Session

from artemis_hub.incident.models import Incident, SiteMap
from artemis_shared.timeutil import utc_now


def ensure_incident(session: Session, incident_id: str, name: str) -> Incident:
    incident = session.get(Incident, incident_id)
    if incident is None:
        incident = Incident(id=incident_id, name=name, created_at=utc_now(), site=None)
        session.add(incident)
    return incident


def set_site(session: Session, incident: Incident, site: SiteMap) -> None:
    incident.site = site.model_dump(mode="json")
