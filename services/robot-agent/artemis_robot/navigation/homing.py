"""Go back to where the robot started: the staging point where it was set down, where it is
fetched and its battery swapped.

A robot left standing in the rubble has to be carried out by someone walking in, and one whose
battery dies there is lost to the search for good. So it goes back when the command post orders it
(``RobotOrder.return_to_start``), when its battery runs low, and when its search is done.

The way back is planned like a search goal (``PathFollower``: a grid path around the rubble mapped
so far, with its back-off and stuck escape). When no way is known, the mapped rubble is forgotten, as
the search does: the marks are only where drifting dead reckoning placed the ranger's echoes, and
they wall a robot in far more often than the site really does. When still no way is known, the robot
stands and says so: standing where it is beats pushing into rubble.
"""

import logging
import math
from dataclasses import dataclass
from enum import StrEnum

from artemis_robot.backend.base import VelocityCommand
from artemis_robot.control.approach import STOP
from artemis_robot.localisation.dead_reckoning import Pose
from artemis_robot.navigation.follow import PathFollower
from artemis_robot.search.coverage import CoverageMap

log = logging.getLogger(__name__)
Point = tuple[float, float]


class ReturnReason(StrEnum):
    ORDERED = "ordered back"
    BATTERY = "battery low"
    SEARCH_DONE = "search done"


@dataclass(frozen=True)
class ReturnConfig:
    # A Go1 walks 1-2.5 h on a charge; at 20% it has ~10 minutes left, enough to walk back across a
    # 40 m site round the rubble at the 0.6 m/s cruise with time to spare.
    battery_pct: float = 20.0
    when_done: bool = True  # go back when the search is done, rather than stand where it ended
    rubble_resets: int = 3  # times the mapped rubble is forgotten when no way back is known


def return_reason(
    ordered: bool, battery_low: bool, search_done: bool, config: ReturnConfig
) -> ReturnReason | None:
    """Why the robot should be going back now, if it should; the order first, as the operator's word."""
    if ordered:
        return ReturnReason.ORDERED
    if battery_low:
        return ReturnReason.BATTERY
    if search_done and config.when_done:
        return ReturnReason.SEARCH_DONE
    return None


class WayBack:
    """Drive to ``home`` and stand there; ``arrived`` once there, ``lost`` while no way is known."""

    def __init__(self, home: Point, follower: PathFollower, config: ReturnConfig) -> None:
        self.home, self.follower = home, follower
        self.arrived = False
        self.lost = False
        self._resets_left = config.rubble_resets

    def command(self, t: float, pose: Pose, range_m: float | None, coverage: CoverageMap) -> VelocityCommand:
        if self.arrived or self.follower.reached(pose, self.home):
            self.arrived, self.lost = True, False
            return STOP
        cmd = self.follower.command(t, pose, self.home, range_m, coverage)
        while cmd is None and self._resets_left > 0:
            self._resets_left -= 1
            log.info(
                "no known way back to (%.1f, %.1f): forgetting %d rubble cells (%d resets left)",
                *self.home,
                int(coverage.blocked.sum()),
                self._resets_left,
            )
            coverage.blocked[:] = False
            cmd = self.follower.command(t, pose, self.home, range_m, coverage)
        self.lost = cmd is None
        return STOP if cmd is None else cmd

    def distance_m(self, pose: Pose) -> float:
        return math.dist((pose.x_m, pose.y_m), self.home)
