"""The hand-over between finding a person (search + Algorithm 1) and assessing them (interview, vitals).

The search-and-approach loop builds an ``Encounter`` when the robot has arrived beside a person and
gives it to an ``ArrivalHandler``, which assesses the person and publishes the ``VictimReport``.
"""

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Protocol

from artemis_robot.backend.base import RobotBackend
from artemis_shared.messages import Landmark, PersonDetection, Pose2D, RobotMessage, SitePoint

Publish = Callable[[RobotMessage], None]
NextSeq = Callable[[], int]


def encounter_id_for(robot_id: str, seq: int) -> str:
    """A person's id: the seq of their detection, which the outbox keeps across restarts. Its
    length bounds the robot id (config.ROBOT_ID_MAX_CHARS)."""
    return f"{robot_id}-p{seq}"


@dataclass(frozen=True)
class Encounter:
    encounter_id: str
    detection: PersonDetection  # the detection already published for this person
    robot_pose: Pose2D  # where the robot stands on arrival
    victim_position: SitePoint  # estimated from the robot pose and the range at arrival
    location_uncertainty_m: float | None
    landmarks_at_arrival: list[Landmark] | None = None  # to judge later movement (e.g. "raise your arm")
    notes: list[str] = field(default_factory=list)


class ArrivalHandler(Protocol):
    def handle(
        self, backend: RobotBackend, encounter: Encounter, publish: Publish, next_seq: NextSeq
    ) -> None:
        """Assess the person beside the robot and publish what was learned (ending with a VictimReport)."""
        ...
