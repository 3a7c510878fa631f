import math
import os
import subprocess
import sys

import numpy as np
import pytest

from artemis_robot.search.coverage import CoverageMap
from artemis_robot.search.planners import FarthestPointPlanner, RandomWalkPlanner, SweepPlanner


def test_footprint_marks_only_the_sector_in_front() -> None:
    cov = CoverageMap(20, 20, cell_m=0.5)
    new = cov.mark_footprint((10.0, 10.0, 0.0), math.radians(60), 5.0)
    assert new > 0
    assert cov.seen[cov.cell_of(13.0, 10.0)]  # ahead
    assert not cov.seen[cov.cell_of(7.0, 10.0)]  # behind
    assert not cov.seen[cov.cell_of(16.0, 10.0)]  # beyond reach
    assert not cov.seen[cov.cell_of(12.0, 13.0)]  # outside the field of view
    assert cov.mark_footprint((10.0, 10.0, 0.0), math.radians(60), 5.0) == 0  # nothing new twice


def test_fraction_ignores_rubble_and_rejects_bad_sizes() -> None:
    cov = CoverageMap(2, 2, cell_m=1.0)
    cov.mark_blocked(0.5, 0.5)
    cov.seen[0, 1] = True
    assert cov.fraction_seen() == pytest.approx(1 / 3)
    with pytest.raises(ValueError, match="cell_m"):
        CoverageMap(2, 2, cell_m=0)


def test_pure_farthest_point_goes_to_the_ground_farthest_from_what_was_seen() -> None:
    cov = CoverageMap(20, 20, cell_m=0.5)
    cov.seen[:, :10] = True  # the western 5 m are seen
    goal = FarthestPointPlanner(stop_fraction=0.99, travel_weight=0.0).next_goal((1.0, 1.0), cov)
    assert goal is not None and goal[0] > 19.0  # the far east edge


def test_farthest_point_sampling_covers_the_site_and_stops_at_the_fraction() -> None:
    cov = CoverageMap(20, 20, cell_m=0.5)
    planner = FarthestPointPlanner(stop_fraction=0.9, travel_weight=0.5)
    here, goals = (1.0, 1.0), 0
    while (goal := planner.next_goal(here, cov)) is not None:
        goals += 1
        assert not cov.seen[cov.cell_of(*goal)]  # always unexplored ground
        for heading in np.linspace(-math.pi, math.pi, 8, endpoint=False):  # look around at the goal
            cov.mark_footprint((*goal, float(heading)), math.radians(72), 5.0)
        here = goal
        assert goals < 100
    assert cov.fraction_seen() >= 0.9 and goals >= 3


def test_sweep_visits_lanes_in_boustrophedon_order() -> None:
    planner = SweepPlanner(20, 20, lane_m=8, stop_fraction=1.0)
    cov = CoverageMap(20, 20)
    goals = [planner.next_goal((0, 0), cov) for _ in range(6)]
    assert goals[:4] == [(4.0, 4.0), (16.0, 4.0), (16.0, 12.0), (4.0, 12.0)]
    assert goals[-1] is not None


def test_random_walk_is_seeded_and_stays_inside() -> None:
    cov = CoverageMap(10, 10)
    a = [RandomWalkPlanner(10, 10, seed=4).next_goal((5, 5), cov) for _ in range(3)]
    b = RandomWalkPlanner(10, 10, seed=4)
    assert a[0] == b.next_goal((5, 5), cov)
    for goal in a:
        assert goal is not None and 0 < goal[0] < 10 and 0 < goal[1] < 10


def test_a_robots_random_walk_seed_is_the_same_in_every_process() -> None:
    # str hashes are salted per process; run the seed under two different salts.
    code = "from artemis_robot.mission.search_runner import planner_seed; print(planner_seed('robot-2'))"
    seeds = {
        subprocess.run(
            [sys.executable, "-c", code],
            env={**os.environ, "PYTHONHASHSEED": salt},
            capture_output=True,
            text=True,
            check=True,
            timeout=60,
        ).stdout.strip()
        for salt in ("1", "2")
    }
    assert len(seeds) == 1
