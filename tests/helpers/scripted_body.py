"""A scripted robot body and detector for mission tests without a simulator: the camera gives
frames, or lost reads, as scripted (its clock runs on, as a Go1's monotonic clock does), the body
moves at the last command, and the detector sees a person straight ahead on demand."""

import itertools
from dataclasses import dataclass, field

import numpy as np

from artemis_robot.backend.base import (
    AudioClip,
    CameraFrame,
    CameraLostError,
    ControllerSilentError,
    ImuReading,
    RangeReading,
    VelocityCommand,
)
from artemis_robot.control.approach import STOP, Phase
from artemis_robot.localisation.dead_reckoning import Pose
from artemis_robot.mission.agent import AgentConfig, SearchMission
from artemis_robot.mission.encounter import ArrivalHandler
from artemis_robot.mission.location_report import LocationOnlyHandler
from artemis_robot.mission.orders import StandingOrders
from artemis_robot.perception.detector import Sighting
from artemis_robot.search.coverage import CoverageMap
from artemis_robot.search.planners import FarthestPointPlanner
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
    turns: bool = False  # the gyro feels the commanded yaw rate (else the body never turns)
    battery: float | None = None  # the charge ``battery_pct`` tells; None: a body that has no battery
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
        yaw_rate = self._cmd.yaw_rate_rad_s if self.turns else 0.0
        return ImuReading(
            self.t, (0.0, 0.0, yaw_rate), (0.0, 0.0, 9.81), (self._cmd.vx_m_s, self._cmd.vy_m_s)
        )

    def battery_pct(self) -> float:
        if self.battery is None:
            raise ControllerSilentError("this body tells no charge")
        return self.battery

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


class NoZenoh:
    """A session that delivers nothing: the test hands orders to ``StandingOrders.apply`` itself."""

    def declare_subscriber(self, key: str, callback: object) -> "NoZenoh":
        return self

    def undeclare(self) -> None:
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
    orders: StandingOrders | None = None,
    config: AgentConfig = CONFIG,
) -> SearchMission:
    """A search mission on ``body`` from (1, 1) in a 10 x 10 m site; what it publishes goes to events."""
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
        config=config,
        orders=orders,
    )


def statuses(events: list[tuple[str, object]]) -> list[RobotStatus]:
    return [m for kind, m in events if kind == "published" and isinstance(m, RobotStatus)]


def faults(events: list[tuple[str, object]]) -> list[RobotStatus]:
    return [s for s in statuses(events) if s.mode is RobotMode.FAULT]


def approaching(
    handler: ArrivalHandler | None = None, orders: StandingOrders | None = None
) -> tuple[BlinkingBody, PersonAhead, SearchMission]:
    """A mission calibrated and driving toward a person it sees."""
    body, detector = BlinkingBody(), PersonAhead()
    agent = mission(body, detector, body.events, handler, orders)
    agent.calibrate()
    detector.sees = True
    for _ in range(3):
        agent.tick()
    assert agent.state.phase is Phase.APPROACH and body.events[-1][1].vx_m_s > 0  # type: ignore[union-attr]
    return body, detector, agent
