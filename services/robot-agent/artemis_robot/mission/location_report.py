"""An arrival handler with no voice and no sensors (search tests and benchmarks use it).

It reports only what search and approach really measured: where the person is and how they were
detected. No vitals, no answers, no acuity inputs are invented; the report says no interview was held.
"""

from artemis_robot.backend.base import RobotBackend
from artemis_robot.mission.encounter import Encounter, NextSeq, Publish
from artemis_shared.messages import InterviewStatus, VictimReport


class LocationOnlyHandler:
    def __init__(self, incident_id: str, robot_id: str) -> None:
        self._ids = {"incident_id": incident_id, "robot_id": robot_id}

    def handle(
        self, backend: RobotBackend, encounter: Encounter, publish: Publish, next_seq: NextSeq
    ) -> None:
        publish(
            VictimReport(
                **self._ids,
                seq=next_seq(),
                encounter_id=encounter.encounter_id,
                location=encounter.victim_position,
                location_uncertainty_m=encounter.location_uncertainty_m,
                detection=encounter.detection,
                interview=InterviewStatus.NOT_HELD,
            )
        )
