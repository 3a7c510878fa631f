"""Where the agent says the people are, and how far its dead-reckoned track drifts (issue #6).

Everything is real except the body: the MuJoCo world in this process (rendered camera, noisy gyro
and ranger, velocity-actuated base) in lockstep, BlazePose with tiles, Algorithm 1, the farthest-
point planner, the path follower and the dead reckoner, i.e. ``SearchMission.tick`` unchanged.

* Victims: a few seeded small scenes (10 x 10 m, 3 people, a little rubble); the agent searches each
  for a bounded number of camera frames. Every reported position (``Encounter.victim_position``, what
  goes into the VictimReport) is matched to the scene's truth nearest-first, each side once, within
  ``MATCH_M`` (artemis_sim.scorer.match, as ``artemis-sim score`` does); reports beyond that are
  false reports. Figures: median and max location error, and how much of each error is the
  dead-reckoned pose's own error at the moment of arrival (the rest is range, heading and the
  person's extent). After each arrival, ``INTERVIEW_S`` of world time passes with the body on
  whatever it was last told, as during an interview, and how far it moved is reported: 0 when
  it stands as it should.
* Drift: one longer search of an empty 20 x 20 m site; the dead-reckoned pose against the world's
  true pose (``World.pose``) every second, per 100 m of commanded travel (the true path length,
  summed from the true pose every second, is reported beside it). The distance driven is
  reported beside it: the figure is scaled up from that drive, not measured over 100 m.
* Stated uncertainty: does the sigma the robot states (``localisation.drift``, its pose covariance)
  hold its true error as often as a calibrated sigma would? Each arrival's stated sigma is set
  beside its error; and, without the camera (so cheaply, many times), seeded robots wander an
  empty site on the same body, gyro and legs, calibrating at the start, and their true pose error
  is compared with the stated pose sigma every ``CHECK_EVERY_S``. A worst-direction sigma is
  calibrated when a circle of it holds 39-68% of the errors and one of twice it 86-95%.

The simulated gyro and base are models (artemis_sim.noise, MuJoCo velocity actuators), so the drift
is the sim's, not a Go1's on rubble. ``ARTEMIS_BENCH_QUICK=1`` uses two scenes and shorter runs.
"""

import itertools
import json
import math
import os
import random
import statistics
import time
from dataclasses import dataclass, field
from datetime import UTC, datetime
from typing import Any

from artemis_robot.backend.base import RobotBackend, VelocityCommand
from artemis_robot.backend.sim import LockstepSimBackend
from artemis_robot.localisation.dead_reckoning import DeadReckoner, Pose
from artemis_robot.mission.agent import AgentConfig, SearchMission
from artemis_robot.mission.encounter import Encounter, NextSeq, Publish
from artemis_robot.mission.location_report import LocationOnlyHandler
from artemis_robot.perception.detector import PersonDetector
from artemis_robot.search.coverage import CoverageMap
from artemis_robot.search.planners import FarthestPointPlanner
from artemis_sim.mjcf import RobotStart
from artemis_sim.scene import Scene, generate_scene
from artemis_sim.scorer import ReportedVictim, match
from artemis_sim.world import World

SCENE_SEEDS = (3, 5, 8)
SCENE_M, VICTIMS, RUBBLE = 10.0, 3, 2
MATCH_M = 5.0  # artemis_sim.scorer's default
CAMERA_HZ = 15.0
DRIFT_SITE_M = 20.0  # LockstepSimBackend's default: one tick = one frame = 1/15 s of sim time
WANDER_SITE_M, WANDER_SPEED_M_S = 80.0, 0.5  # room to wander 600 s from the centre without walls
CHECK_EVERY_S = (30.0, 60.0, 120.0, 240.0, 480.0)
INTERVIEW_S = 35.0  # arrival to the last answer heard, in the whole scenario's robot logs: 28-58 s


@dataclass
class Arrival:
    reported: tuple[float, float]
    reckoned: tuple[float, float]
    true_pose: tuple[float, float, float]
    stated_sd_m: float | None


@dataclass
class RecordingHandler:
    """The location-only handler, noting the world's true pose at each arrival, then letting world
    time pass as an interview would (the body doing what it was last told), so that motion during
    the interview, which the agent does not reckon, shows in the next arrivals' errors."""

    world: World
    robot_id: str
    inner: LocationOnlyHandler
    arrivals: list[Arrival] = field(default_factory=list)
    moved_during_interview_m: list[float] = field(default_factory=list)

    def handle(
        self, backend: RobotBackend, encounter: Encounter, publish: Publish, next_seq: NextSeq
    ) -> None:
        where, pose = encounter.victim_position, encounter.robot_pose
        self.arrivals.append(
            Arrival(
                (where.x_m, where.y_m),
                (pose.x_m, pose.y_m),
                self.world.pose(self.robot_id),
                encounter.location_uncertainty_m,
            )
        )
        self.inner.handle(backend, encounter, publish, next_seq)
        before = self.world.pose(self.robot_id)
        self.world.step(INTERVIEW_S)
        self.moved_during_interview_m.append(
            round(math.dist(before[:2], self.world.pose(self.robot_id)[:2]), 2)
        )


def _mission(
    scene: Scene, detector: PersonDetector, start: Pose, seed: int
) -> tuple[World, SearchMission, RecordingHandler]:
    world = World(scene, [RobotStart("r1", start.x_m, start.y_m, start.yaw_rad)], seed=seed)
    handler = RecordingHandler(world, "r1", LocationOnlyHandler("bench", "r1"))
    seq = itertools.count()
    mission = SearchMission(
        LockstepSimBackend(world, "r1", camera_hz=CAMERA_HZ),
        FarthestPointPlanner(stop_fraction=0.99),
        detector,
        handler,
        CoverageMap(scene.width_m, scene.height_m),
        ("bench", "r1"),
        lambda m: None,
        lambda: next(seq),
        start=start,
        config=AgentConfig(),
    )
    return world, mission, handler


def _drift_m(world: World, mission: SearchMission) -> float:
    truth = world.pose("r1")
    return math.dist(truth[:2], (mission.reckoner.pose.x_m, mission.reckoner.pose.y_m))


def victims_run(detector: PersonDetector, seed: int, ticks: int) -> dict[str, Any]:
    scene = generate_scene(seed, VICTIMS, width_m=SCENE_M, height_m=SCENE_M, rubble=RUBBLE)
    world, mission, handler = _mission(scene, detector, Pose(1.0, 1.0, 0.7), seed)
    try:
        mission.calibrate()
        used = 0
        while used < ticks and not mission.done and len(mission.found) < len(scene.victims):
            mission.tick()
            used += 1
        reports = [
            ReportedVictim(i, a.reported[0], a.reported[1], datetime.now(UTC), None, None, None, None)
            for i, a in enumerate(handler.arrivals)
        ]
        matched = match(scene.victims, reports, MATCH_M)
        truth = {v.victim_id: v for v in scene.victims}
        errors, pose_errors, stated = [], [], []
        for truth_id, report_id in matched.items():
            arrival, person = handler.arrivals[report_id], truth[truth_id]
            errors.append(math.dist(arrival.reported, (person.x_m, person.y_m)))
            pose_errors.append(math.dist(arrival.reckoned, arrival.true_pose[:2]))
            stated.append(arrival.stated_sd_m)
        return {
            "scene": f"seed-{seed} {SCENE_M:g}x{SCENE_M:g} m, {len(scene.victims)} people, {RUBBLE} rubble",
            "ticks": used,
            "sim_seconds": round(world.time_s, 1),
            "reached": len(matched),
            "false_reports": len(reports) - len(matched),
            "location_errors_m": [round(e, 2) for e in errors],
            "pose_error_at_arrival_m": [round(e, 2) for e in pose_errors],
            "stated_sd_m": stated,
            "moved_during_interview_m": handler.moved_during_interview_m,
            "distance_m": round(mission.reckoner.distance_m, 1),
            "final_track_drift_m": round(_drift_m(world, mission), 2),
        }
    finally:
        world.close()


def drift_run(detector: PersonDetector, ticks: int) -> dict[str, Any]:
    scene = generate_scene(21, 0, width_m=DRIFT_SITE_M, height_m=DRIFT_SITE_M, rubble=0)
    world, mission, _ = _mission(scene, detector, Pose(1.0, 1.0, 0.5), 21)
    samples: list[tuple[float, float]] = []  # (distance travelled, drift)
    true_path, last = 0.0, world.pose("r1")[:2]
    try:
        mission.calibrate()
        per_second = round(CAMERA_HZ)
        for k in range(1, ticks + 1):
            mission.tick()
            if k % per_second == 0:
                samples.append((mission.reckoner.distance_m, _drift_m(world, mission)))
                here = world.pose("r1")[:2]
                true_path, last = true_path + math.dist(last, here), here
            if mission.done:
                break
        travelled, drift = mission.reckoner.distance_m, _drift_m(world, mission)
        worst = max(samples, key=lambda s: s[1]) if samples else (travelled, drift)
        return {
            "scene": f"seed-21 {DRIFT_SITE_M:g}x{DRIFT_SITE_M:g} m, nobody, no rubble",
            "ticks": k,
            "sim_seconds": round(world.time_s, 1),
            "distance_driven_m": round(travelled, 1),
            "true_path_m": round(true_path, 1),
            "final_drift_m": round(drift, 2),
            "final_drift_per_100m": round(100 * drift / travelled, 2) if travelled > 1 else None,
            "max_drift_m": round(worst[1], 2),
            "max_drift_at_distance_m": round(worst[0], 1),
            "drift_m_every_5_s": [round(d, 2) for _, d in samples[4::5]],
        }
    finally:
        world.close()


def _calibrated_reckoner(world: World, start: Pose, dt: float) -> DeadReckoner:
    """Stand still as the agent does at the start (``AgentConfig.calibrate_s``), learning the bias."""
    rates = []
    for _ in range(round(AgentConfig().calibrate_s / dt)):
        world.step(dt)
        rates.append(world.imu("r1").gyro_rad_s[2])
    reckoner = DeadReckoner(start, drift=AgentConfig().drift)
    reckoner.calibrate(world.time_s, rates)
    return reckoner


def wander_run(seed: int, seconds: float) -> list[tuple[float, float, float]]:
    """One robot wandering an empty site without its camera: (time, true error, stated sigma)."""
    rng, dt = random.Random(seed), 1 / CAMERA_HZ
    start = Pose(WANDER_SITE_M / 2, WANDER_SITE_M / 2, rng.uniform(-math.pi, math.pi))
    scene = generate_scene(seed, 0, width_m=WANDER_SITE_M, height_m=WANDER_SITE_M, rubble=0)
    world = World(scene, [RobotStart("r1", start.x_m, start.y_m, start.yaw_rad)], seed=seed)
    checks, samples = list(CHECK_EVERY_S), []
    try:
        reckoner = _calibrated_reckoner(world, start, dt)
        t0, turn, k = world.time_s, 0.0, 0
        while world.time_s - t0 < seconds + dt:  # sim time: a step is a whole number of physics steps
            k += 1
            if k % round(2 * CAMERA_HZ) == 1:
                turn = rng.uniform(-0.6, 0.6)
            cmd = VelocityCommand(WANDER_SPEED_M_S, 0.0, turn)
            world.set_command("r1", cmd.vx_m_s, cmd.vy_m_s, cmd.yaw_rate_rad_s)
            world.step(dt)
            imu = world.imu("r1")
            reckoner.update(imu.t, imu.gyro_rad_s[2], cmd, imu.body_velocity_m_s)
            if checks and world.time_s - t0 >= checks[0] - dt / 2:
                error = math.dist(world.pose("r1")[:2], (reckoner.pose.x_m, reckoner.pose.y_m))
                samples.append((checks.pop(0), error, reckoner.uncertainty.position_sd_m()))
    finally:
        world.close()
    return samples


def stated_sigma_summary(pairs: list[tuple[float, float]]) -> dict[str, Any]:
    """How often the true error lies within the stated sigma, and within twice it."""
    if not pairs:
        return {"samples": 0}
    return {
        "samples": len(pairs),
        "within_stated_sd": round(sum(e <= sd for e, sd in pairs) / len(pairs), 2),
        "within_twice_stated_sd": round(sum(e <= 2 * sd for e, sd in pairs) / len(pairs), 2),
        "error_median_m": round(statistics.median(e for e, _ in pairs), 2),
        "stated_sd_median_m": round(statistics.median(sd for _, sd in pairs), 2),
    }


def wander_calibration(seeds: range, seconds: float) -> dict[str, Any]:
    runs = [wander_run(seed, seconds) for seed in seeds]
    by_time = {
        f"{t:g}s": stated_sigma_summary([(e, sd) for run in runs for tt, e, sd in run if tt == t])
        for t in CHECK_EVERY_S
        if t <= seconds
    }
    return {
        "robots": len(runs),
        "site": f"{WANDER_SITE_M:g}x{WANDER_SITE_M:g} m, empty; {WANDER_SPEED_M_S} m/s, a new turn every 2 s",
        "all": stated_sigma_summary([(e, sd) for run in runs for _, e, sd in run]),
        "by_time": by_time,
    }


def run() -> dict[str, Any]:
    quick = os.environ.get("ARTEMIS_BENCH_QUICK") == "1"
    seeds = SCENE_SEEDS[:2] if quick else SCENE_SEEDS
    detector = PersonDetector()
    began = time.perf_counter()
    try:
        scenes = [victims_run(detector, seed, 450 if quick else 1200) for seed in seeds]
        victims_s = time.perf_counter() - began
        drift = drift_run(detector, 450 if quick else 1500)
    finally:
        detector.close()
    wander_began = time.perf_counter()
    wander = wander_calibration(range(4 if quick else 20), 120.0 if quick else max(CHECK_EVERY_S))
    wander["wall_s"] = round(time.perf_counter() - wander_began, 1)
    errors = [e for s in scenes for e in s["location_errors_m"]]
    stated = [
        (e, sd)
        for s in scenes
        for e, sd in zip(s["location_errors_m"], s["stated_sd_m"], strict=True)
        if sd is not None
    ]
    total_ticks = sum(s["ticks"] for s in scenes) + drift["ticks"]
    return {
        "people_reached": f"{sum(s['reached'] for s in scenes)}/{VICTIMS * len(scenes)}",
        "false_reports": sum(s["false_reports"] for s in scenes),
        "location_error_median_m": round(statistics.median(errors), 2) if errors else None,
        "location_error_max_m": round(max(errors), 2) if errors else None,
        "location_error_samples": len(errors),
        "arrivals_stated_sigma": stated_sigma_summary(stated),
        "scenes": scenes,
        "drift": drift,
        "stated_sigma_without_camera": wander,
        "victim_runs_wall_s": round(victims_s, 1),
        "wall_s": round(time.perf_counter() - began, 1),
        "agent_loop_fps": round(total_ticks / (time.perf_counter() - began), 1),
    }


if __name__ == "__main__":
    print(json.dumps(run(), indent=2))
