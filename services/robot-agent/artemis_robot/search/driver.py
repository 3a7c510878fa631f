"""Drive the search: ask the planner for a goal, walk to it along a grid path, drop it when done.

Shared by the agent (mission/agent.py) and the search benchmark, so both run the same navigation.
A goal is finished when it is reached, when (for farthest-point sampling) the camera has already
seen the ground within ``goal_region_m`` of it on the way (``goal_region``: seeing its one cell
finished it as soon as the robot turned to face it, and goals flipped sides every half second), or
after ``goal_timeout_s`` (then it is marked blocked so it is not chosen again). A goal with no
known path around the rubble is skipped at once.

When the planner finds no open ground it can reach while the site is not yet covered, the map's
rubble is forgotten (``rubble_resets`` times in a row; a reset after which the camera saw
``reset_earned_by`` more of the site starts the count again) and the search goes on: the rubble on
the map is only what the ranger hit and where goals timed out, placed by drifting dead reckoning, and
in practice such marks close phantom walls around the robot far more often than the site is cut off.
A robot that stopped at 15% coverage because of them would leave victims unfound. When the resets
are spent and still nothing open is reachable, the search ends ``cut_off``, with the share seen then:
the robot must not say its search is done as if the site were covered (a demo robot boxed into a
corridor by the west wall ended so at 20%, and said "done").
"""

import logging
from dataclasses import dataclass

from artemis_robot.backend.base import VelocityCommand
from artemis_robot.localisation.dead_reckoning import Pose
from artemis_robot.navigation.follow import PathFollower
from artemis_robot.search.coverage import CoverageMap
from artemis_robot.search.goal_region import ground_around_seen
from artemis_robot.search.planners import Planner

log = logging.getLogger(__name__)
Point = tuple[float, float]
TURN_ON_THE_SPOT = VelocityCommand(0.0, 0.0, 0.5)


@dataclass(frozen=True)
class DriverConfig:
    goal_timeout_s: float = 45.0
    goals_per_tick: int = 20  # goals with no known path tried in one tick before turning on the spot
    rubble_resets: int = 3  # times in a row the rubble on the map is forgotten when nothing open is reachable
    # A reset that led to this much more of the site seen earns a fresh count: a robot still finding
    # new ground is not boxed in. Bounded: at most 1 / reset_earned_by fresh counts in a search.
    reset_earned_by: float = 0.02
    # An FPS goal is done when the ground this near it is seen: about the walk (0.6 m/s) that a half
    # turn on the spot (1 rad/s) costs, so every goal chosen is worth at least its turn.
    goal_region_m: float = 2.0


class SearchDriver:
    def __init__(self, planner: Planner, follower: PathFollower, config: DriverConfig | None = None) -> None:
        self.planner, self.follower = planner, follower
        self.config = config or DriverConfig()
        self.goal: Point | None = None
        self._goal_since = 0.0
        self._resets_left = self.config.rubble_resets
        self.cut_off: float | None = None  # the share seen when the search ended with ground unreachable
        self._seen_at_reset = 0.0

    def drop_goal(self) -> None:
        self.goal = None

    def pause(self, seconds: float) -> None:
        """A hold of ``seconds``: not time spent failing to reach the goal (it is not marked blocked)."""
        self._goal_since += seconds

    def command(
        self, t: float, pose: Pose, range_m: float | None, coverage: CoverageMap
    ) -> VelocityCommand | None:
        """The next search command; None when the planner says the search is complete."""
        self._finish_goal(t, pose, coverage)
        for _ in range(self.config.goals_per_tick):
            if self.goal is None:
                self.goal, self._goal_since = self._next_goal((pose.x_m, pose.y_m), coverage), t
                if self.goal is None:
                    return None
            cmd = self.follower.command(t, pose, self.goal, range_m, coverage)
            if cmd is not None:
                return cmd
            self.goal = None
        return TURN_ON_THE_SPOT  # every goal tried was cut off: turning finds more of the rubble

    def _next_goal(self, here: Point, coverage: CoverageMap) -> Point | None:
        goal = self.planner.next_goal(here, coverage)
        while (
            goal is None
            and coverage.fraction_seen() < self.planner.stop_fraction
            and self._may_reset(coverage)
        ):
            self._seen_at_reset = coverage.fraction_seen()
            self._resets_left -= 1
            log.info(
                "no open ground reachable at %.0f%% coverage: forgetting %d rubble cells (%d resets left)",
                100 * coverage.fraction_seen(),
                int(coverage.blocked.sum()),
                self._resets_left,
            )
            coverage.blocked[:] = False
            goal = self.planner.next_goal(here, coverage)
        # Farthest-point sampling gives up only on ground it cannot reach; sweep and random walk
        # also end when their own pattern is done, which is no sign of rubble.
        cut_off = self.planner.name == "fps" and coverage.fraction_seen() < self.planner.stop_fraction
        if goal is None and cut_off:
            self.cut_off = coverage.fraction_seen()
            log.warning(
                "search ended at %.0f%% coverage: no open ground reachable round the rubble mapped",
                100 * self.cut_off,
            )
        return goal

    def _may_reset(self, coverage: CoverageMap) -> bool:
        if coverage.fraction_seen() - self._seen_at_reset >= self.config.reset_earned_by:
            self._resets_left = self.config.rubble_resets  # the last reset led somewhere new
        return self._resets_left > 0

    def _finish_goal(self, t: float, pose: Pose, coverage: CoverageMap) -> None:
        if self.goal is None:
            return
        cell = coverage.cell_of(*self.goal)
        seen = self.planner.name == "fps" and ground_around_seen(
            coverage, self.goal, self.config.goal_region_m
        )
        late = t - self._goal_since > self.config.goal_timeout_s
        if late and cell is not None:
            coverage.blocked[cell] = True
        if seen or late or self.follower.reached(pose, self.goal):
            self.goal = None
