"""The last status a search mission sends says what the robot does from then on: it stands, its
mission over, and no longer "searching" or "approaching" as it was when it ended.

The mission runs on the scripted body of helpers/scripted_body.py.
"""

import threading
from dataclasses import dataclass, field, replace

from helpers.scripted_body import CONFIG, BlinkingBody, PersonAhead, mission, statuses

from artemis_robot.backend.base import VelocityCommand
from artemis_robot.control.approach import STOP, Phase
from artemis_shared.messages import RobotMode


def test_a_mission_out_of_time_mid_search_ends_saying_done_and_why() -> None:
    body = BlinkingBody(turns=True)
    agent = mission(body, PersonAhead(), body.events, config=replace(CONFIG, max_duration_s=5.0))
    agent.run(threading.Event())
    assert not agent.done and agent.state.phase is Phase.SEARCH  # cut short while searching
    last = statuses(body.events)[-1]
    assert last.mode is RobotMode.DONE
    assert (
        last.last_error is not None
        and "5 s limit" in last.last_error
        and "% of the site seen" in last.last_error
    )
    assert body._cmd == STOP


@dataclass
class StoppedMidApproach(BlinkingBody):
    """Asks the mission to stop once it has walked a little toward the person it sees."""

    stop: threading.Event = field(default_factory=threading.Event)

    def command(self, cmd: VelocityCommand) -> None:
        super().command(cmd)
        if cmd.vx_m_s > 0 and self.t > 1.0:
            self.stop.set()


def test_a_mission_stopped_mid_approach_ends_saying_it_stands_idle() -> None:
    body = StoppedMidApproach()
    detector = PersonAhead()
    detector.sees = True  # a person ahead from the start, never reached (no echo)
    agent = mission(body, detector, body.events)
    agent.run(body.stop)
    assert agent.state.phase is Phase.APPROACH  # stopped while walking up to them
    last = statuses(body.events)[-1]
    assert last.mode is RobotMode.IDLE
    assert last.last_error is not None and last.last_error.startswith("mission stopped with")
    assert body._cmd == STOP
