"""Search strategies over 20 seeded 40x40 m scenes, fast mode (issue #6).

Rendering + BlazePose for every scene would take hours on this CPU, so each robot here is a
kinematic body among the scene's rubble (the same planners, coverage map, path follower and echo
mapping as the agent, a ray-cast ranger cone) and a person in the camera's field of view and line
of sight (rubble hides people) is detected with the per-frame probability measured on rendered
frames by bench_detection (bench-results/detection_model.json, recall vs distance and posture),
used identically for every strategy. A detected person is walked to along the grid path; arrival
within 1.4 m counts as found; a person not reached within 30 s is given up (the agent's lost rule).

Figures per strategy: median time to find all over the 20 scenes (a scene where someone was missed
within the 15 min limit counts as longer than the limit), the per-scene times, median time to the
first level-1/2 victim (victims are bound to NHAMCS 2020 records when the data is readable here),
coverage at 2, 5 and 10 min, share of victims missed; and in how many scenes FPS found everyone
sooner than each baseline. How steadily each strategy holds its goals: goals chosen per minute of
search, the median time from one goal to the next, and the share of search ticks spent turning on
the spot (FPS goals once flipped sides every half second: search/goal_region.py).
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
from artemis_robot.navigation.follow import PathFollower
from artemis_robot.search.coverage import CoverageMap
from artemis_robot.search.driver import SearchDriver
from artemis_robot.search.planners import FarthestPointPlanner, Planner, RandomWalkPlanner, SweepPlanner
from artemis_sim.mjcf import RANGE_CONE_DEG, RANGE_MAX_M, horizontal_fov_rad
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


def _ray(scene: Scene, x: float, y: float, yaw: float) -> float | None:
    c, s = math.cos(yaw), math.sin(yaw)
    for k in range(1, int(RANGE_MAX_M / 0.1)):
        px, py = x + (0.33 + 0.1 * k) * c, y + (0.33 + 0.1 * k) * s
        outside = not (0 < px < scene.width_m and 0 < py < scene.height_m)
        if outside or any(b.contains(px, py) for b in scene.rubble):
            return 0.1 * k
    return None


def ray_range(scene: Scene, x: float, y: float, yaw: float) -> float | None:
    """The nearest echo of the ranger's three rays (centre and +-10 degrees), as in the world."""
    cone = math.radians(RANGE_CONE_DEG)
    hits = [r for d in (0.0, cone, -cone) if (r := _ray(scene, x, y, yaw + d)) is not None]
    return min(hits) if hits else None


def blocked(scene: Scene, x: float, y: float) -> bool:
    inside = 0.3 < x < scene.width_m - 0.3 and 0.3 < y < scene.height_m - 0.3
    return not inside or any(b.contains(x, y, margin=0.3) for b in scene.rubble)


def in_sight(scene: Scene, pose: Pose, x: float, y: float) -> bool:
    """No rubble box (all are taller than the 0.5 m camera) between the camera and (x, y)."""
    d = math.hypot(x - pose.x_m, y - pose.y_m)
    for k in range(1, max(2, int(d / 0.2))):
        f = k * 0.2 / d
        if any(
            b.contains(pose.x_m + f * (x - pose.x_m), pose.y_m + f * (y - pose.y_m)) for b in scene.rubble
        ):
            return False
    return True


def visible(scene: Scene, victim: SceneVictim, pose: Pose) -> float | None:
    d = math.hypot(victim.x_m - pose.x_m, victim.y_m - pose.y_m)
    bearing = math.remainder(
        math.atan2(victim.y_m - pose.y_m, victim.x_m - pose.x_m) - pose.yaw_rad, math.tau
    )
    if abs(bearing) > FOV / 2 or d > 12.0 or not in_sight(scene, pose, victim.x_m, victim.y_m):
        return None
    return d


class Run:
    """One robot's search of one scene with one planner."""

    def __init__(
        self, scene: Scene, planner: Planner, model: dict[str, list[tuple[float, float]]], seed: int
    ):
        self.scene, self.planner, self.model = scene, planner, model
        self.rng = random.Random(seed)
        self.pose, self.follower = Pose(1.0, 1.0, 0.785), PathFollower()
        self.cov = CoverageMap(scene.width_m, scene.height_m)
        self.found: dict[str, float] = {}
        self.driver = SearchDriver(planner, self.follower)
        self.target: SceneVictim | None = None
        self.coverage_at: dict[str, float] = {}
        self.t, self.since = 0.0, 0.0  # since: when the current goal or target was chosen
        self.goal_times: list[float] = []  # when each goal was chosen
        self.search_ticks, self.turning_ticks = 0, 0

    def detect(self) -> None:
        for v in self.scene.victims:
            if v.victim_id in self.found:
                continue
            d = visible(self.scene, v, self.pose)
            if d is not None and self.rng.random() < p_detect(self.model, v.posture, d):
                self.target, self.since = v, self.t
                return

    def approach(self, rng_m: float | None) -> VelocityCommand | None:
        assert self.target is not None
        aim = (self.target.x_m, self.target.y_m)
        if math.dist(aim, (self.pose.x_m, self.pose.y_m)) < 1.4:
            self.found[self.target.victim_id], self.target = self.t, None
            self.driver.drop_goal()
            return VelocityCommand(0.0, 0.0, 0.0)
        cmd = self.follower.command(self.t, self.pose, aim, rng_m, self.cov)
        if cmd is None or self.t - self.since > 30.0:
            self.target = None  # given up, as the agent's approach does when it cannot get there
        return cmd

    def search(self, rng_m: float | None) -> VelocityCommand | None:
        before = self.driver.goal
        cmd = self.driver.command(self.t, self.pose, rng_m, self.cov)
        if self.driver.goal is not None and self.driver.goal != before:
            self.goal_times.append(self.t)
        if cmd is not None:
            self.search_ticks += 1
            self.turning_ticks += abs(cmd.vx_m_s) < 0.05
        return cmd

    def tick(self) -> bool:
        """One step; False when the planner has nothing left to search."""
        self.cov.mark_footprint((self.pose.x_m, self.pose.y_m, self.pose.yaw_rad), FOV, SEE_M)
        for mark in (120, 300, 600):
            if self.t >= mark and f"{mark}" not in self.coverage_at:
                self.coverage_at[f"{mark}"] = round(self.cov.fraction_seen(), 3)
        rng_m = ray_range(self.scene, self.pose.x_m, self.pose.y_m, self.pose.yaw_rad)
        if self.target is None:
            self.detect()
        cmd = self.approach(rng_m) if self.target is not None else None
        if cmd is None and self.target is None:
            cmd = self.search(rng_m)
            if cmd is None:
                return False
        if cmd is not None:
            self.pose = move(self.scene, self.pose, cmd)
        self.t += DT
        return True


def simulate(
    scene: Scene, planner: Planner, model: dict[str, list[tuple[float, float]]], seed: int
) -> dict[str, Any]:
    run = Run(scene, planner, model, seed)
    while run.t < LIMIT_S and len(run.found) < len(scene.victims) and run.tick():
        pass
    for mark in ("120", "300", "600"):  # a robot that stopped early keeps the coverage it ended with
        run.coverage_at.setdefault(mark, round(run.cov.fraction_seen(), 3))
    return {
        "found": run.found,
        "t_end": run.t,
        "coverage_at": run.coverage_at,
        "goal_times": run.goal_times,
        "search_ticks": run.search_ticks,
        "turning_ticks": run.turning_ticks,
    }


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


def scenes() -> tuple[list[Scene], str]:
    """The 20 seeded scenes, bound to NHAMCS 2020 records when the data can be read here."""
    generated = [generate_scene(100 + seed, 8, rubble=25) for seed in range(20)]
    try:
        from artemis_sim.records import RecordsUnavailableError, bind_records
    except ImportError:
        return generated, "none (artemis_sim.records not importable)"
    try:
        return [bind_records(scene, "nhamcs2020") for scene in generated], "nhamcs2020"
    except RecordsUnavailableError as exc:
        return generated, f"none ({exc})"


def time_to_find_all(run: dict[str, Any], victims: int) -> float:
    return max(run["found"].values()) if len(run["found"]) == victims else math.inf


def first_urgent(run: dict[str, Any], scene: Scene) -> float | None:
    urgent = {v.victim_id for v in scene.victims if v.record is not None and v.record.acuity <= 2}
    times = [t for vid, t in run["found"].items() if vid in urgent]
    return min(times) if times else None


def censored_median(times: list[float]) -> float | str:
    """Unfinished scenes count as longer than the limit. A median that rests on one is known only to
    exceed the median with them at the limit: of 500 s and one unfinished, more than 700 s, not 900."""
    bound = statistics.median([min(t, LIMIT_S) for t in times])
    return round(bound, 1) if math.isfinite(statistics.median(times)) else f"> {bound:.0f}"


def summary(runs: list[dict[str, Any]], sites: list[Scene]) -> dict[str, Any]:
    victims_total = sum(len(s.victims) for s in sites)
    all_times = [time_to_find_all(r, len(s.victims)) for r, s in zip(runs, sites, strict=True)]
    finished = [t for t in all_times if math.isfinite(t)]
    urgent = [u for r, s in zip(runs, sites, strict=True) if (u := first_urgent(r, s)) is not None]
    firsts = [min(r["found"].values()) for r in runs if r["found"]]
    return {
        "scenes_all_found": len(finished),
        "median_time_to_find_all_s": censored_median(all_times),
        "median_time_to_find_all_where_found_s": round(statistics.median(finished), 1) if finished else None,
        "time_to_find_all_s_per_scene": [round(t, 1) if math.isfinite(t) else None for t in all_times],
        # Over the scenes where anyone was found (counted beside it): none found is no time at all.
        "median_time_to_first_found_s": round(statistics.median(firsts), 1) if firsts else None,
        "scenes_with_a_find": len(firsts),
        "median_time_to_first_level_1_2_s": round(statistics.median(urgent), 1) if urgent else None,
        "scenes_with_a_level_1_2_found": len(urgent),
        "missed_share": round(1 - sum(len(r["found"]) for r in runs) / victims_total, 3),
        "median_coverage_at_s": {
            k: statistics.median([r["coverage_at"][k] for r in runs]) for k in ("120", "300", "600")
        },
        **goal_steadiness(runs),
    }


def goal_steadiness(runs: list[dict[str, Any]]) -> dict[str, Any]:
    search_s = DT * sum(r["search_ticks"] for r in runs)
    gaps = [b - a for r in runs for a, b in itertools.pairwise(r["goal_times"])]
    return {
        "goals_per_search_min": round(60 * sum(len(r["goal_times"]) for r in runs) / max(search_s, DT), 1),
        "median_s_between_goals": round(statistics.median(gaps), 2) if gaps else None,
        "turning_on_the_spot_share": round(sum(r["turning_ticks"] for r in runs) / max(1, search_s / DT), 3),
    }


def run() -> dict[str, Any]:
    model, source = detection_model()
    sites, records = scenes()
    per: dict[str, list[dict[str, Any]]] = {"fps": [], "sweep": [], "random": []}
    for seed, scene in enumerate(sites):
        for planner in planners(scene, seed):
            per[planner.name].append(simulate(scene, planner, model, seed))
    figures: dict[str, Any] = {
        "detection_model": source,
        "records": records,
        "scenes": len(sites),
        "victims": sum(len(s.victims) for s in sites),
        "limit_s": LIMIT_S,
    }
    for name, runs in per.items():
        figures[name] = summary(runs, sites)
    for other in ("sweep", "random"):
        pairs = [
            (time_to_find_all(a, len(s.victims)), time_to_find_all(b, len(s.victims)))
            for a, b, s in zip(per["fps"], per[other], sites, strict=True)
        ]
        figures[f"fps_faster_than_{other}_scenes"] = sum(a < b for a, b in pairs)
        figures[f"fps_slower_than_{other}_scenes"] = sum(a > b for a, b in pairs)
    return figures


if __name__ == "__main__":
    print(json.dumps(run(), indent=2))
