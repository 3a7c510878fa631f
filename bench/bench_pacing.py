"""People reached when the agent processes fewer frames than the camera gives (control/pace.py).

A loaded CPU makes the agent loop slower than the camera; the world goes on meanwhile. Here the
rendered world runs in lockstep at a lower camera rate, which is exactly that: the agent sees a
frame every 1/hz s of simulated time and the body moves on its last command in between. One robot
searches small seeded scenes (10 x 10 m, three people, two rubble piles) with BlazePose, with the
search paced by the frame rate and without (limits so large they never bind), for at most
``SIM_LIMIT_S`` of simulated time. ``ARTEMIS_BENCH_QUICK=1`` runs two scenes instead of six.
"""

import itertools
import math
import os
import threading
import time
from typing import Any

from artemis_robot.backend.sim import LockstepSimBackend
from artemis_robot.control.pace import PaceConfig
from artemis_robot.localisation.dead_reckoning import Pose
from artemis_robot.mission.agent import AgentConfig, SearchMission
from artemis_robot.mission.location_report import LocationOnlyHandler
from artemis_robot.perception.detector import PersonDetector
from artemis_robot.search.coverage import CoverageMap
from artemis_robot.search.planners import FarthestPointPlanner
from artemis_sim.mjcf import RobotStart
from artemis_sim.scene import generate_scene
from artemis_sim.world import World

SIM_LIMIT_S = 180.0
FRAME_RATES_HZ = (15.0, 4.0, 2.0)
UNPACED = PaceConfig(turn_per_scan_fov=1e9, travel_per_scan_m=1e9)
START = Pose(1.0, 1.0, 0.7)


def search(seed: int, hz: float, pace: PaceConfig) -> dict[str, Any]:
    """One search; a new detector each time, since the order its search regions take turns in
    carries over from one search to the next and would make paced and unpaced runs differ."""
    scene = generate_scene(seed, 3, width_m=10, height_m=10, rubble=2)
    detector = PersonDetector()
    world = World(scene, [RobotStart("r1", START.x_m, START.y_m, START.yaw_rad)], seed=1)
    seq = itertools.count()
    mission = SearchMission(
        LockstepSimBackend(world, "r1", camera_hz=hz),
        FarthestPointPlanner(stop_fraction=0.95),
        detector,
        LocationOnlyHandler("bench", "r1"),
        CoverageMap(scene.width_m, scene.height_m),
        ("bench", "r1"),
        lambda message: None,
        lambda: next(seq),
        start=START,
        config=AgentConfig(max_duration_s=SIM_LIMIT_S, pace=pace),
    )
    try:
        mission.run(threading.Event())
        people = {(v.x_m, v.y_m) for v in scene.victims}
        reached = {min(people, key=lambda p: math.dist(p, f.position)) for f in mission.found}
        return {
            "people_reached": len(reached),
            "sim_s": round(world.time_s, 1),
            "covered": round(mission.coverage.fraction_seen(), 2),
            "slowed_ticks": f"{mission.paced_ticks}/{mission.search_ticks}",
        }
    finally:
        detector.close()
        world.close()


def _summary(runs: list[dict[str, Any]]) -> dict[str, Any]:
    return {
        "people_reached": f"{sum(r['people_reached'] for r in runs)}/{3 * len(runs)}",
        "sim_s_mean": round(sum(r["sim_s"] for r in runs) / len(runs), 1),
        "runs": runs,
    }


def run() -> dict[str, Any]:
    seeds = range(3, 5) if os.environ.get("ARTEMIS_BENCH_QUICK") == "1" else range(3, 9)
    figures: dict[str, Any] = {"sim_limit_s": SIM_LIMIT_S, "scenes": len(seeds)}
    began = time.perf_counter()
    for hz in FRAME_RATES_HZ:
        cases = {"paced": PaceConfig(), "unpaced": UNPACED}
        figures[f"{hz:g}_frames_per_s"] = {
            name: _summary([search(seed, hz, pace) for seed in seeds]) for name, pace in cases.items()
        }
    figures["wall_s"] = round(time.perf_counter() - began, 1)
    return figures
