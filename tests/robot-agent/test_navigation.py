"""Grid paths, the path follower and the search driver, without the simulator."""

import itertools
import math
from collections import deque

import numpy as np

from artemis_robot.backend.base import VelocityCommand
from artemis_robot.localisation.dead_reckoning import Pose
from artemis_robot.navigation.follow import FollowConfig, PathFollower, mark_echo
from artemis_robot.navigation.grid_path import (
    inflate,
    line_is_free,
    nearest_free,
    path_from,
    simplify,
    wavefront,
)
from artemis_robot.search.coverage import CoverageMap
from artemis_robot.search.driver import DriverConfig, SearchDriver
from artemis_robot.search.planners import FarthestPointPlanner


def _wall_grid() -> np.ndarray:  # type: ignore[type-arg]
    free = np.ones((12, 12), dtype=bool)
    free[2:12, 6] = False  # a wall from the bottom edge up to row 2: the way round is at the top
    return free


def _bfs_steps(free: np.ndarray, start: tuple[int, int], goal: tuple[int, int]) -> int | None:  # type: ignore[type-arg]
    """4-connected breadth-first search: a brute-force reference for reachability."""
    seen, queue = {start}, deque([(start, 0)])
    while queue:
        (r, c), d = queue.popleft()
        if (r, c) == goal:
            return d
        for nr, nc in ((r + 1, c), (r - 1, c), (r, c + 1), (r, c - 1)):
            if 0 <= nr < free.shape[0] and 0 <= nc < free.shape[1] and free[nr, nc] and (nr, nc) not in seen:
                seen.add((nr, nc))
                queue.append(((nr, nc), d + 1))
    return None


def test_wavefront_goes_round_the_wall_and_matches_brute_force_reachability() -> None:
    free = _wall_grid()
    dist, pred = wavefront(free, (10, 2))
    path = path_from(pred, (12, 12), (10, 2), (10, 10))
    assert path is not None and path[0] == (10, 2) and path[-1] == (10, 10)
    assert all(free[cell] for cell in path) and min(r for r, _ in path) <= 1  # over the top of the wall
    for r, c in zip(*np.nonzero(free), strict=True):
        assert math.isfinite(dist[r, c]) == (_bfs_steps(free, (10, 2), (int(r), int(c))) is not None)
    steps = _bfs_steps(free, (10, 2), (10, 10))
    assert steps is not None and dist[10, 10] <= steps  # diagonals make it no longer than 4-connected


def test_no_path_through_a_closed_wall_and_no_corner_cutting() -> None:
    free = _wall_grid()
    free[0:2, 6] = False  # now closed
    _dist, pred = wavefront(free, (10, 2))
    assert path_from(pred, (12, 12), (10, 2), (10, 10)) is None
    diagonal = np.ones((2, 2), dtype=bool)
    diagonal[0, 1] = diagonal[1, 0] = False  # two blocked cells touching at a corner
    dist, _ = wavefront(diagonal, (0, 0))
    assert math.isinf(dist[1, 1])


def test_simplified_path_keeps_straight_free_legs_only() -> None:
    free = _wall_grid()
    _dist, pred = wavefront(free, (10, 2))
    path = path_from(pred, (12, 12), (10, 2), (10, 10))
    assert path is not None
    short = simplify(path, free)
    assert short[0] == path[0] and short[-1] == path[-1] and len(short) < len(path)
    assert all(line_is_free(free, a, b) for a, b in itertools.pairwise(short))
    assert not line_is_free(free, (10, 2), (10, 10))


def test_inflate_and_nearest_free() -> None:
    blocked = np.zeros((7, 7), dtype=bool)
    blocked[3, 3] = True
    grown = inflate(blocked, 1)
    assert grown[2:5, 2:5].all() and not grown[0, 0] and grown.sum() == 9
    assert nearest_free(~grown, (3, 3), 3) in {(1, 3), (3, 1), (5, 3), (3, 5)}
    assert nearest_free(np.zeros((5, 5), dtype=bool), (2, 2), 2) is None


def test_footprint_is_hidden_behind_known_rubble() -> None:
    cov = CoverageMap(20, 20, cell_m=0.5)
    cov.mark_blocked(12.0, 10.0)
    cov.mark_footprint((10.0, 10.0, 0.0), math.radians(60), 5.0)
    assert cov.seen[cov.cell_of(11.0, 10.0)]  # in front of the rubble
    assert not cov.seen[cov.cell_of(14.0, 10.0)]  # behind it
    assert cov.seen[cov.cell_of(14.0, 11.5)]  # beside it


def _walk(
    pose: Pose, cmd: VelocityCommand, dt: float, blocked_box: tuple[float, float, float, float]
) -> Pose:
    yaw = pose.yaw_rad + cmd.yaw_rate_rad_s * dt
    x = pose.x_m + (math.cos(yaw) * cmd.vx_m_s - math.sin(yaw) * cmd.vy_m_s) * dt
    y = pose.y_m + (math.sin(yaw) * cmd.vx_m_s + math.cos(yaw) * cmd.vy_m_s) * dt
    x0, y0, x1, y1 = blocked_box
    inside = x0 - 0.3 <= x <= x1 + 0.3 and y0 - 0.3 <= y <= y1 + 0.3
    return Pose(pose.x_m, pose.y_m, yaw) if inside else Pose(x, y, yaw)


def _echo(pose: Pose, box: tuple[float, float, float, float]) -> float | None:
    for k in range(1, 40):
        d = 0.1 * k
        x, y = pose.x_m + (0.33 + d) * math.cos(pose.yaw_rad), pose.y_m + (0.33 + d) * math.sin(pose.yaw_rad)
        if box[0] <= x <= box[2] and box[1] <= y <= box[3]:
            return d
    return None


def test_follower_walks_round_an_unknown_wall_it_discovers_with_the_ranger() -> None:
    wall = (5.0, 0.0, 5.6, 7.0)  # across the straight line from start to goal, open at the top
    cov, follower, pose = CoverageMap(10, 10), PathFollower(), Pose(2.0, 3.0, 0.0)
    goal, t = (8.0, 3.0), 0.0
    while t < 120.0 and not follower.reached(pose, goal):
        cmd = follower.command(t, pose, goal, _echo(pose, wall), cov)
        assert cmd is not None
        pose, t = _walk(pose, cmd, 0.1, wall), t + 0.1
    assert follower.reached(pose, goal)
    assert cov.blocked[cov.cell_of(5.2, 3.0)]  # the ranger put the wall on the map


def test_follower_reports_an_unreachable_goal_and_backs_off_when_too_close() -> None:
    cov = CoverageMap(10, 10)
    cov.blocked[:, 10] = True  # a closed wall at x = 5 m
    follower = PathFollower()
    assert follower.command(0.0, Pose(2.0, 3.0, 0.0), (8.0, 3.0), None, cov) is None
    backing = follower.command(0.0, Pose(2.0, 3.0, 0.0), (1.0, 3.0), 0.2, cov)
    assert backing is not None and backing.vx_m_s < 0


def test_a_goal_in_rubble_is_not_walked_at_blindly_from_the_nearest_cell_to_it() -> None:
    # The robot already stands on the cell nearest the goal that the rubble leaves open: its path
    # was empty, and it walked at cruise speed along the site's x axis, whichever way it faced.
    cov = CoverageMap(10, 10)
    cov.blocked[9:12, 11:14] = True  # rubble round the goal at (6.25, 5.25), 1.5 m north of the robot
    goal = (6.25, 5.25)
    facing_east = PathFollower().command(0.0, Pose(6.25, 3.75, 0.1), goal, None, cov)
    assert facing_east is not None and facing_east.vx_m_s == 0.0  # turns north first
    for yaw in (0.1, 2.0, -2.5):  # on the open cell next to the rubble
        cmd = PathFollower().command(0.0, Pose(6.25, 4.25, yaw), goal, None, cov)
        assert cmd is None  # no way nearer is known: the driver picks another goal


def test_a_walk_to_a_goal_in_rubble_ends_at_the_nearest_open_cell_instead_of_circling_it() -> None:
    # The path stops on the open cell nearest the goal; steered on at that last waypoint, the robot
    # dithered round it, 2 m from the goal, until the driver's 45 s timeout.
    cov = CoverageMap(10, 10)
    cov.blocked[9:14, 11:16] = True  # rubble over x 5.5-8 m, y 4.5-7 m
    goal, follower, pose, t = (6.75, 5.75), PathFollower(), Pose(1.0, 1.0, 0.0), 0.0
    while (cmd := follower.command(t, pose, goal, None, cov)) is not None and t < 30.0:
        pose, t = _walk(pose, cmd, 0.1, (99.0, 99.0, 99.0, 99.0)), t + 0.1
    assert cmd is None and t < 15.0  # about 10 s of walking, then: no way nearer is known
    assert not follower.reached(pose, goal)
    assert math.dist((pose.x_m, pose.y_m), (6.75, 3.75)) < 0.5  # stopped on the open cell by the rubble


def test_echo_is_put_on_the_map_only_when_near_enough_to_place() -> None:
    cov, cfg = CoverageMap(10, 10), FollowConfig()
    assert mark_echo(cov, Pose(2.0, 2.0, 0.0), 1.0, cfg)
    assert cov.blocked[cov.cell_of(2.0 + 1.0 + cfg.ranger_ahead_m + 0.25, 2.0)]
    assert not mark_echo(cov, Pose(2.0, 2.0, 0.0), 3.5, cfg)
    assert not mark_echo(cov, Pose(2.0, 2.0, 0.0), None, cfg)


def test_farthest_point_never_picks_ground_it_cannot_reach() -> None:
    cov = CoverageMap(20, 20, cell_m=0.5)
    cov.blocked[:, 20] = True  # a closed wall at x = 10 m: the east half cannot be reached
    cov.seen[:, :18] = True
    goal = FarthestPointPlanner(stop_fraction=0.99, travel_weight=0.0).next_goal((1.0, 1.0), cov)
    assert goal is not None and goal[0] < 10.0


def test_driver_skips_cut_off_goals_and_finishes_when_the_planner_does() -> None:
    cov = CoverageMap(10, 10)
    cov.blocked[:, 10] = True
    cov.seen[:, :10] = True  # the west is seen; only the cut-off east is left
    config = DriverConfig(rubble_resets=0)
    driver = SearchDriver(FarthestPointPlanner(stop_fraction=0.99), PathFollower(), config)
    assert driver.command(0.0, Pose(2.0, 3.0, 0.0), None, cov) is None  # nothing reachable is left
    assert driver.cut_off == cov.fraction_seen()  # ended with ground left, not covered: it says so
    cov.seen[:, :] = False
    cmd = driver.command(1.0, Pose(2.0, 3.0, 0.0), None, cov)
    assert cmd is not None and driver.goal is not None and driver.goal[0] < 5.0


def test_driver_forgets_rubble_that_walls_it_in_before_the_site_is_covered() -> None:
    cov = CoverageMap(10, 10)
    cov.blocked[:, 10] = True  # a wall the ranger may have drawn from drifting echoes
    cov.seen[:, :10] = True
    driver = SearchDriver(
        FarthestPointPlanner(stop_fraction=0.99), PathFollower(), DriverConfig(rubble_resets=1)
    )
    cmd = driver.command(0.0, Pose(2.0, 3.0, 0.0), None, cov)
    assert cmd is not None and driver.goal is not None and driver.goal[0] > 5.0  # heads east after all
    assert not cov.blocked.any()
    cov.blocked[:, 10] = True  # the wall is real: found again, and no reset is left
    driver.drop_goal()
    assert driver.command(1.0, Pose(2.0, 3.0, 0.0), None, cov) is None


def test_a_reset_that_led_to_new_ground_earns_a_fresh_count_and_fruitless_ones_end_the_search() -> None:
    cov = CoverageMap(10, 10)
    driver = SearchDriver(
        FarthestPointPlanner(stop_fraction=0.99), PathFollower(), DriverConfig(rubble_resets=1)
    )
    here = Pose(2.0, 3.0, 0.0)
    for column in range(10, 14):  # walled in again and again, but each time after seeing more
        cov.seen[:, :column] = True
        cov.blocked[:, column] = True
        driver.drop_goal()
        assert driver.command(float(column), here, None, cov) is not None and not cov.blocked.any()
    cov.blocked[:, 13] = True  # walled in again by the same wall, and nothing new seen since
    driver.drop_goal()
    assert driver.command(20.0, here, None, cov) is None and driver.cut_off == cov.fraction_seen()


def test_follower_held_by_the_site_wall_gives_up_the_waypoint_behind_it() -> None:
    """Robot-2's last eight minutes in a scenario run, as its track and the scene show them: rubble
    mapped east of x = 18.5 m from y = 1 m up, so every path west runs along the grid's edge row,
    first to (21.75, 0.25); walking there, the robot came to (22.08, 0.89) facing the south wall
    0.6 m ahead. The echo stopped forward motion but fell outside the map, so nothing was marked
    and no plan changed; turned straight at the waypoint, the robot asked for nothing, and not
    walking, the stuck check never fired. Paths to goals west of the rubble all begin with that
    waypoint, so the new goals that 45 s timeouts gave changed nothing."""
    cov = CoverageMap(30, 30)
    cov.blocked[2:9, 37:43] = True
    follower, pose = PathFollower(), Pose(22.08, 0.89, -2.06)
    commands = []
    for tick in range(600):  # a minute standing there, the goal changing every 20 s
        goal = ((17.25, 0.75), (16.25, 0.25), (10.25, 0.75))[tick // 200]
        cmd = follower.command(0.1 * tick, pose, goal, 0.6, cov)
        assert cmd is not None
        commands.append(cmd)
    assert commands[0].vx_m_s == 0.0 and abs(commands[0].yaw_rate_rad_s) < 0.05  # the hold
    assert any(c.vx_m_s < 0 for c in commands[:50])  # within 5 s: marked and backing off
    assert cov.blocked[cov.cell_of(21.8, 0.36)]  # the ground ahead, 0.6 m, marked: the way is shut
    assert any(abs(c.yaw_rate_rad_s) > 0.5 for c in commands)  # turning to a way round


def _site_echo(pose: Pose, size: tuple[float, float], box: tuple[float, float, float, float]) -> float | None:
    """The ranger's three rays (centre and +-10 degrees) against the site's walls and one rubble box."""
    hits = []
    for side in (0.0, math.radians(10.0), -math.radians(10.0)):
        c, s = math.cos(pose.yaw_rad + side), math.sin(pose.yaw_rad + side)
        for k in range(1, 40):
            x, y = pose.x_m + (0.33 + 0.1 * k) * c, pose.y_m + (0.33 + 0.1 * k) * s
            outside = not (0.0 < x < size[0] and 0.0 < y < size[1])
            if outside or (box[0] <= x <= box[2] and box[1] <= y <= box[3]):
                hits.append(0.1 * k)
                break
    return min(hits) if hits else None


def _site_walk(pose: Pose, cmd: VelocityCommand, dt: float, size: tuple[float, float]) -> Pose:
    moved = _walk(pose, cmd, dt, (-1.0, -1.0, -1.0, -1.0))
    inside = 0.3 < moved.x_m < size[0] - 0.3 and 0.3 < moved.y_m < size[1] - 0.3
    return moved if inside else Pose(pose.x_m, pose.y_m, moved.yaw_rad)


def test_follower_reaches_a_goal_by_the_site_wall_it_was_held_away_from() -> None:
    """The same hold, driven: the run's rubble and wall shifted west; the goal's cell is marked on
    the way, so the path ends at the free cell beside it; 0.2 m short of that cell the wall's echo
    holds the robot, 0.84 m from the goal (0.8 is reached). It stood there; now it backs off and
    comes at the goal from another side."""
    size, rubble = (12.0, 8.0), (6.73, 1.48, 9.03, 4.14)  # the run's rubble and wall, shifted west
    cov = CoverageMap(*size)
    cov.blocked[2:9, 13:19] = True  # the rubble as the ranger had mapped it: the edge row is left open
    follower, pose, goal = PathFollower(), Pose(11.0, 2.2, -2.7), (1.0, 0.75)
    t, moved_at, last = 0.0, 0.0, (pose.x_m, pose.y_m)
    while t < 120.0 and not follower.reached(pose, goal):
        cmd = follower.command(t, pose, goal, _site_echo(pose, size, rubble), cov)
        assert cmd is not None
        pose, t = _site_walk(pose, cmd, 0.1, size), t + 0.1
        if math.dist(last, (pose.x_m, pose.y_m)) > 0.3:
            moved_at, last = t, (pose.x_m, pose.y_m)
        assert t - moved_at < 20.0, f"standing at ({pose.x_m:.2f}, {pose.y_m:.2f}) since t = {moved_at:.1f} s"
    assert follower.reached(pose, goal)


def _corridor_by_the_wall() -> CoverageMap:
    """Robot-3 in a scenario run: in a 1.7 m corridor between the site's west wall and rubble, where
    one echo drifted onto the wall side closes the corridor on the map once both are grown by the
    robot's radius (a cell each side), though 1 m of it is open."""
    cov = CoverageMap(10, 10)
    cov.blocked[0:16, 3] = True  # the rubble east of the corridor, x = 1.5-2 m, from y = 0 to 8 m
    cov.blocked[8, 0] = True  # the drifted echo, against the wall at y = 4 m
    return cov


def test_a_way_only_the_robots_margin_closes_is_walked_all_the_same() -> None:
    cov, follower = _corridor_by_the_wall(), PathFollower()
    assert inflate(cov.blocked, FollowConfig().robot_radius_cells)[8, :3].all()  # shut on the grown map
    cmd = follower.command(0.0, Pose(0.75, 2.0, math.pi / 2), (0.75, 9.0), None, cov)
    assert cmd is not None and cmd.vx_m_s > 0  # on its way north up the corridor
    assert all(x < 1.5 for x, y in follower.waypoints if y < 8.0)  # in it, not through the rubble


def test_the_robots_margin_is_kept_wherever_a_way_with_it_is_known() -> None:
    cov = CoverageMap(10, 10)
    cov.blocked[0:14, 10] = True  # a wall at x = 5 m, open above y = 7 m ...
    cov.blocked[3:5, 10] = False  # ... with a 1 m gap at y = 1.5-2.5 m the margin closes
    follower = PathFollower()
    assert follower.command(0.0, Pose(2.0, 2.0, 0.0), (8.0, 2.0), None, cov) is not None
    assert max(y for _x, y in follower.waypoints) > 7.0  # round the top, not through the gap
    cov.blocked[14:, 10] = True  # the top closed too: the gap is the only way
    assert follower.command(1.0, Pose(2.0, 2.0, 0.0), (8.0, 2.0), None, cov) is not None
    assert max(y for _x, y in follower.waypoints) < 3.0


def test_a_search_in_such_a_corridor_goes_on_without_forgetting_the_rubble() -> None:
    cov = _corridor_by_the_wall()
    cov.seen[:8, :3] = True  # the corridor's south end is seen; the rest of the site is not
    mapped = cov.blocked.copy()
    driver = SearchDriver(FarthestPointPlanner(stop_fraction=0.99), PathFollower(), DriverConfig())
    cmd = driver.command(0.0, Pose(0.75, 2.0, math.pi / 2), None, cov)
    assert cmd is not None and driver.goal is not None and driver.cut_off is None
    assert (cov.blocked == mapped).all()  # no reset: the rubble on the map is kept
