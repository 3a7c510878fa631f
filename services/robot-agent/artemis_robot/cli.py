"""`artemis-robot`: run one robot's agent."""

import argparse
import logging
import signal
import threading
from pathlib import Path
from types import FrameType

from artemis_robot.config import RobotSettings
from artemis_robot.mission.scripted import ScriptedMission
from artemis_robot.reporting.connection import open_reporting
from artemis_sim.scene import Scene

log = logging.getLogger("artemis_robot")


def _parse(argv: list[str] | None) -> tuple[RobotSettings, bool]:
    parser = argparse.ArgumentParser(
        prog="artemis-robot", description="ARTEMIS robot agent. Settings: ARTEMIS_ROBOT_* variables."
    )
    parser.add_argument("--robot-id", help="this robot's id (ARTEMIS_ROBOT_ROBOT_ID)")
    parser.add_argument("--incident-id", help="incident to report to (ARTEMIS_ROBOT_INCIDENT_ID)")
    parser.add_argument(
        "--scene", type=Path, help="scene JSON for the scripted mission (ARTEMIS_ROBOT_SCENE)"
    )
    parser.add_argument("--state-dir", type=Path, help="outbox folder (ARTEMIS_ROBOT_STATE_DIR)")
    parser.add_argument("--time-scale", type=float, help="run the scripted mission this much faster")
    parser.add_argument("--mission", choices=["scripted", "search"], help="ARTEMIS_ROBOT_MISSION")
    parser.add_argument("--planner", choices=["fps", "sweep", "random"], help="search strategy")
    parser.add_argument("--sim-endpoint", help="Zenoh endpoint of `artemis-sim world`")
    parser.add_argument(
        "--exit-when-done", action="store_true", help="exit once every message is acknowledged"
    )
    args = vars(parser.parse_args(argv))
    exit_when_done = bool(args.pop("exit_when_done"))
    settings = RobotSettings(**{k: v for k, v in args.items() if v is not None})
    if settings.scene is None and (settings.mission == "scripted" or settings.site_width_m is None):
        parser.error("a scene is needed (--scene or ARTEMIS_ROBOT_SCENE) for its site extent or script")
    return settings, exit_when_done


def main(argv: list[str] | None = None) -> None:
    settings, exit_when_done = _parse(argv)
    logging.basicConfig(level=logging.INFO, format="%(asctime)s robot %(levelname)s %(name)s: %(message)s")
    stop = threading.Event()

    def on_signal(_signum: int, _frame: FrameType | None) -> None:
        stop.set()

    signal.signal(signal.SIGTERM, on_signal)
    signal.signal(signal.SIGINT, on_signal)
    run(settings, stop, exit_when_done)


def run(settings: RobotSettings, stop: threading.Event, exit_when_done: bool) -> None:
    if settings.mission == "search":
        from artemis_robot.mission.search_runner import run_search  # perception loads only here

        run_search(settings, stop, exit_when_done)
        return
    assert settings.scene is not None
    scene = Scene.load(settings.scene)
    with open_reporting(settings) as reporting:
        mission = ScriptedMission(
            scene,
            settings.incident_id,
            settings.robot_id,
            reporting.next_seq,
            reporting.publish,
            speed_m_s=settings.speed_m_s,
            time_scale=settings.time_scale,
            status_period_s=settings.status_period_s,
        )
        log.info(
            "robot %s starting a scripted mission through %d victims", settings.robot_id, len(scene.victims)
        )
        mission.run(stop)
        reporting.wait_for_acks(stop, exit_when_done)
