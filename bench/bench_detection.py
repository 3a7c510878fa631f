"""Detection on rendered frames and the agent loop's speed (issue #6).

* recall of BlazePose (whole frame + zoomed horizon tiles) vs distance and posture, on frames the
  MuJoCo world renders of every photo, facing the robot and turned 45 degrees away; on the same
  frames, recall of OpenCV's HOG people detector (horizon band at 2x) alone and of "either", its
  false alarms on frames of rubble with nobody in them, and its time per frame;
* frames per second of the whole agent loop (render + detect + control) in lockstep, one robot;
* localisation error of the people it reached, and dead-reckoning drift per 100 m, in that run.

Writes the recall-vs-distance table to bench-results/detection_model.json for bench_search's
fast mode. ``ARTEMIS_BENCH_QUICK=1`` uses fewer distances.
"""

import itertools
import json
import math
import os
import statistics
import time
from pathlib import Path
from typing import Any

from artemis_robot.backend.sim import LockstepSimBackend
from artemis_robot.localisation.dead_reckoning import Pose
from artemis_robot.mission.agent import AgentConfig, SearchMission
from artemis_robot.mission.location_report import LocationOnlyHandler
from artemis_robot.perception.detector import PersonDetector
from artemis_robot.perception.hog import HogPeopleDetector
from artemis_robot.search.coverage import CoverageMap
from artemis_robot.search.planners import FarthestPointPlanner
from artemis_sim.figures import PHOTOS
from artemis_sim.mjcf import RobotStart
from artemis_sim.scene import Scene, SceneVictim, generate_scene
from artemis_sim.world import World

RESULTS = Path(__file__).resolve().parent.parent / "bench-results"
DISTANCES = (1.5, 3.0, 5.0, 7.0, 9.0)
POSTURES = ("standing", "sitting", "lying")


def _render(posture: str, photo: str, distance: float, turn: float) -> tuple[Any, float]:
    victim = SceneVictim(
        victim_id="v",
        x_m=1.0 + 0.33 + distance,
        y_m=10.0,
        posture=posture,
        walks=False,
        responsive=True,
        photo=photo,
        facing_rad=math.remainder(math.pi + turn, math.tau),
    )
    scene = Scene(name="bench", seed=0, width_m=30, height_m=20, rubble=[], victims=[victim])
    world = World(scene, [RobotStart("r1", 1.0, 10.0, 0.0)])
    try:
        return world.render("r1"), world.camera_fov_rad()
    finally:
        world.close()


class Detectors:
    def __init__(self, blazepose: PersonDetector) -> None:
        self.blazepose, self.hog = blazepose, HogPeopleDetector()
        self.hog_seconds: list[float] = []

    def hits(self, frame: Any, fov: float) -> dict[str, bool]:
        pose = self.blazepose.detect_any(frame, fov) is not None
        began = time.perf_counter()
        hog = self.hog.detect(frame) is not None
        self.hog_seconds.append(time.perf_counter() - began)
        return {"blazepose": pose, "hog": hog, "either": pose or hog}


def recall_tables(
    detectors: Detectors, distances: tuple[float, ...]
) -> dict[str, dict[str, dict[str, float]]]:
    """recall[detector][posture][distance] over every photo, facing and turned away."""
    tables: dict[str, dict[str, dict[str, float]]] = {"blazepose": {}, "hog": {}, "either": {}}
    for posture, d in itertools.product(POSTURES, distances):
        hits = [
            detectors.hits(*_render(posture, photo, d, turn))
            for photo, turn in itertools.product(PHOTOS, (0.0, math.radians(45)))
        ]
        for name, table in tables.items():
            table.setdefault(posture, {})[f"{d:g}"] = round(sum(h[name] for h in hits) / len(hits), 3)
    return tables


def hog_false_alarms(detectors: Detectors, frames: int) -> int:
    """HOG boxes on frames of rubble and walls with nobody in the scene."""
    scene = generate_scene(11, 0, width_m=20, height_m=20, rubble=12)
    alarms = 0
    for k in range(frames):
        start = RobotStart("r1", 1.0 + 3.0 * (k % 6), 1.0 + 6.0 * (k // 6), 0.3 + 0.9 * k)
        world = World(scene, [start])
        try:
            alarms += detectors.hog.detect(world.render("r1")) is not None
        finally:
            world.close()
    return alarms


def loop_run(detector: PersonDetector, ticks: int) -> dict[str, Any]:
    scene = generate_scene(3, 3, width_m=10, height_m=10, rubble=2)
    start = Pose(1.0, 1.0, 0.7)
    world = World(scene, [RobotStart("r1", start.x_m, start.y_m, start.yaw_rad)], seed=1)
    seq = itertools.count()
    mission = SearchMission(
        LockstepSimBackend(world, "r1"),
        FarthestPointPlanner(stop_fraction=0.99),
        detector,
        LocationOnlyHandler("bench", "r1"),
        CoverageMap(10, 10),
        ("bench", "r1"),
        lambda m: None,
        lambda: next(seq),
        start=start,
        config=AgentConfig(),
    )
    mission.calibrate()
    began = time.perf_counter()
    for _ in range(ticks):
        mission.tick()
        if mission.done:
            break
    wall = time.perf_counter() - began
    truth_pose = world.pose("r1")
    drift = math.dist(truth_pose[:2], (mission.reckoner.pose.x_m, mission.reckoner.pose.y_m))
    errors = [min(math.dist(f.position, (v.x_m, v.y_m)) for v in scene.victims) for f in mission.found]
    world.close()
    travelled = mission.reckoner.distance_m
    return {
        "agent_loop_fps": round(ticks / wall, 1),
        "sim_seconds": round(world.time_s, 1),
        "people_reached": len(mission.found),
        "location_errors_m": [round(e, 2) for e in errors],
        "distance_m": round(travelled, 1),
        "track_drift_per_100m": round(100 * drift / travelled, 2) if travelled > 1 else None,
    }


def run() -> dict[str, Any]:
    quick = os.environ.get("ARTEMIS_BENCH_QUICK") == "1"
    detector = PersonDetector()
    try:
        distances = (1.5, 5.0, 9.0) if quick else DISTANCES
        detectors = Detectors(detector)
        began = time.perf_counter()
        tables = recall_tables(detectors, distances)
        table = tables["blazepose"]
        figures: dict[str, Any] = {"recall_by_posture_and_distance_m": table, "frames": len(distances) * 18}
        figures["recall_seconds"] = round(time.perf_counter() - began, 1)
        figures["hog_recall_by_posture_and_distance_m"] = tables["hog"]
        figures["either_recall_by_posture_and_distance_m"] = tables["either"]
        figures["hog_ms_per_frame_median"] = round(1000 * statistics.median(detectors.hog_seconds), 1)
        figures["hog_false_alarms_on_empty_frames"] = f"{hog_false_alarms(detectors, 12)}/12"
        figures["loop"] = loop_run(detector, 150 if quick else 450)
    finally:
        detector.close()
    RESULTS.mkdir(exist_ok=True)
    (RESULTS / "detection_model.json").write_text(json.dumps(table, indent=2))
    return figures


if __name__ == "__main__":
    print(json.dumps(run(), indent=2))
