"""A search agent on a Go1 (the fake controller at 127.0.0.1:<port>), stopped by SIGTERM as
`artemis-robot` is: the signal sets the mission's stop event. Prints each status it publishes.

Run by tests/robot-agent/test_go1_backend.py; not a test itself.
"""

import itertools
import signal
import sys
import threading
import time

import numpy as np

from artemis_robot.backend.base import CameraFrame
from artemis_robot.backend.go1 import Go1Backend
from artemis_robot.localisation.dead_reckoning import Pose
from artemis_robot.mission.agent import AgentConfig, SearchMission
from artemis_robot.mission.location_report import LocationOnlyHandler
from artemis_robot.search.coverage import CoverageMap
from artemis_robot.search.planners import FarthestPointPlanner
from artemis_shared.messages import RobotMessage, RobotStatus


class Go1WithBlankCamera(Go1Backend):
    def camera(self) -> CameraFrame:
        time.sleep(0.05)
        return CameraFrame(time.monotonic(), np.zeros((48, 64, 3), dtype=np.uint8), 1.0)


class NoOne:
    def next_search_region(self) -> str:
        return "full"

    def detect(self, rgb: object, horizontal_fov_rad: float, region: str) -> None:
        return None


def show(message: RobotMessage) -> None:
    if isinstance(message, RobotStatus):
        print(f"status {message.mode.value} {message.last_error or ''}", flush=True)


def main(port: int) -> None:
    stop = threading.Event()
    signal.signal(signal.SIGTERM, lambda _signum, _frame: stop.set())  # as artemis_robot.cli does
    backend = Go1WithBlankCamera("go1-test", robot_ip="127.0.0.1", robot_port=port, local_port=0)
    seq = itertools.count()
    mission = SearchMission(
        backend,
        FarthestPointPlanner(),
        NoOne(),  # type: ignore[arg-type]
        LocationOnlyHandler("demo", "go1-test"),
        CoverageMap(10.0, 10.0),
        ("demo", "go1-test"),
        show,
        lambda: next(seq),
        start=Pose(5.0, 5.0, 0.0),
        config=AgentConfig(calibrate_s=0.3),
    )
    try:
        mission.run(stop)
    finally:
        backend.close()
    print("stopped cleanly", flush=True)


if __name__ == "__main__":
    main(int(sys.argv[1]))
