"""Detection on rendered frames and the agent loop's speed (issue #6).

* recall of BlazePose (whole frame + zoomed horizon tiles) vs distance and posture, on frames the
  MuJoCo world renders of every photo, facing the robot, turned 45 and 90 degrees away, and from
  behind; on the same
  frames, recall of OpenCV's HOG people detector (horizon band at 2x) alone and of "either", its
  false alarms on frames of rubble with nobody in them, and its time per frame;
* BlazePose's recall with the whole frame at an arrival (figures facing the robot at an echo of
  0.7-0.9 m and 1.0-1.3 m), where the arrival check (mission/confirm.py) looks for the person;
* BlazePose's false alarms per region call on real photos with nobody in them (scikit-image's
  sample photos), at the agent's detection confidence and at a lower one: the rendered rubble
  gives none at any threshold, so it cannot judge the threshold;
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

import cv2
import numpy as np

from artemis_robot.backend.sim import LockstepSimBackend
from artemis_robot.localisation.dead_reckoning import Pose
from artemis_robot.mission.agent import AgentConfig, SearchMission
from artemis_robot.mission.location_report import LocationOnlyHandler
from artemis_robot.perception.detector import DETECTION_CONFIDENCE, REGIONS, PersonDetector
from artemis_robot.perception.hog import HogPeopleDetector
from artemis_robot.search.coverage import CoverageMap
from artemis_robot.search.planners import FarthestPointPlanner
from artemis_sim.figures import PHOTOS
from artemis_sim.mjcf import RobotStart, horizontal_fov_rad
from artemis_sim.scene import Scene, SceneVictim, generate_scene
from artemis_sim.world import World

RESULTS = Path(__file__).resolve().parent.parent / "bench-results"
DISTANCES = (1.5, 3.0, 5.0, 7.0, 9.0)
POSTURES = ("standing", "sitting", "lying")
TURNS_DEG = (0, 45, 90, 180)  # away from facing the robot: front, oblique, side-on, back
# scikit-image's sample photos with nobody in them (astronaut and camera show people)
EMPTY_PHOTOS = (
    "brick",
    "cat",
    "clock",
    "coffee",
    "coins",
    "colorwheel",
    "grass",
    "gravel",
    "horse",
    "hubble_deep_field",
    "immunohistochemistry",
    "moon",
    "page",
    "retina",
    "rocket",
    "text",
)
LOWER_CONFIDENCE = 0.3


def _render(posture: str, photo: str, distance: float, turn: float) -> tuple[Any, float]:
    world = _world_at(posture, photo, 0.33 + distance, turn)
    try:
        return world.render("r1"), world.camera_fov_rad()
    finally:
        world.close()


def _world_at(posture: str, photo: str, centre_m: float, turn: float = 0.0) -> World:
    """One figure centre_m ahead of the robot's centre, turned this far from facing it."""
    victim = SceneVictim(
        victim_id="v",
        x_m=1.0 + centre_m,
        y_m=10.0,
        posture=posture,
        walks=False,
        responsive=True,
        photo=photo,
        facing_rad=math.remainder(math.pi + turn, math.tau),
    )
    scene = Scene(name="bench", seed=0, width_m=30, height_m=20, rubble=[], victims=[victim])
    return World(scene, [RobotStart("r1", 1.0, 10.0, 0.0)])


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
            for photo, turn in itertools.product(PHOTOS, map(math.radians, TURNS_DEG))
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


def _centre_for_echo(posture: str) -> list[tuple[float, float]]:
    """(figure distance, noiseless echo) pairs: the legs of a sitting figure echo before its torso."""
    pairs = []
    for k in range(37):
        world = _world_at(posture, PHOTOS[0], 0.6 + 0.05 * k)
        world.step(0.05)  # the rangers read after a step
        echo = world.true_range_m("r1")
        world.close()
        if echo is not None:
            pairs.append((0.6 + 0.05 * k, echo))
    return pairs


def arrival_recall(detector: PersonDetector) -> dict[str, dict[str, str]]:
    """People found with the whole frame when the robot stands at an echo of them, by posture."""
    table: dict[str, dict[str, str]] = {}
    for posture in POSTURES:
        pairs = _centre_for_echo(posture)
        for band in ((0.7, 0.8, 0.9), (1.0, 1.15, 1.3)):
            found = 0
            for echo, photo in itertools.product(band, PHOTOS):
                centre = min(pairs, key=lambda pair: abs(pair[1] - echo))[0]
                world = _world_at(posture, photo, centre)
                frame, fov = world.render("r1"), world.camera_fov_rad()
                world.close()
                found += detector.detect(frame, fov, "full") is not None
            table.setdefault(posture, {})[f"echo {band[0]:g}-{band[-1]:g} m"] = f"{found}/9"
    return table


def _photo_frames() -> list[Any]:
    """Each empty photo as a 640x480 frame: whole, its centre zoomed 2x, mirrored, turned."""
    import skimage.data

    frames = []
    for name in EMPTY_PHOTOS:
        img = np.asarray(getattr(skimage.data, name)())
        if img.dtype != np.uint8:
            img = (255 * img.astype(float) / max(1.0, float(img.max()))).astype(np.uint8)
        rgb = np.ascontiguousarray(np.stack([img] * 3, -1) if img.ndim == 2 else img[..., :3])
        h, w = rgb.shape[:2]
        for view in (rgb, rgb[h // 4 : 3 * h // 4, w // 4 : 3 * w // 4], rgb[:, ::-1], np.rot90(rgb)):
            frames.append(np.ascontiguousarray(cv2.resize(np.ascontiguousarray(view), (640, 480))))
    return frames


def photo_false_alarms(confidence: float, fov: float) -> dict[str, Any]:
    """People BlazePose reports on real photos of nobody, per region call, at this confidence."""
    detector = PersonDetector(min_detection_confidence=confidence)
    try:
        frames = _photo_frames()
        alarms = sum(detector.detect(f, fov, region) is not None for f in frames for region in REGIONS)
    finally:
        detector.close()
    calls = len(frames) * len(REGIONS)
    return {"alarms": alarms, "region_calls": calls, "rate": round(alarms / calls, 3)}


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
        figures: dict[str, Any] = {
            "recall_by_posture_and_distance_m": table,
            "frames": len(distances) * len(POSTURES) * len(PHOTOS) * len(TURNS_DEG),
        }
        figures["recall_seconds"] = round(time.perf_counter() - began, 1)
        figures["hog_recall_by_posture_and_distance_m"] = tables["hog"]
        figures["either_recall_by_posture_and_distance_m"] = tables["either"]
        figures["hog_ms_per_frame_median"] = round(1000 * statistics.median(detectors.hog_seconds), 1)
        figures["hog_false_alarms_on_empty_frames"] = f"{hog_false_alarms(detectors, 12)}/12"
        figures["arrival_recall_whole_frame"] = arrival_recall(detector)
        fov = horizontal_fov_rad()
        figures["photo_false_alarms_by_confidence"] = {
            f"{c:g}": photo_false_alarms(c, fov) for c in (DETECTION_CONFIDENCE, LOWER_CONFIDENCE)
        }
        figures["loop"] = loop_run(detector, 150 if quick else 450)
    finally:
        detector.close()
    RESULTS.mkdir(exist_ok=True)
    (RESULTS / "detection_model.json").write_text(json.dumps(table, indent=2))
    return figures


if __name__ == "__main__":
    print(json.dumps(run(), indent=2))
