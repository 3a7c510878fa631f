"""An approach that ends at rubble reports no victim; a real unresponsive person is still reported.

No simulator: a scripted body that walks on its commands and echoes at a set distance, a detector
that sees a person straight ahead while told to, the real ``Assessment`` (a silent microphone, so the
interview finds nobody answering: unresponsive) and the simulator's vitals sensor reading a record,
or nobody. Time is the body's frame clock, never the wall clock.
"""

import itertools
import math
import threading
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from datetime import UTC, datetime, timedelta
from pathlib import Path

import numpy as np
import pytest
from helpers.scripted_body import NoZenoh

from artemis_robot.backend.base import (
    AudioClip,
    CameraFrame,
    ControllerSilentError,
    ImuReading,
    RangeReading,
    VelocityCommand,
)
from artemis_robot.control.approach import STOP, Phase
from artemis_robot.interview.runner import Pacing
from artemis_robot.localisation.dead_reckoning import Pose
from artemis_robot.localisation.drift import DriftModel
from artemis_robot.localisation.victim import (
    BODY_DEPTH_M,
    PERSON_EXTENT_SD_M,
    RANGER_AHEAD_OF_CENTRE_M,
    victim_position,
)
from artemis_robot.mission import agent as agent_module
from artemis_robot.mission.agent import TRACK_BATCH_MAX, AgentConfig, SearchMission
from artemis_robot.mission.assessment import Assessment
from artemis_robot.mission.confirm import ConfirmConfig, pulse_measured, sighting_fits, worth_reporting
from artemis_robot.mission.encounter import Encounter
from artemis_robot.mission.orders import StandingOrders
from artemis_robot.perception.detector import Sighting
from artemis_robot.reporting.outbox import Outbox
from artemis_robot.search.coverage import CoverageMap
from artemis_robot.search.planners import FarthestPointPlanner
from artemis_robot.speech.recognition import Recognition
from artemis_robot.vitals.noise import NoiseModel
from artemis_robot.vitals.sensor import SimVitalsSensor
from artemis_shared.messages import (
    AbsentReason,
    Landmark,
    Measurement,
    MentalStatus,
    PersonDetection,
    Pose2D,
    RobotMessage,
    RobotMode,
    RobotOrder,
    RobotStatus,
    SitePoint,
    TrackSample,
    VictimReport,
    VitalsReading,
)
from artemis_sim.scene import PatientRecord

PERIOD_S = 0.1
CONFIG = AgentConfig(calibrate_s=0.3)
RECORD = PatientRecord(source="test", acuity=1, heart_rate_bpm=130, resp_rate_per_min=30, spo2_pct=85)
ECHO_M = 0.8
SEEN_RANGE_M = 2.0  # near (< 2.5 m): the approach walks on for 8 s after the last sighting
LANDMARKS = [Landmark(x=0.5, y=0.5, z=0.0, visibility=0.9)] * 33


@dataclass
class Body:
    """Walks on its last command; the ranger echoes ECHO_M once the body has walked ``echo_after_m``."""

    echo_after_m: float
    robot_id: str = "r1"
    t: float = 0.0
    x: float = 0.0
    said: list[str] = field(default_factory=list)
    commands: list[VelocityCommand] = field(default_factory=list)
    _cmd: VelocityCommand = STOP

    def camera(self) -> CameraFrame:
        self.t += PERIOD_S
        self.x += self._cmd.vx_m_s * PERIOD_S
        return CameraFrame(self.t, np.zeros((48, 64, 3), dtype=np.uint8), 1.0)

    @property
    def standing(self) -> bool:
        return self._cmd == STOP

    def range(self) -> RangeReading:
        return RangeReading(self.t, ECHO_M if self.x >= self.echo_after_m else None, 4.0)

    def imu(self) -> ImuReading:
        return ImuReading(self.t, (0.0, 0.0, 0.0), (0.0, 0.0, 9.81), (self._cmd.vx_m_s, self._cmd.vy_m_s))

    def controller_silence(self) -> ControllerSilentError | None:
        return None

    def command(self, cmd: VelocityCommand) -> None:
        self._cmd = cmd
        self.commands.append(cmd)

    def speak(self, text: str) -> float:
        self.said.append(text)
        return 1.0

    def listen(self, seconds: float) -> AudioClip:
        return AudioClip(16_000, np.zeros(round(16_000 * seconds), dtype=np.int16))  # nobody answers

    def close(self) -> None:
        pass


class Eyes:
    """Sees a person straight ahead, SEEN_RANGE_M off, whenever ``sees(body, region)`` says so."""

    def __init__(self, body: Body, sees: Callable[[Body, str], bool]) -> None:
        self.body, self.sees = body, sees
        self.regions: list[str] = []

    def next_search_region(self) -> str:
        return "full"

    def detect(self, rgb: object, horizontal_fov_rad: float, region: str) -> Sighting | None:
        self.regions.append(region)
        if not self.sees(self.body, region):
            return None
        return Sighting(0.0, SEEN_RANGE_M, 0.9, LANDMARKS, (0, 0, 10, 20), region)


class Silence:
    name = "silence"

    def recognise(self, clip: AudioClip, context: str | None = None) -> Recognition:
        return Recognition(None, None, self.name)


def fake_pacing() -> Pacing:
    now = [0.0]
    return Pacing(clock=lambda: now[0], sleep=lambda s: now.__setitem__(0, now[0] + s))


def sensor(record: PatientRecord | None, fails: bool = False) -> SimVitalsSensor:
    """The simulator's sensor: the record it touches, or nobody (rubble)."""
    return SimVitalsSensor(lambda _e: record, NoiseModel(vital_failure_p=0.0, sensor_failure_p=float(fails)))


def run_to_arrival(
    sees: Callable[[Body, str], bool],
    vitals: SimVitalsSensor,
    echo_after_m: float = 2.0,
    next_seq: Callable[[], int] | None = None,
    config: AgentConfig = CONFIG,
    body: Body | None = None,
    orders: StandingOrders | None = None,
) -> tuple[SearchMission, Body, Eyes, list[RobotMessage]]:
    body = body or Body(echo_after_m)
    eyes = Eyes(body, sees)
    published: list[RobotMessage] = []
    seq = itertools.count()
    agent = SearchMission(
        body,
        FarthestPointPlanner(),
        eyes,  # type: ignore[arg-type]
        Assessment("demo", Silence(), vitals, pacing=fake_pacing()),
        CoverageMap(10.0, 10.0),
        ("demo", "r1"),
        published.append,
        next_seq or (lambda: next(seq)),
        start=Pose(1.0, 5.0, 0.0),
        config=config,
        orders=orders,
    )
    agent.calibrate()
    for _ in range(200):
        agent.tick()
        if body.said:  # the arrival has been handled within this tick
            return agent, body, eyes, published
    raise AssertionError("the robot never arrived")


def of(kind: type[RobotMessage], messages: list[RobotMessage]) -> list[RobotMessage]:
    return [m for m in messages if isinstance(m, kind)]


def seen_at_start(body: Body, _region: str) -> bool:
    return body.x < 0.2  # then stale: 2 m walked on the dead-reckoned heading before the echo


def seen_walking_up(body: Body, _region: str) -> bool:
    """Seen up to the arrival, not after it (as a standing person's face leaves the view near by)."""
    return not body.standing


# --- the mission --------------------------------------------------------------------------


def test_an_approach_ending_at_rubble_reports_nothing_and_its_spot_is_ignored() -> None:
    agent, body, eyes, published = run_to_arrival(seen_at_start, sensor(None))
    assert body.said  # the robot did ask: a hidden person who answers would have been reported
    assert eyes.regions.count("full") >= 2  # and it looked with the whole frame on arrival,
    assert min(c.vx_m_s for c in body.commands) < 0  # backing away too, before it stopped to ask
    assert body.x < body.echo_after_m
    assert of(VictimReport, published) == [] and of(PersonDetection, published) == []
    assert of(VitalsReading, published) == [] and agent.found == []
    # The rubble keeps "looking like" the target: a sighting toward it starts no new approach.
    agent.tick()
    agent.tick()
    assert agent.state.phase is Phase.SEARCH


def test_an_unresponsive_person_seen_until_the_arrival_is_reported_without_a_pulse() -> None:
    agent, _body, _eyes, published = run_to_arrival(seen_walking_up, sensor(RECORD, fails=True))
    (report,) = of(VictimReport, published)
    assert isinstance(report, VictimReport) and report.mental_status is MentalStatus.UNRESPONSIVE
    assert len(of(PersonDetection, published)) == 1 and len(agent.found) == 1


def test_an_unresponsive_person_the_camera_lost_near_by_is_reported_on_the_pulse() -> None:
    """Lying still where the camera no longer finds them: the vitals sensor's pulse is the witness."""
    agent, _body, _eyes, published = run_to_arrival(seen_at_start, sensor(RECORD))
    (report,) = of(VictimReport, published)
    assert isinstance(report, VictimReport) and report.mental_status is MentalStatus.UNRESPONSIVE
    assert report.vitals and pulse_measured(report.vitals)
    (detection,) = of(PersonDetection, published)
    assert report.encounter_id == detection.encounter_id == f"r1-p{detection.seq}" and len(agent.found) == 1
    kinds = [m.kind for m in published if m.kind in ("detection", "vitals", "report")]
    assert kinds == ["detection", "vitals", "report"]  # held back, then sent in order


def test_a_restarted_robot_never_names_a_new_person_as_one_it_found_before(tmp_path: Path) -> None:
    """The hub knows an encounter by robot and id: a reused id would file the new person under the old."""
    names = []
    for _lifetime in range(2):  # the same outbox file, opened again as after a restart
        outbox = Outbox(tmp_path / "r1.outbox.sqlite", max_messages=1000)
        try:
            _agent, _body, _eyes, published = run_to_arrival(
                seen_at_start, sensor(RECORD), next_seq=outbox.next_seq
            )
        finally:
            outbox.close()
        names += [m.encounter_id for m in of(VictimReport, published) if isinstance(m, VictimReport)]
    assert len(names) == 2 and names[0] != names[1]


def test_a_mission_that_fails_mid_walk_leaves_the_body_standing() -> None:
    """The reporting's shutdown after an error may wait seconds: the body must not walk on meanwhile."""
    body = Body(echo_after_m=99.0)

    def broken(_body: Body, _region: str) -> bool:
        if not _body.standing:  # on the move
            raise RuntimeError("the detector failed")
        return False

    handler = Assessment("demo", Silence(), None, pacing=fake_pacing())
    agent = SearchMission(
        body, FarthestPointPlanner(), Eyes(body, broken), handler,  # type: ignore[arg-type]
        CoverageMap(10.0, 10.0), ("demo", "r1"), lambda _m: None, itertools.count().__next__,
        start=Pose(1.0, 5.0, 0.0), config=CONFIG,
    )  # fmt: skip
    with pytest.raises(RuntimeError, match="detector failed"):
        agent.run(threading.Event())
    assert any(c != STOP for c in body.commands) and body.commands[-1] == STOP


def test_a_wall_clock_stepped_back_leaves_the_track_in_time_order(monkeypatch: pytest.MonkeyPatch) -> None:
    """NTP stepping a robot's clock back between two samples made the batch invalid, ending the mission."""
    start, calls = datetime(2026, 12, 22, 12, 0, tzinfo=UTC), itertools.count()
    monkeypatch.setattr(agent_module, "utc_now", lambda: start - timedelta(seconds=next(calls)))
    agent, _body, _eyes, published = run_to_arrival(seen_at_start, sensor(RECORD))
    times = [sample.t for track in of(TrackSample, published) for sample in track.samples]  # type: ignore[attr-defined]
    assert len(times) > 1 and times == sorted(times)
    agent._report(force=True)
    for _ in range(TRACK_BATCH_MAX + 10):  # a long pause between reports: more than one batch holds
        agent._note_track(agent.reckoner.pose)
    agent._report(force=True)
    assert [len(t.samples) for t in of(TrackSample, published)][-2:] == [TRACK_BATCH_MAX, 10]  # type: ignore[attr-defined]


def test_an_unresponsive_person_seen_only_from_farther_back_is_reported_without_a_pulse() -> None:
    def seen_backing(body: Body, region: str) -> bool:
        """As BlazePose with a lying figure: lost close by, found again from half a metre back."""
        backed = body._cmd.vx_m_s < 0 and body.x < body.echo_after_m - 0.3
        return seen_at_start(body, region) or (backed and region == "full")

    agent, body, _eyes, published = run_to_arrival(seen_backing, sensor(RECORD, fails=True))
    (report,) = of(VictimReport, published)
    assert isinstance(report, VictimReport) and report.mental_status is MentalStatus.UNRESPONSIVE
    arrived = victim_position(Pose(1.0 + body.echo_after_m, 5.0, 0.0), ECHO_M)
    assert report.location.x_m == pytest.approx(arrived[0], abs=0.1)  # where it was, not where it looked
    assert len(agent.found) == 1


def test_an_unresponsive_person_seen_in_the_arrival_look_is_reported_without_a_pulse() -> None:
    def seen_standing(body: Body, region: str) -> bool:
        """Not while walking up (the approach's last sighting is stale), only in the look after it."""
        return seen_at_start(body, region) or (body.standing and region == "full" and body.x > 1.0)

    agent, _body, _eyes, published = run_to_arrival(seen_standing, sensor(RECORD, fails=True))
    (report,) = of(VictimReport, published)
    assert isinstance(report, VictimReport) and report.mental_status is MentalStatus.UNRESPONSIVE
    assert len(agent.found) == 1


def test_the_location_uncertainty_is_that_of_the_arrival_pose_not_of_the_pose_backed_away_to() -> None:
    """The person is placed from where the robot stood on arrival. Backing away to look undoes part
    of the heading error's swing in the pose's covariance, which must not shrink the person's."""
    heading_sd = 0.3  # all the drift there is: the start's heading, swung out along the drive
    drift = DriftModel(0.0, 0.0, 0.0, 0.0, 0.0, start_heading_sd_rad=heading_sd)
    _agent, body, _eyes, published = run_to_arrival(
        seen_at_start, sensor(RECORD), config=replace(CONFIG, drift=drift)
    )
    assert min(c.vx_m_s for c in body.commands) < 0  # it backed away to look
    (report,) = of(VictimReport, published)
    assert isinstance(report, VictimReport) and report.detection is not None
    lever = report.detection.robot_pose.x_m - 1.0 + RANGER_AHEAD_OF_CENTRE_M + ECHO_M + BODY_DEPTH_M
    across = math.hypot(heading_sd * lever, PERSON_EXTENT_SD_M)
    assert report.location_uncertainty_m == pytest.approx(across, abs=0.01)


@dataclass
class HeldInTheLook(Body):
    """Held by the command post as the arrival look begins (``hold``), released 5 s later."""

    orders: StandingOrders = field(default_factory=lambda: StandingOrders(NoZenoh(), "demo", "r1"))
    held_at: tuple[float, int] | None = None  # the body's time, and the commands sent by then
    released_at: int | None = None  # the commands sent by the release

    def hold(self) -> None:
        if self.held_at is None:
            self.orders.apply(RobotOrder(incident_id="demo", robot_id="r1", hold=True, revision=1))
            self.held_at = (self.t, len(self.commands))

    def camera(self) -> CameraFrame:
        if self.held_at is not None and self.released_at is None and self.t > self.held_at[0] + 5.0:
            self.orders.apply(RobotOrder(incident_id="demo", robot_id="r1", hold=False, revision=2))
            self.released_at = len(self.commands)
        return super().camera()


def test_a_hold_ordered_during_the_arrival_look_stands_the_robot_until_released() -> None:
    """The look backs away for seconds: a hold must stop it at once, and the look go on after it."""

    def held_as_it_looks(body: Body, region: str) -> bool:
        if body.standing and region == "full" and body.x > 1.0:  # arrived, looking
            assert isinstance(body, HeldInTheLook)
            body.hold()
        return seen_at_start(body, region)

    body = HeldInTheLook(echo_after_m=2.0)
    _agent, _body, _eyes, published = run_to_arrival(
        held_as_it_looks, sensor(RECORD), body=body, orders=body.orders
    )
    assert body.held_at is not None
    during = body.commands[body.held_at[1] : body.released_at]
    assert all(c == STOP for c in during)  # no backing away while held
    assert body.released_at is not None and len(during) > 40  # 5 s of frames, standing
    assert min(c.vx_m_s for c in body.commands[body.released_at :]) < 0  # the look went on
    modes = [m.mode for m in published if isinstance(m, RobotStatus)]
    assert RobotMode.HELD in modes  # the command post saw the hold taken
    assert len(of(VictimReport, published)) == 1


def _encounter(encounter_id: str, seq: int) -> Encounter:
    where = SitePoint(x_m=3.0, y_m=5.0)
    pose = Pose2D(x_m=2.0, y_m=5.0, yaw_rad=0.0)
    detection = PersonDetection(
        incident_id="demo", robot_id="r1", seq=seq, encounter_id=encounter_id, detector="blazepose",
        bearing_rad=0.0, robot_pose=pose, position=where, confidence=0.9,
    )  # fmt: skip
    return Encounter(encounter_id, detection, pose, where, 0.5)


def test_an_interview_that_could_not_be_held_leaves_no_earlier_victim_as_the_last_assessed() -> None:
    body, seq = Body(echo_after_m=0.0), itertools.count(10)
    handler = Assessment("demo", Silence(), None, pacing=fake_pacing())
    handler.handle(body, _encounter("r1-p1", 0), lambda _m: None, seq.__next__)
    assert handler.last is not None and handler.last.report.encounter_id == "r1-p1"

    def dead_speaker(_text: str) -> float:
        raise OSError("no audio device")

    body.speak = dead_speaker  # type: ignore[method-assign, assignment]
    handler.handle(body, _encounter("r1-p2", 1), lambda _m: None, seq.__next__)
    assert handler.last is None  # not the first victim's assessment under the second's name


# --- the pure checks ------------------------------------------------------------------------

CFG = ConfirmConfig()


@pytest.mark.parametrize(
    ("bearing", "image_range", "echo", "fits"),
    [
        (0.1, 1.5, 0.8, True),
        (0.1, None, 0.8, True),  # no range to contradict it
        (0.1, 1.5, None, True),
        (0.9, 1.5, 0.8, False),  # someone off to the side is not what is in front
        (0.0, 4.0, 0.8, False),  # someone well beyond the echo is behind the obstacle
    ],
)
def test_a_sighting_fits_the_echo_when_ahead_and_not_far_beyond(
    bearing: float, image_range: float | None, echo: float | None, fits: bool
) -> None:
    assert sighting_fits(bearing, image_range, echo, CFG) is fits


def report(status: MentalStatus | None, vitals: list[VitalsReading] | None = None) -> VictimReport:
    return VictimReport(
        incident_id="demo",
        robot_id="r1",
        seq=9,
        encounter_id="r1-p1",
        location=SitePoint(x_m=1.0, y_m=1.0),
        mental_status=status,
        vitals=vitals or [],
    )


def reading(**signs: Measurement) -> VitalsReading:
    return VitalsReading(incident_id="demo", robot_id="r1", seq=8, encounter_id="r1-p1", sensor="s", **signs)


UNKNOWN = Measurement(absent_reason=AbsentReason.UNKNOWN)


@pytest.mark.parametrize(
    ("seen", "message", "reported"),
    [
        (False, report(MentalStatus.UNRESPONSIVE), False),
        (False, report(MentalStatus.UNRESPONSIVE, [reading(heart_rate_bpm=UNKNOWN)]), False),
        (False, report(MentalStatus.UNRESPONSIVE, [reading(temperature_c=Measurement(value=20.0))]), False),
        (True, report(MentalStatus.UNRESPONSIVE), True),
        (False, report(MentalStatus.UNRESPONSIVE, [reading(heart_rate_bpm=Measurement(value=40.0))]), True),
        (False, report(MentalStatus.UNRESPONSIVE, [reading(resp_rate_per_min=Measurement(value=6.0))]), True),
        (False, report(MentalStatus.VERBAL), True),  # someone answered
        (False, report(None), True),  # the interview could not be held: unknown, not level 1
    ],
)
def test_only_an_unseen_silent_arrival_without_a_pulse_goes_unreported(
    seen: bool, message: VictimReport, reported: bool
) -> None:
    assert worth_reporting(seen, [message]) is reported


def test_an_arrival_without_a_report_is_not_judged() -> None:
    assert worth_reporting(False, [])
