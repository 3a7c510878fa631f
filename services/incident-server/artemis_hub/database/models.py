"""Every ORM model, imported so that Base.metadata knows the whole schema (Alembic and tests use it)."""

from artemis_hub.assessment.models import Assessment
from artemis_hub.database.core import Base
from artemis_hub.event.models import AuditEntry, Event
from artemis_hub.incident.models import Incident
from artemis_hub.observation.models import DetectionRecord, Observation, TranscriptRecord, VitalsRecord
from artemis_hub.robot.models import Robot, RobotMessageRecord, TrackPoint
from artemis_hub.victim.models import Merge, StateChangeRecord, Victim

__all__ = [
    "Assessment",
    "AuditEntry",
    "Base",
    "DetectionRecord",
    "Event",
    "Incident",
    "Merge",
    "Observation",
    "Robot",
    "RobotMessageRecord",
    "StateChangeRecord",
    "TrackPoint",
    "TranscriptRecord",
    "Victim",
    "VitalsRecord",
]
