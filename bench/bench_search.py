"""Search strategies over 20 seeded 40x40 m scenes, fast mode (issue #6).

Rendering + BlazePose for every scene would take hours on this CPU, so each robot here is a
kinematic body among the scene's rubble (the same planners, coverage map and walking controller as
the agent, a ray-cast ranger) and a person in the camera's field of view is detected with the
probability measured on rendered frames by bench_detection (bench-results/detection_model.json,
recall vs distance and posture), used identically for every strategy. A detected person is walked
to; arrival counts as found.

Figures per strategy: median time to find all (s, scenes where all were found), median time to the
first level-1/2 victim (needs records bound to the scene; null when scenes carry none), coverage at
2, 5 and 10 min, share of victims missed within 15 min.
"""

import itertools
import json
import math
import random
import statistics
from pathlib import Path
from typing import Any

from artemis_robot.backend.base import VelocityCommand
from artemis_robot.localisation.dead_reckoning import Pose
from artemis_robot.navigation.goto import Goto
from artemis_robot.search.coverage import CoverageMap
from artemis_robot.search.planners import FarthestPointPlanner, Planner, RandomWalkPlanner, SweepPlanner
from artemis_sim.mjcf import RANGE_MAX_M, horizontal_fov_rad
from artemis_sim.scene import Scene, SceneVictim, generate_scene

RESULTS = Path(__file__).resolve().parent.parent / "bench-results"
DT, LIMIT_S, SEE_M = 0.25, 900.0, 5.0
FOV = horizontal_fov_rad()
# Used only when bench_detection has not run yet: its measured table is the real input.
_FALLBACK = {
    "standing": {"1.5": 1.0, "5": 0.5, "9": 0.0},
    "sitting": {"1.5": 1.0, "5": 0.5, "9": 0.0},
    "lying": {"1.5": 1.0, "5": 0.5, "9": 0.0},
}


def detection_model() -> tuple[dict[str, list[tuple[float, float]]], str]:
    path = RESULTS / "detection_model.json"
    table, source = (json.loads(path.read_text()), str(path)) if path.exists() else (_FALLBACK, "fallback")
    return {p: sorted((float(d), float(r)) for d, r in row.items()) for p, row in table.items()}, source


def p_detect(model: dict[str, list[tuple[float, float]]], posture: str, distance: float) -> float:
    points = model[posture]
    if distance <= points[0][0]:
        return points[0][1]
    for (d0, r0), (d1, r1) in itertools_pairs(points):
        if d0 <= distance <= d1:
            return r0 + (r1 - r0) * (distance - d0) / (d1 - d0)
    return 0.0


def itertools_pairs(
    points: list[tuple[float, float]],
) -> list[tuple[tuple[float, float], tuple[float, float]]]:
    return list(itertools.pairwise(points))


def ray_range(scene: Scene, x: float, y: float, yaw: float) -> float | None:
    c, s = math.cos(yaw), math.sin(yaw)
    for k in range(1, int(RANGE_MAX_M / 0.1)):
        px, py = x + (0.33 + 0.1 * k) * c, y + (0.33 + 0.1 * k) * s
        outside = not (0 < px < scene.width_m and 0 < py < scene.height_m)
        if outside or any(b.contains(px, py) for b in scene.rubble):
            return 0.1 * k
    return None


def blocked(scene: Scene, x: float, y: float) -> bool:
    inside = 0.3 < x < scene.width_m - 0.3 and 0.3 < y < scene.height_m - 0.3
    return not inside or any(b.contains(x, y, margin=0.3) for b in scene.rubble)


def visible(victim: SceneVictim, pose: Pose) -> float | None:
    d = math.hypot(victim.x_m - pose.x_m, victim.y_m - pose.y_m)
    bearing = math.remainder(
        math.atan2(victim.y_m - pose.y_m, victim.x_m - pose.x_m) - pose.yaw_rad, math.tau
    )
    return d if abs(bearing) <= FOV / 2 else None


def simulate(
    scene: Scene, planner: Planner, model: dict[str, list[tuple[float, float]]], seed: int
) -> dict[str, Any]:
    rng = random.Random(seed)
    pose, goto, cov = Pose(1.0, 1.0, 0.785), Goto(), CoverageMap(scene.width_m, scene.height_m)
    found: dict[str, float] = {}
    goal: tuple[float, float] | None = None
    target: SceneVictim | None = None
    coverage_at: dict[str, float] = {}
    t, since = 0.0, 0.0  # since: when the current goal or target was chosen (the agent's timeouts)
    while t < LIMIT_S and len(found) < len(scene.victims):
        cov.mark_footprint((pose.x_m, pose.y_m, pose.yaw_rad), FOV, SEE_M)
        for mark in (120, 300, 600):
            if t >= mark and f"{mark}" not in coverage_at:
                coverage_at[f"{mark}"] = round(cov.fraction_seen(), 3)
        rng_m = ray_range(scene, pose.x_m, pose.y_m, pose.yaw_rad)
        if target is None:
            for v in scene.victims:
                d = visible(v, pose)
                if (
                    v.victim_id not in found
                    and d is not None
                    and rng.random() < p_detect(model, v.posture, d)
                ):
                    target, since = v, t
                    break
        if target is not None and t - since > 30.0:
            target = None  # given up, as the agent's approach does when it cannot get there
        if target is not None:
            aim = (target.x_m, target.y_m)
            if math.dist(aim, (pose.x_m, pose.y_m)) < 1.4:
                found[target.victim_id], target, goal = t, None, None
                continue
            cmd = goto.command(t, pose, aim, None if (rng_m or 9) > 1.5 else rng_m)
        else:
            late = goal is not None and t - since > 45.0
            if late and goal is not None and (cell := cov.cell_of(*goal)) is not None:
                cov.blocked[cell] = True
            seen = goal is not None and planner.name == "fps" and bool(cov.seen[cov.cell_of(*goal) or (0, 0)])
            if goal is None or late or seen or goto.reached(pose, goal):
                goal, since = planner.next_goal((pose.x_m, pose.y_m), cov), t
                if goal is None:
                    break
            cmd = goto.command(t, pose, goal, rng_m)
        pose = move(scene, pose, cmd)
        t += DT
    return {"found": found, "t_end": t, "coverage_at": coverage_at}


def move(scene: Scene, pose: Pose, cmd: VelocityCommand) -> Pose:
    yaw = math.remainder(pose.yaw_rad + cmd.yaw_rate_rad_s * DT, math.tau)
    c, s = math.cos(yaw), math.sin(yaw)
    x = pose.x_m + (c * cmd.vx_m_s - s * cmd.vy_m_s) * DT
    y = pose.y_m + (s * cmd.vx_m_s + c * cmd.vy_m_s) * DT
    return Pose(pose.x_m, pose.y_m, yaw) if blocked(scene, x, y) else Pose(x, y, yaw)


def planners(scene: Scene, seed: int) -> list[Planner]:
    return [
        FarthestPointPlanner(stop_fraction=0.95),
        SweepPlanner(scene.width_m, scene.height_m, lane_m=8.0, stop_fraction=0.95),
        RandomWalkPlanner(scene.width_m, scene.height_m, seed=seed, stop_fraction=0.95),
    ]


def run() -> dict[str, Any]:
    model, source = detection_model()
    per: dict[str, list[dict[str, Any]]] = {"fps": [], "sweep": [], "random": []}
    victims_total = 0
    for seed in range(20):
        scene = generate_scene(100 + seed, 8, rubble=25)
        victims_total += len(scene.victims)
        for planner in planners(scene, seed):
            per[planner.name].append(simulate(scene, planner, model, seed))
    figures: dict[str, Any] = {"detection_model": source, "scenes": 20, "victims": victims_total}
    for name, runs in per.items():
        all_found = [max(r["found"].values()) for r in runs if len(r["found"]) == 8]
        figures[name] = {
            "scenes_all_found": len(all_found),
            "median_time_to_find_all_s": round(statistics.median(all_found), 1) if all_found else None,
            "median_time_to_first_found_s": round(
                statistics.median([min(r["found"].values()) for r in runs if r["found"]]), 1
            ),
            "time_to_first_level_1_2_s": None,  # the scenes carry no bound records yet
            "missed_share": round(1 - sum(len(r["found"]) for r in runs) / victims_total, 3),
            "median_coverage_at_s": {
                k: statistics.median([r["coverage_at"].get(k, 1.0) for r in runs])
                for k in ("120", "300", "600")
            },
        }
    return figures


if __name__ == "__main__":
    print(json.dumps(run(), indent=2))
