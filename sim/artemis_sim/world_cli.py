"""`artemis-sim world`: run the simulated site as its own process, robots' hardware on Zenoh."""

import argparse
import logging
import signal
import threading
from pathlib import Path
from types import FrameType

from artemis_shared.zenoh_session import ZenohSettings, close_session, open_session
from artemis_sim.mjcf import RobotStart
from artemis_sim.scene import Scene
from artemis_sim.server import WorldServer
from artemis_sim.voice import VictimResponder
from artemis_sim.world import World


def parse_robot(text: str) -> RobotStart:
    """'robot-1:1.0,1.0,0.785' -> RobotStart (id, x m, y m, yaw rad)."""
    try:
        robot_id, where = text.split(":")
        x, y, yaw = (float(v) for v in where.split(","))
    except ValueError as exc:
        raise argparse.ArgumentTypeError(
            f"--robot must look like robot-1:1.0,1.0,0.785, got {text!r}"
        ) from exc
    return RobotStart(robot_id, x, y, yaw)


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="artemis-sim world", description=__doc__)
    parser.add_argument("--scene", type=Path, required=True, help="scene JSON (artemis-sim scene)")
    parser.add_argument(
        "--robot", type=parse_robot, action="append", required=True, help="id:x,y,yaw; repeat"
    )
    parser.add_argument("--listen", default="tcp/127.0.0.1:7450", help="Zenoh endpoint the agents connect to")
    parser.add_argument("--camera-hz", type=float, default=15.0)
    parser.add_argument(
        "--time-scale", type=float, default=1.0, help=">1 runs the world faster than real time"
    )
    parser.add_argument("--seed", type=int, default=0, help="sensor noise seed")
    parser.add_argument(
        "--battery-minutes", type=float, default=90.0, help="how long a robot's simulated battery lasts"
    )
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(asctime)s world %(levelname)s %(message)s")
    stop = threading.Event()

    def on_signal(_signum: int, _frame: FrameType | None) -> None:
        stop.set()

    signal.signal(signal.SIGTERM, on_signal)
    signal.signal(signal.SIGINT, on_signal)
    world = World(Scene.load(args.scene), args.robot, seed=args.seed)
    world.speech_responder = VictimResponder()  # issue #7: victims answer the robot in their own voice
    session = open_session(ZenohSettings(listen=[args.listen]))
    try:
        logging.info("world %s: %d robots on %s", args.scene, len(args.robot), args.listen)
        server = WorldServer(
            world,
            session,
            camera_hz=args.camera_hz,
            time_scale=args.time_scale,
            battery_endurance_s=60.0 * args.battery_minutes,
        )
        server.run(stop)
    finally:
        close_session(session)
        world.close()
    return 0
