"""Wire the search mission for `artemis-robot --mission search`: world over Zenoh (or a Go1 that
cli.open_go1 connected), outbox, hub link."""

import logging
import threading
import zlib
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

from artemis_robot.backend.base import RobotBackend
from artemis_robot.backend.sim import ZenohSimBackend
from artemis_robot.config import RobotSettings
from artemis_robot.localisation.dead_reckoning import Pose
from artemis_robot.localisation.drift import DriftModel
from artemis_robot.mission.agent import AgentConfig, SearchMission
from artemis_robot.mission.assessment import Assessment, build_assessment
from artemis_robot.mission.orders import StandingOrders
from artemis_robot.navigation.homing import ReturnConfig
from artemis_robot.perception.detector import PersonDetector
from artemis_robot.reporting.connection import Reporting, open_reporting
from artemis_robot.search.coverage import CoverageMap
from artemis_robot.search.peer_finds import PeerFinds
from artemis_robot.search.planners import FarthestPointPlanner, Planner, RandomWalkPlanner, SweepPlanner
from artemis_robot.search.shared import CoverageShare
from artemis_robot.vitals.sensor import record_beside
from artemis_shared.zenoh_session import ZenohSettings, close_session, open_session
from artemis_sim.mjcf import horizontal_fov_rad
from artemis_sim.scene import Scene

if TYPE_CHECKING:
    from artemis_robot.backend.go1 import Go1Backend

log = logging.getLogger("artemis_robot")


def site_extent(settings: RobotSettings) -> tuple[float, float]:
    if settings.site_width_m is not None and settings.site_height_m is not None:
        return settings.site_width_m, settings.site_height_m
    assert settings.scene is not None
    scene = Scene.load(settings.scene)  # only the extent: the agent never reads where victims are
    return scene.width_m, scene.height_m


def make_planner(name: str, width: float, height: float, stop_fraction: float, seed: int) -> Planner:
    if name == "sweep":
        return SweepPlanner(
            width, height, lane_m=2 * AgentConfig().see_range_m * 0.8, stop_fraction=stop_fraction
        )
    if name == "random":
        return RandomWalkPlanner(width, height, seed=seed, stop_fraction=stop_fraction)
    return FarthestPointPlanner(stop_fraction=stop_fraction)


def planner_seed(robot_id: str) -> int:
    """The same robot walks the same way on every run: ``hash`` of a str is salted per process."""
    return zlib.crc32(robot_id.encode()) % 1000


def _assessment(
    settings: RobotSettings, backend: ZenohSimBackend, detector: PersonDetector, stop: threading.Event
) -> Assessment:
    """Issue #7: interview, vitals (the sim sensor reads the record of whom the world says the robot
    is beside), responsiveness."""
    scene = Scene.load(settings.scene) if settings.scene else None
    truth = record_beside(scene, backend.victim_in_front) if scene else None
    return build_assessment(
        settings.incident_id, scene=scene, detector=detector, truth=truth, stopping=stop.is_set
    )


def run_search(
    settings: RobotSettings, stop: threading.Event, exit_when_done: bool, body: "Go1Backend | None" = None
) -> None:
    """The search on the simulated world, or on ``body`` when given (the caller closes it)."""
    width, height = site_extent(settings)
    with open_reporting(settings) as reporting:
        if body is not None:
            _search_on_go1(settings, reporting, body, width, height, stop, exit_when_done)
            return
        _search(settings, reporting, width, height, stop, exit_when_done)


def _search_on_go1(
    settings: RobotSettings,
    reporting: Reporting,
    body: "Go1Backend",
    width: float,
    height: float,
    stop: threading.Event,
    exit_when_done: bool,
) -> None:
    """As ``_search``, on a real robot: no world to ask who is beside it, and no vitals sensor on a
    Go1 (its reports carry no vitals reading); a scene gives only the site's extent."""
    site = _Site(
        width, height, settings.go1_camera_fov_rad, f"on the Go1 at {settings.go1_ip}:{settings.go1_port}"
    )
    _run_mission(
        settings,
        reporting,
        body,
        lambda detector: build_assessment(settings.incident_id, detector=detector, stopping=stop.is_set),
        site,
        stop,
        exit_when_done,
    )


def _search(
    settings: RobotSettings,
    reporting: Reporting,
    width: float,
    height: float,
    stop: threading.Event,
    exit_when_done: bool,
) -> None:
    sim_session = open_session(ZenohSettings(connect=[settings.sim_endpoint]))
    backend = ZenohSimBackend(sim_session, settings.robot_id, camera_timeout_s=settings.camera_timeout_s)
    try:
        _run_mission(
            settings,
            reporting,
            backend,
            # Issue #7: interview, vitals (the sim sensor reads the scene's records), responsiveness.
            lambda detector: _assessment(settings, backend, detector, stop),
            _Site(width, height, horizontal_fov_rad(), "in the simulated world"),
            stop,
            exit_when_done,
        )
    finally:
        backend.close()
        close_session(sim_session)


@dataclass(frozen=True)
class _Site:
    width_m: float
    height_m: float
    camera_fov_rad: float  # what the coverage shared with peers assumes the camera sees
    where: str  # for the log


def _run_mission(
    settings: RobotSettings,
    reporting: Reporting,
    body: RobotBackend,
    assessment: Callable[[PersonDetector], Assessment],
    site: _Site,
    stop: threading.Event,
    exit_when_done: bool,
) -> None:
    """The search on ``body`` (the caller opens and closes it), with coverage shared with peers."""
    detector = PersonDetector()
    position_sd, heading_sd = settings.start_sd()
    config = AgentConfig(
        homing=ReturnConfig(battery_pct=settings.return_battery_pct, when_done=settings.return_when_done),
        drift=DriftModel(start_position_sd_m=position_sd, start_heading_sd_rad=heading_sd),
    )
    links = _FleetLinks.open(settings, reporting, site, CoverageMap(site.width_m, site.height_m), config)
    planner = make_planner(
        settings.planner, site.width_m, site.height_m, settings.stop_fraction, planner_seed(settings.robot_id)
    )
    mission = SearchMission(
        body,
        planner,
        detector,
        assessment(detector),
        links.coverage,
        (settings.incident_id, settings.robot_id),
        reporting.publish,
        reporting.next_seq,
        start=Pose(settings.start_x_m, settings.start_y_m, settings.start_yaw_rad),
        config=config,
        share=links.share,
        peers=links.peers,
        orders=links.orders,
    )
    log.info(
        "robot %s searching a %.0f x %.0f m site %s (%s)",
        settings.robot_id,
        site.width_m,
        site.height_m,
        site.where,
        settings.planner,
    )
    try:
        mission.run(stop)
        _log_end(settings.robot_id, mission)
        reporting.wait_for_acks(stop, exit_when_done)
    finally:
        links.close()
        detector.close()


@dataclass(frozen=True)
class _FleetLinks:
    """What the mission hears from and tells the rest of the site over Zenoh."""

    coverage: CoverageMap
    share: CoverageShare  # the coverage map, shared with peers
    peers: PeerFinds  # the people peers have reached, and this robot before a restart
    orders: StandingOrders  # the command post's

    @classmethod
    def open(
        cls,
        settings: RobotSettings,
        reporting: Reporting,
        site: _Site,
        coverage: CoverageMap,
        config: AgentConfig,
    ) -> "_FleetLinks":
        ids = (reporting.session, settings.incident_id, settings.robot_id)
        earlier = reporting.outbox.finds()
        if earlier:
            log.info("robot %s knows %d people it reached before a restart", settings.robot_id, len(earlier))
        return cls(
            coverage,
            CoverageShare(*ids, coverage, site.camera_fov_rad, config.see_range_m),
            PeerFinds(*ids, earlier=earlier),
            StandingOrders(*ids),
        )

    def close(self) -> None:
        self.orders.close()
        self.peers.close()
        self.share.close()


def _log_end(robot_id: str, mission: SearchMission) -> None:
    gap = mission.frame_rate.gap_s
    log.info(
        "robot %s done: %d people reached, %.0f%% covered; last %.1f frames/s processed, "
        "search slowed for it on %d of %d ticks",
        robot_id,
        len(mission.found),
        100 * mission.coverage.fraction_seen(),
        0.0 if gap is None else 1.0 / gap,
        mission.paced_ticks,
        mission.search_ticks,
    )
