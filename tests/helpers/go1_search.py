"""A search mission on a Go1 with a blank camera and no one to find: the controller is what is tested.

Shared by tests/robot-agent/test_go1_backend.py and the agent process it starts (go1_agent.py).
Import it only where the Unitree SDK is installed: ``artemis_robot.backend.go1`` needs it.
"""

import itertools
import time
from collections.abc import Callable

import numpy as np

from artemis_robot.backend.base import CameraFrame
from artemis_robot.backend.go1 import Go1Backend
from artemis_robot.localisation.dead_reckoning import Pose
from artemis_robot.mission.agent import AgentConfig, SearchMission
from artemis_robot.mission.location_report import LocationOnlyHandler
from artemis_robot.search.coverage import CoverageMap
from artemis_robot.search.planners import FarthestPointPlanner
from artemis_shared.messages import RobotMessage


class Go1WithBlankCamera(Go1Backend):
    """The Go1 backend with a blank 20 fps camera in place of OpenCV's."""

    def camera(self) -> CameraFrame:
        time.sleep(0.05)
        return CameraFrame(time.monotonic(), np.zeros((48, 64, 3), dtype=np.uint8), 1.0)


class NoOne:
    """A detector that never sees anyone, so the mission only ever searches."""

    def next_search_region(self) -> str:
        return "full"

    def detect(self, rgb: object, horizontal_fov_rad: float, region: str) -> None:
        return None


def blank_search(
    backend: Go1Backend, publish: Callable[[RobotMessage], None], config: AgentConfig
) -> SearchMission:
    """A search of a 10 m x 10 m site from its middle, publishing every message to ``publish``."""
    seq = itertools.count()
    return SearchMission(
        backend,
        FarthestPointPlanner(),
        NoOne(),  # type: ignore[arg-type]
        LocationOnlyHandler("demo", "go1-test"),
        CoverageMap(10.0, 10.0),
        ("demo", "go1-test"),
        publish,
        lambda: next(seq),
        start=Pose(5.0, 5.0, 0.0),
        config=config,
    )
