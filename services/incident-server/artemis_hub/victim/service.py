"""Victims from robot observations, and the triage state each one is in."""

from datetime import datetime

from sqlalchemy import nulls_last, select
from sqlalchemy.orm import Session, selectinload

from artemis_hub.victim.models import Observation, Victim, VictimState
from artemis_shared.messages import PersonDetection, SitePoint, VictimReport


def victim_for_encounter(
    session: Session, incident_id: str, robot_id: str, encounter_id: str, seen_at: datetime
) -> Victim:
    observation = session.scalar(
        select(Observation).where(
            Observation.incident_id == incident_id,
            Observation.robot_id == robot_id,
            Observation.encounter_id == encounter_id,
        )
    )
    if observation is not None:
        return observation.victim
    victim = Victim(
        incident_id=incident_id,
        state=VictimState.UNASSESSED,
        found_at=seen_at,
        updated_at=seen_at,
        report_version=0,
        needs_triage=False,
    )
    session.add(victim)
    session.flush()
    session.add(
        Observation(
            incident_id=incident_id,
            robot_id=robot_id,
            encounter_id=encounter_id,
            victim_id=victim.id,
            first_seen_at=seen_at,
        )
    )
    return victim


def _place(victim: Victim, point: SitePoint | None, at: datetime) -> None:
    if point is not None:
        victim.x_m, victim.y_m = point.x_m, point.y_m
    victim.updated_at = max(victim.updated_at, at)


def apply_detection(session: Session, detection: PersonDetection) -> Victim:
    victim = victim_for_encounter(
        session, detection.incident_id, detection.robot_id, detection.encounter_id, detection.created_at
    )
    if victim.report is None:  # a report's location is better than a first sighting's
        _place(victim, detection.position, detection.created_at)
    return victim


def apply_report(session: Session, report: VictimReport) -> Victim:
    victim = victim_for_encounter(
        session, report.incident_id, report.robot_id, report.encounter_id, report.created_at
    )
    victim.report = report.model_dump(mode="json")
    _place(victim, report.location, report.created_at)
    victim.needs_triage = True
    victim.report_version += 1
    return victim


def list_victims(session: Session, incident_id: str, limit: int, offset: int) -> list[Victim]:
    query = (
        select(Victim)
        .where(Victim.incident_id == incident_id)
        .options(selectinload(Victim.observations))
        .order_by(nulls_last(Victim.acuity.asc()), Victim.found_at, Victim.id)
        .limit(limit)
        .offset(offset)
    )
    return list(session.scalars(query))


def get_victim(session: Session, victim_id: int) -> Victim | None:
    return session.get(Victim, victim_id, options=[selectinload(Victim.observations)])


def victims_needing_triage(session: Session, incident_id: str, limit: int = 50) -> list[Victim]:
    query = select(Victim).where(Victim.incident_id == incident_id, Victim.needs_triage).limit(limit)
    return list(session.scalars(query))
