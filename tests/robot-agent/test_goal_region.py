"""A farthest-point goal is done when the ground around it is seen, not its one cell (no simulator)."""

import math

from artemis_robot.localisation.dead_reckoning import Pose
from artemis_robot.navigation.follow import PathFollower
from artemis_robot.search.coverage import CoverageMap
from artemis_robot.search.driver import DriverConfig, SearchDriver
from artemis_robot.search.goal_region import ground_around_seen
from artemis_robot.search.planners import FarthestPointPlanner

FOV, REACH, DT = math.radians(73), 5.0, 0.25  # the simulated camera's field of view and footprint


def test_ground_around_a_goal_is_seen_only_when_every_open_cell_near_it_is() -> None:
    cov = CoverageMap(10, 10, cell_m=0.5)
    goal = cov.centre_of(10, 10)  # (5.25, 5.25)
    cov.seen[10, 10] = True
    assert ground_around_seen(cov, goal, 0.0)  # radius 0: the goal's one cell, the old rule
    assert not ground_around_seen(cov, goal, 2.0)
    cov.seen[6:15, 6:15] = True  # a 4.5 m square round it: every cell centre within 2 m
    assert ground_around_seen(cov, goal, 2.0)
    assert not ground_around_seen(cov, goal, 2.5)
    cov.seen[4:6, :] = False
    cov.blocked[4:6, :] = True  # rubble is not ground left to see
    cov.seen[:, 4:6] = True
    cov.seen[15:17, :] = True
    cov.seen[:, 15:17] = True
    assert ground_around_seen(cov, goal, 2.5)


def test_driver_keeps_a_goal_whose_one_cell_the_camera_saw_on_turning_to_it() -> None:
    cov = CoverageMap(30, 30)
    here = Pose(15.0, 15.0, 0.0)
    for heading in range(0, 360, 30):  # the robot has looked round: everything within 5 m is seen
        cov.mark_footprint((here.x_m, here.y_m, math.radians(heading)), FOV, REACH)
    driver = SearchDriver(FarthestPointPlanner(stop_fraction=0.99), PathFollower())
    assert driver.command(0.0, here, None, cov) is not None
    goal = driver.goal
    assert goal is not None and 5.0 < math.dist(goal, (here.x_m, here.y_m)) < 6.0  # a frontier cell
    cov.seen[cov.cell_of(*goal)] = True  # turning to face it, the camera sees that cell
    driver.command(0.25, here, None, cov)
    assert driver.goal == goal  # the ground beyond it is still unseen: walk on
    one_cell = SearchDriver(
        FarthestPointPlanner(stop_fraction=0.99), PathFollower(), DriverConfig(goal_region_m=0.0)
    )
    one_cell.goal = goal
    one_cell.command(0.25, here, None, cov)
    assert one_cell.goal != goal  # the old rule dropped it without a step


def _search_open_ground(config: DriverConfig, seconds: float) -> tuple[int, float, float]:
    """A robot searching an empty 30x30 m site from its centre: goal reversals (a new goal more than
    120 degrees from the previous one), the share of ticks it turned on the spot, coverage."""
    cov = CoverageMap(30, 30)
    pose = Pose(15.0, 15.0, 0.0)
    driver = SearchDriver(FarthestPointPlanner(stop_fraction=0.99), PathFollower(), config)
    reversals, turning, last = 0, 0, None
    ticks = int(seconds / DT)
    for k in range(ticks):
        cov.mark_footprint((pose.x_m, pose.y_m, pose.yaw_rad), FOV, REACH)
        previous = driver.goal
        cmd = driver.command(k * DT, pose, None, cov)
        assert cmd is not None and driver.goal is not None
        if driver.goal != previous:
            way = (driver.goal[0] - pose.x_m, driver.goal[1] - pose.y_m)
            if last is not None and way[0] * last[0] + way[1] * last[1] < -0.5 * math.hypot(
                *way
            ) * math.hypot(*last):
                reversals += 1
            last = way
        turning += cmd.vx_m_s < 0.05
        yaw = pose.yaw_rad + cmd.yaw_rate_rad_s * DT
        step = cmd.vx_m_s * DT
        pose = Pose(pose.x_m + step * math.cos(yaw), pose.y_m + step * math.sin(yaw), yaw)
    return reversals, turning / ticks, cov.fraction_seen()


def test_goals_do_not_flip_sides_while_the_robot_turns_on_the_spot() -> None:
    reversals, turning, covered = _search_open_ground(DriverConfig(), 60.0)
    # One-cell rule, same minute: 14 reversals, turning on the spot 60% of the time, 21% covered.
    assert reversals <= 5
    assert turning < 0.4
    old_reversals, old_turning, old_covered = _search_open_ground(DriverConfig(goal_region_m=0.0), 60.0)
    assert reversals < old_reversals and turning < old_turning and covered > old_covered
