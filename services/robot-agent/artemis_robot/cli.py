"""`artemis-robot`: run one robot's agent."""

import argparse
import logging
import signal
import socket
import threading
import time
from collections.abc import Callable
from pathlib import Path
from types import FrameType
from typing import TYPE_CHECKING

from pydantic import ValidationError
from pydantic_core import ErrorDetails

from artemis_robot.config import RobotSettings
from artemis_robot.mission.orders import StandingOrders
from artemis_robot.mission.scripted import ScriptedMission
from artemis_robot.reporting.connection import open_reporting
from artemis_sim.scene import Scene

if TYPE_CHECKING:
    from artemis_robot.backend.go1 import Go1Backend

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
    parser.add_argument(
        "--backend",
        choices=["sim", "go1"],
        help="the body: sim (the MuJoCo world, default) or go1 (a Unitree Go1; needs --mission search "
        "and the search area in ARTEMIS_ROBOT_SITE_WIDTH_M / _SITE_HEIGHT_M) (ARTEMIS_ROBOT_BACKEND)",
    )
    parser.add_argument(
        "--sim-endpoint", help="Zenoh endpoint of `artemis-sim world`, sim only (ARTEMIS_ROBOT_SIM_ENDPOINT)"
    )
    go1 = parser.add_argument_group("Go1 (--backend go1; defaults are the unitree-legged-sdk's)")
    go1.add_argument(
        "--go1-ip", help="the Go1 controller's address, default 192.168.123.161 (ARTEMIS_ROBOT_GO1_IP)"
    )
    go1.add_argument(
        "--go1-port", type=int, help="its high-level UDP port, default 8082 (ARTEMIS_ROBOT_GO1_PORT)"
    )
    go1.add_argument(
        "--go1-local-port",
        type=int,
        help="this computer's UDP port, default 8080, 0 for any free one (ARTEMIS_ROBOT_GO1_LOCAL_PORT)",
    )
    go1.add_argument(
        "--go1-camera",
        help="OpenCV camera: an index, default 0, a device path or a stream URL (ARTEMIS_ROBOT_GO1_CAMERA)",
    )
    go1.add_argument(
        "--go1-start-timeout-s",
        type=float,
        help="wait this long at start for the robot's state and a frame, default 5 "
        "(ARTEMIS_ROBOT_GO1_START_TIMEOUT_S)",
    )
    parser.add_argument(
        "--exit-when-done", action="store_true", help="exit once every message is acknowledged"
    )
    args = vars(parser.parse_args(argv))
    exit_when_done = bool(args.pop("exit_when_done"))
    try:
        settings = RobotSettings(**{k: v for k, v in args.items() if v is not None})
    except ValidationError as exc:
        parser.error("; ".join(_setting_error(error) for error in exc.errors()))
    if settings.backend == "go1":
        if settings.scene is None and (settings.site_width_m is None or settings.site_height_m is None):
            parser.error(
                "a Go1 needs the search area: ARTEMIS_ROBOT_SITE_WIDTH_M and ARTEMIS_ROBOT_SITE_HEIGHT_M "
                "(metres, from the start corner)"
            )
    elif settings.scene is None and (settings.mission == "scripted" or settings.site_width_m is None):
        parser.error("a scene is needed (--scene or ARTEMIS_ROBOT_SCENE) for its site extent or script")
    return settings, exit_when_done


def _setting_error(error: ErrorDetails) -> str:
    """One pydantic error as the operator sets it: the variable's name, what is wrong."""
    where = "_".join(str(part) for part in error["loc"])
    message = error["msg"].removeprefix("Value error, ")
    return f"ARTEMIS_ROBOT_{where.upper()}: {message}" if where else message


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
        body = open_go1(settings, stop) if settings.backend == "go1" else None
        if body is None and settings.backend == "go1":
            return  # stopped while waiting for the robot
        try:
            from artemis_robot.mission.search_runner import run_search  # perception loads only here

            run_search(settings, stop, exit_when_done, body=body)
        finally:
            if body is not None:
                body.close()  # the last command it sends is a stop
        return
    assert settings.scene is not None
    scene = Scene.load(settings.scene)
    with open_reporting(settings) as reporting:
        orders = StandingOrders(reporting.session, settings.incident_id, settings.robot_id)
        mission = ScriptedMission(
            scene,
            settings.incident_id,
            settings.robot_id,
            reporting.next_seq,
            reporting.publish,
            speed_m_s=settings.speed_m_s,
            time_scale=settings.time_scale,
            status_period_s=settings.status_period_s,
            start=(settings.start_x_m, settings.start_y_m),
            orders=orders,
        )
        log.info(
            "robot %s starting a scripted mission through %d victims", settings.robot_id, len(scene.victims)
        )
        try:
            mission.run(stop)
            reporting.wait_for_acks(stop, exit_when_done)
        finally:
            orders.close()


class Go1StartError(SystemExit):
    """The Go1 could not be reached at start: one line for the operator, naming what to check."""

    def __init__(self, message: str) -> None:
        super().__init__(f"artemis-robot: {message}")


def open_go1(settings: RobotSettings, stop: threading.Event) -> "Go1Backend | None":
    """The Go1 body, once it answered: its controller's state and a camera frame within
    ``go1_start_timeout_s``. Raises ``Go1StartError`` otherwise (a mistyped address or a robot not
    yet on looks to the SDK like a silent robot, which the running agent would wait out for ever);
    None if stopped while waiting."""
    from artemis_robot.backend.base import CameraLostError, ControllerSilentError
    from artemis_robot.backend.go1 import Go1Backend

    problem = _udp_port_problem(settings.go1_local_port) if settings.go1_local_port else None
    if problem is not None:
        # The SDK only prints its bind failure and then hears nothing: say which setting it is.
        raise Go1StartError(
            f"cannot take UDP port {settings.go1_local_port} on this computer ({problem}): stop what holds "
            "it (another agent or SDK program?) or set ARTEMIS_ROBOT_GO1_LOCAL_PORT (--go1-local-port)"
        )
    try:
        body = Go1Backend(
            settings.robot_id,
            robot_ip=settings.go1_ip,
            robot_port=settings.go1_port,
            local_port=settings.go1_local_port,
            camera_source=settings.go1_camera,
            camera_fov_rad=settings.go1_camera_fov_rad,
            state_timeout_s=settings.go1_state_timeout_s,
        )
    except ImportError as exc:
        raise Go1StartError(f"--backend go1 needs the unitree_legged_sdk package ({exc})") from None
    deadline = time.monotonic() + settings.go1_start_timeout_s
    waited = f"within {settings.go1_start_timeout_s:g} s (ARTEMIS_ROBOT_GO1_START_TIMEOUT_S)"
    try:
        if not _answers(body.imu, ControllerSilentError, deadline, stop):
            raise Go1StartError(
                f"no state from the Go1 at {settings.go1_ip}:{settings.go1_port} {waited}: check "
                "ARTEMIS_ROBOT_GO1_IP / ARTEMIS_ROBOT_GO1_PORT (--go1-ip / --go1-port), that the robot "
                "is on and this computer is on its network"
            )
        if not _answers(body.camera, CameraLostError, deadline, stop):
            raise Go1StartError(
                f"no frame from camera {settings.go1_camera!r} {waited}: check ARTEMIS_ROBOT_GO1_CAMERA "
                "(--go1-camera)"
            )
    except BaseException:
        body.close()
        raise
    if stop.is_set():
        body.close()
        return None
    log.info("robot %s: the Go1 at %s:%d answers", settings.robot_id, settings.go1_ip, settings.go1_port)
    return body


def _answers(
    read: Callable[[], object], lost: type[Exception], deadline: float, stop: threading.Event
) -> bool:
    """Whether ``read`` gave a reading before the deadline (True too if stopped meanwhile)."""
    while not stop.is_set():
        try:
            read()
            return True
        except lost:
            if time.monotonic() >= deadline:
                return False
            stop.wait(0.1)
    return True


def _udp_port_problem(port: int) -> str | None:
    """Why the SDK could not bind ``port`` (it binds every address), or None."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
        try:
            probe.bind(("", port))
        except OSError as exc:
            return exc.strerror or str(exc)
    return None
