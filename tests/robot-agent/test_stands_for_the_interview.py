"""The robot stands still beside the person from its arrival on: a body keeps its last command
until told otherwise (the Go1's UDP thread re-sends it), so an interview held without a stop would
walk the robot into the person, and turn it, unreckoned, for the whole interview."""

from dataclasses import dataclass, field

from helpers.scripted_body import BlinkingBody, approaching

from artemis_robot.backend.base import RobotBackend, VelocityCommand
from artemis_robot.control.approach import STOP
from artemis_robot.mission.encounter import Encounter, NextSeq, Publish


@dataclass
class BodyAtInterview:
    """An arrival handler noting what the body was last told to do when the interview began."""

    body: BlinkingBody | None = None
    told: list[VelocityCommand] = field(default_factory=list)

    def handle(
        self, backend: RobotBackend, encounter: Encounter, publish: Publish, next_seq: NextSeq
    ) -> None:
        assert self.body is not None
        self.told.append(next(c for kind, c in reversed(self.body.events) if kind == "cmd"))  # type: ignore[misc]


def test_a_person_in_view_on_arrival_is_interviewed_by_a_robot_that_stands() -> None:
    handler = BodyAtInterview()
    body, detector, agent = approaching(handler)
    handler.body = body
    assert body._cmd.vx_m_s > 0  # walking toward the person
    detector.range_m, body.echo_m = 1.5, 0.8  # close ahead, seen just now: no look needed
    agent.tick()
    assert handler.told == [STOP]
