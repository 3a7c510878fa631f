"""The incident this hub serves: created on first start, its site map set by an admin."""

from collections import Counter

from sqlalchemy import select
from sqlalchemy.orm import Session

from artemis_hub.incident.models import CasualtyCount, Incident, SiteMap
from artemis_hub.victim.duplicates import possible_pairs, reports_too_many_at_most
from artemis_hub.victim.models import Victim, VictimState
from artemis_shared.timeutil import utc_now
from artemis_shared.triage import MciCategory


def ensure_incident(session: Session, incident_id: str, name: str) -> Incident:
    incident = session.get(Incident, incident_id)
    if incident is None:
        incident = Incident(id=incident_id, name=name, created_at=utc_now(), site=None)
        session.add(incident)
    return incident


def set_site(session: Session, incident: Incident, site: SiteMap) -> None:
    incident.site = site.model_dump(mode="json")


def casualty_count(session: Session, incident_id: str, hint_radius_m: float) -> CasualtyCount:
    states = session.execute(
        select(Victim.state, Victim.mci_category, Victim.acuity).where(
            Victim.incident_id == incident_id, Victim.merged_into_id.is_(None)
        )
    ).all()
    by_state = Counter(VictimState(state) for state, _category, _acuity in states)
    tags = Counter(_tag(VictimState(s), c, a) for s, c, a in states if s != VictimState.NOT_FOUND)
    pairs = [p.victim_ids for p in possible_pairs(session, incident_id, floor_m=hint_radius_m)]
    people = sum(tags.values())
    return CasualtyCount(
        incident_id=incident_id,
        as_of=utc_now(),
        people=people,
        immediate=tags[MciCategory.IMMEDIATE],
        delayed=tags[MciCategory.DELAYED],
        minor=tags[MciCategory.MINOR],
        expectant_or_dead=tags[MciCategory.EXPECTANT],
        not_triaged=tags[None],
        by_state={state.value: by_state[state] for state in VictimState},
        possible_duplicate_pairs=len(pairs),
        people_at_fewest=people - reports_too_many_at_most(pairs),
    )


def _tag(state: VictimState, category: str | None, acuity: int | None) -> MciCategory | None:
    """The START colour the board shows: black for the dead, none until there is an acuity."""
    if state == VictimState.DECEASED:
        return MciCategory.EXPECTANT
    return MciCategory(category) if category and acuity is not None else None
