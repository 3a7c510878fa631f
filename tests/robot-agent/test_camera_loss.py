"""A robot whose camera stops, or whose controller falls silent, stands still, says so, waits, and
goes on where it was; a camera lost or a controller silent during an interview is reported then.

No simulator: a scripted body (helpers/scripted_body.py) whose camera gives frames, then none for a
while (its clock runs on, as a Go1's monotonic clock does), then frames again, whose controller can
fall silent likewise, and a detector that sees a person on demand.
"""

import threading
import time
from dataclasses import dataclass, field

import pytest
from helpers.processes import wait_until
from helpers.scripted_body import (
    CONFIG,
    FRAME,
    LOST,
    PERIOD_S,
    SILENT,
    TIMEOUT_S,
    BlinkingBody,
    PersonAhead,
    approaching,
    faults,
    mission,
    statuses,
)

from artemis_robot.backend.base import AudioClip, RobotBackend, VelocityCommand
from artemis_robot.control.approach import STOP, Phase
from artemis_robot.interview.dialogue import Interview, InterviewOutcome
from artemis_robot.interview.runner import Pacing, run_interview
from artemis_robot.interview.script import RAISE_ARM
from artemis_robot.mission.clock import MissionClock
from artemis_robot.mission.encounter import Encounter, NextSeq, Publish
from artemis_robot.speech.recognition import Recognition
from artemis_shared.messages import RobotMode, RobotStatus


def test_frames_stopping_stop_the_robot_at_once_and_report_the_camera_lost() -> None:
    body, _detector, agent = approaching()
    body.script = [LOST, LOST, LOST, FRAME]
    del body.events[:]
    agent.tick()
    first_lost = next(i for i, (kind, _) in enumerate(body.events) if kind == LOST)
    commands = [c for kind, c in body.events[first_lost:] if kind == "cmd"]
    assert commands[0] == STOP  # the first thing done after the camera failed
    assert commands.count(STOP) >= 3  # and again on each failed read
    during = statuses(body.events[: [k for k, _ in body.events].index(FRAME, first_lost)])
    assert len(during) == 3  # a heartbeat per failed read
    assert all(s.mode is RobotMode.FAULT for s in during)
    assert all(s.last_error and "camera lost" in s.last_error for s in during)


def test_frames_returning_resume_the_approach_where_it_was() -> None:
    body, detector, agent = approaching()
    detector.sees = False  # the outage outlasts every approach timer on the body's clock
    body.script = [LOST] * 100  # 100 s without a frame: > lost_after_s and give_up_after_s
    t_before = agent.t
    agent.tick()
    assert body.t - t_before > CONFIG.approach.give_up_after_s
    assert agent.state.phase is Phase.APPROACH  # not dropped: the outage is not mission time
    assert agent.t == pytest.approx(t_before + TIMEOUT_S)  # only the stretch driven blind counts
    last_command = [c for kind, c in body.events if kind == "cmd"][-1]
    assert isinstance(last_command, VelocityCommand) and last_command.vx_m_s > 0  # driving on
    detector.sees = True
    for _ in range(int(CONFIG.report_period_s / PERIOD_S) + 1):
        agent.tick()
    latest = statuses(body.events)[-1]
    assert latest.mode is RobotMode.APPROACHING and latest.last_error is None


def test_the_stretch_driven_blind_until_the_timeout_is_dead_reckoned_and_the_wait_is_not() -> None:
    body, _detector, agent = approaching()
    speed, x_before = body._cmd.vx_m_s, agent.reckoner.pose.x_m
    body.script = [LOST] * 5
    agent.tick()  # first read after the outage
    assert agent.reckoner.pose.x_m - x_before == pytest.approx(speed * TIMEOUT_S, abs=speed * PERIOD_S)


@pytest.mark.timeout(30)
def test_a_stop_asked_while_waiting_for_the_camera_ends_the_mission_cleanly() -> None:
    body = BlinkingBody(lost_after_script=True)
    body.script = [FRAME] * 10  # calibrates, searches a little, then never another frame
    events = body.events
    agent = mission(body, PersonAhead(), events)
    stop, failures = threading.Event(), []

    def run() -> None:
        try:
            agent.run(stop)
        except BaseException as exc:
            failures.append(exc)

    runner = threading.Thread(target=run, daemon=True)
    runner.start()
    try:
        wait_until(lambda: len(faults(list(events))) >= 3, 10, "camera-lost heartbeats")
    finally:
        stop.set()
        runner.join(timeout=10)
    assert not runner.is_alive() and failures == []
    assert [c for kind, c in events if kind == "cmd"][-1] == STOP


def test_mission_time_skips_an_outage_and_never_goes_back() -> None:
    clock = MissionClock()
    assert [clock.time_of(t) for t in (10.0, 10.1)] == [10.0, 10.1]
    assert clock.time_of(9.0) == 10.1  # a stale reading
    assert clock.time_of(70.0, after_outage=True) == 10.1
    assert clock.time_of(70.1) == pytest.approx(10.2)
    assert clock.time_of(0.5, after_outage=True) == pytest.approx(10.2)  # the body's clock restarted


def test_a_camera_lost_during_the_command_leaves_it_unjudged_and_the_interview_goes_on() -> None:
    class Deaf:
        def recognise(self, _clip: AudioClip, context: str | None = None) -> Recognition:
            return Recognition("okay", 0.9, "test")

    body = BlinkingBody(lost_after_script=True)
    outcome = run_interview(
        body,
        Deaf(),  # type: ignore[arg-type]
        Interview((RAISE_ARM,)),
        pose_probe=lambda _frame: [],
        pacing=Pacing(clock=lambda: 0.0, sleep=lambda _s: None),
    )
    assert outcome.command_obeyed is None and outcome.exchanges


class Deaf:
    def recognise(self, _clip: AudioClip, context: str | None = None) -> Recognition:
        return Recognition("okay", 0.9, "test")


def interviewed(body: BlinkingBody, backend: RobotBackend) -> InterviewOutcome:
    """The interview's arm-raise question through ``backend``, as the real handler asks it."""
    return run_interview(
        backend,
        Deaf(),  # type: ignore[arg-type]
        Interview((RAISE_ARM,)),
        pose_probe=lambda _frame: [],
        pacing=Pacing(clock=lambda: 0.0, sleep=lambda _s: None),
    )


@dataclass
class ArmCheck:
    """An arrival handler that asks to raise an arm while the camera gives no frame for the first
    look and one for the second, noting what the mission had published when the interview ended."""

    body: BlinkingBody
    outcome: InterviewOutcome | None = None
    published_by_then: list[RobotStatus] = field(default_factory=list)

    def handle(
        self, backend: RobotBackend, encounter: Encounter, publish: Publish, next_seq: NextSeq
    ) -> None:
        self.body.script = [LOST, FRAME]
        self.outcome = interviewed(self.body, backend)
        self.published_by_then = statuses(self.body.events)


def test_a_silent_controller_stands_the_robot_reports_it_and_the_gap_is_not_dead_reckoned() -> None:
    body, _detector, agent = approaching()
    x_before, t_before = agent.reckoner.pose.x_m, agent.t
    body.script = [SILENT] * 100  # 100 reads without state, the body's clock running on
    del body.events[:]
    agent.tick()
    during = faults(body.events)
    assert len(during) == 100
    assert all(s.last_error == "robot controller silent: no state for 1.0 s" for s in during)
    assert next(c for kind, c in body.events if kind == "cmd") == STOP  # at once
    assert agent.state.phase is Phase.APPROACH  # its timers were paused, not expired
    assert agent.t == pytest.approx(t_before)  # the first frame after the gap takes the last one's time
    assert agent.reckoner.pose.x_m == pytest.approx(x_before)  # nothing integrated across it
    assert statuses(body.events)[-1].mode is RobotMode.APPROACHING  # told at once that it goes on
    agent.tick()
    assert body._cmd.vx_m_s > 0  # and it drives on


def test_a_camera_lost_mid_interview_is_reported_then_and_the_interview_goes_on() -> None:
    handler = ArmCheck(BlinkingBody())
    body, detector, agent = approaching(handler)
    handler.body = body
    detector.range_m, body.echo_m = 1.5, 0.8  # the person close ahead: arrive now
    agent.tick()
    assert handler.outcome is not None and handler.outcome.command_obeyed is None  # unjudged, not ended
    during = [s for s in handler.published_by_then if s.mode is RobotMode.FAULT]
    assert len(during) == 1 and during[0].last_error == "camera lost: test camera gave no frame"
    after = handler.published_by_then[-1]  # the second look got a frame
    assert after.mode is RobotMode.INTERVIEWING and after.last_error is None


@dataclass
class QuietController:
    """An arrival handler whose interview speaks while the controller is silent, then listens after
    it is heard again, noting what the mission had published by each step."""

    body: BlinkingBody
    published: dict[str, list[RobotStatus]] = field(default_factory=dict)

    def handle(
        self, backend: RobotBackend, encounter: Encounter, publish: Publish, next_seq: NextSeq
    ) -> None:
        self.body.controller_quiet = True
        backend.speak("Can you hear me?")
        self.published["silent"] = statuses(self.body.events)
        self.body.controller_quiet = False
        time.sleep(2 * CONFIG.camera_retry_s)  # the watch asks the controller at most that often
        backend.listen(1.0)
        self.published["heard"] = statuses(self.body.events)


def test_a_controller_silent_mid_interview_is_reported_then_and_so_is_its_return() -> None:
    handler = QuietController(BlinkingBody())
    body, detector, agent = approaching(handler)
    handler.body = body
    detector.range_m, body.echo_m = 1.5, 0.8  # the person close ahead: arrive now
    agent.tick()
    silent = handler.published["silent"][-1]
    assert (
        silent.mode is RobotMode.FAULT and silent.last_error == "robot controller silent: no state for 1.0 s"
    )
    assert body._cmd == STOP
    heard = handler.published["heard"][-1]
    assert heard.mode is RobotMode.INTERVIEWING and heard.last_error is None
