"""A robot whose camera stops, or whose controller falls silent, stands still, says so, waits, and
goes on where it was; a camera lost or a controller silent during an interview is reported then.

No simulator: a scripted body whose camera gives frames, then none for a while (its clock runs on,
as a Go1's monotonic clock does), then frames again, whose controller can fall silent likewise, and a
detector that sees a person on demand.
"""

import itertools
import threading
import time
from dataclasses import dataclass, field

import numpy as np
import pytest
from helpers.processes import wait_until

from artemis_robot.backend.base import (
    AudioClip,
    CameraFrame,
    CameraLostError,
    ControllerSilentError,
    ImuReading,
    RangeReading,
    RobotBackend,
    VelocityCommand,
)
from artemis_robot.control.approach import STOP, Phase
from artemis_robot.interview.dialogue import Interview, InterviewOutcome
from artemis_robot.interview.runner import Pacing, run_interview
from artemis_robot.interview.script import RAISE_ARM
from artemis_robot.localisation.dead_reckoning import Pose
from artemis_robot.mission.agent import AgentConfig, SearchMission
from artemis_robot.mission.clock import MissionClock
from artemis_robot.mission.encounter import ArrivalHandler, Encounter, NextSeq, Publish
from artemis_robot.mission.location_report import LocationOnlyHandler
from artemis_robot.perception.detector import Sighting
from artemis_robot.search.coverage import CoverageMap
from artemis_robot.search.planners import FarthestPointPlanner
from artemis_robot.speech.recognition import Recognition
from artemis_shared.messages import Landmark, RobotMode, RobotStatus

PERIOD_S = 0.1  # the scripted camera's frame period
TIMEOUT_S = 1.0  # how long a lost read takes on the body's clock (the camera's timeout)
CONFIG = AgentConfig(calibrate_s=0.3, camera_retry_s=0.01)
LANDMARKS = [Landmark(x=0.5, y=0.5, z=0.0, visibility=0.9)] * 33
FRAME, LOST, SILENT = "frame", "lost", "silent"  # SILENT: a frame, but no range or IMU after it


@dataclass
class BlinkingBody:
    """Camera reads follow ``script`` (then frames, or lost reads when ``lost_after_script``); the
    body moves at the last command, which its leg odometry reports; the ranger echoes ``echo_m``."""

    script: list[str] = field(default_factory=list)
    lost_after_script: bool = False
    robot_id: str = "r1"
    t: float = 0.0
    echo_m: float | None = None
    events: list[tuple[str, object]] = field(default_factory=list)
    controller_quiet: bool = False  # ``controller_silence`` says so (the interview's reads)
    _cmd: VelocityCommand = STOP
    _silent: bool = False

    def camera(self) -> CameraFrame:
        read = self.script.pop(0) if self.script else (LOST if self.lost_after_script else FRAME)
        if read == LOST:
            self.t += TIMEOUT_S
            self.events.append((LOST, self.t))
            raise CameraLostError("test camera gave no frame")
        self.t += PERIOD_S
        self._silent = read == SILENT
        self.events.append((read, self.t))
        return CameraFrame(self.t, np.zeros((48, 64, 3), dtype=np.uint8), 1.0)

    def _controller(self) -> None:
        if self._silent:
            self.t += TIMEOUT_S
            raise ControllerSilentError("no state for 1.0 s")

    def range(self) -> RangeReading:
        self._controller()
        return RangeReading(self.t, self.echo_m, 4.0)

    def imu(self) -> ImuReading:
        self._controller()
        return ImuReading(self.t, (0.0, 0.0, 0.0), (0.0, 0.0, 9.81), (self._cmd.vx_m_s, self._cmd.vy_m_s))

    def controller_silence(self) -> ControllerSilentError | None:
        return ControllerSilentError("no state for 1.0 s") if self.controller_quiet else None

    def command(self, cmd: VelocityCommand) -> None:
        self._cmd = cmd
        self.events.append(("cmd", cmd))

    def speak(self, text: str) -> float:
        return 0.0

    def listen(self, seconds: float) -> AudioClip:
        return AudioClip(16_000, np.zeros(16, dtype=np.int16))

    def close(self) -> None:
        pass


class PersonAhead:
    """A detector that sees a person straight ahead, ``range_m`` off, while ``sees`` is set."""

    def __init__(self, range_m: float = 3.0) -> None:
        self.sees, self.range_m = False, range_m

    def next_search_region(self) -> str:
        return "full"

    def detect(self, rgb: object, horizontal_fov_rad: float, region: str) -> Sighting | None:
        if not self.sees:
            return None
        return Sighting(0.0, self.range_m, 0.9, LANDMARKS, (0, 0, 10, 20), region)


def mission(
    body: BlinkingBody,
    detector: PersonAhead,
    events: list[tuple[str, object]],
    handler: ArrivalHandler | None = None,
) -> SearchMission:
    seq = itertools.count()
    return SearchMission(
        body,
        FarthestPointPlanner(),
        detector,  # type: ignore[arg-type]
        handler or LocationOnlyHandler("demo", "r1"),
        CoverageMap(10.0, 10.0),
        ("demo", "r1"),
        lambda message: events.append(("published", message)),
        lambda: next(seq),
        start=Pose(1.0, 1.0, 0.0),
        config=CONFIG,
    )


def statuses(events: list[tuple[str, object]]) -> list[RobotStatus]:
    return [m for kind, m in events if kind == "published" and isinstance(m, RobotStatus)]


def faults(events: list[tuple[str, object]]) -> list[RobotStatus]:
    return [s for s in statuses(events) if s.mode is RobotMode.FAULT]


def approaching(handler: ArrivalHandler | None = None) -> tuple[BlinkingBody, PersonAhead, SearchMission]:
    """A mission calibrated and driving toward a person it sees."""
    body, detector = BlinkingBody(), PersonAhead()
    agent = mission(body, detector, body.events, handler)
    agent.calibrate()
    detector.sees = True
    for _ in range(3):
        agent.tick()
    assert agent.state.phase is Phase.APPROACH and body.events[-1][1].vx_m_s > 0  # type: ignore[union-attr]
    return body, detector, agent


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
        def recognise(self, _clip: AudioClip) -> Recognition:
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
    def recognise(self, _clip: AudioClip) -> Recognition:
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
