"""One robot in a small seeded scene finds people with the real rendered camera and BlazePose.

The world runs in this process in lockstep (advanced one camera period per frame), so simulated
time does not depend on the CPU; the test stops as soon as two people are reached, or fails when
the simulated time limit runs out.
"""

import itertools
import math
import threading

import pytest

from artemis_robot.backend.sim import LockstepSimBackend
from artemis_robot.localisation.dead_reckoning import Pose
from artemis_robot.mission.agent import AgentConfig, SearchMission
from artemis_robot.mission.encounter import Encounter, NextSeq, Publish
from artemis_robot.mission.location_report import LocationOnlyHandler
from artemis_robot.perception.detector import PersonDetector
from artemis_robot.search.coverage import CoverageMap
from artemis_robot.search.planners import FarthestPointPlanner
from artemis_shared.messages import PersonDetection, RobotMessage, TrackSample, VictimReport
from artemis_sim.mjcf import RobotStart
from artemis_sim.scene import generate_scene
from artemis_sim.world import World

START = Pose(1.0, 1.0, 0.7)


class StopAfter(LocationOnlyHandler):
    def __init__(self, wanted: int, stop: threading.Event) -> None:
        super().__init__("demo", "r1")
        self.encounters: list[Encounter] = []
        self._wanted, self._stop = wanted, stop
        self.mission: SearchMission | None = None
        self.gyro_biases: list[float] = []  # the reckoner's bias at each arrival

    def handle(self, backend: object, encounter: Encounter, publish: Publish, next_seq: NextSeq) -> None:
        super().handle(backend, encounter, publish, next_seq)  # type: ignore[arg-type]
        self.encounters.append(encounter)
        if self.mission is not None:
            self.gyro_biases.append(self.mission.reckoner.bias)
        if len(self.encounters) >= self._wanted:
            self._stop.set()


@pytest.mark.e2e
@pytest.mark.timeout(240)
def test_one_robot_finds_and_approaches_two_of_three_people() -> None:
    scene = generate_scene(3, 3, width_m=10, height_m=10, rubble=2)
    world = World(scene, [RobotStart("r1", START.x_m, START.y_m, START.yaw_rad)], seed=1)
    detector = PersonDetector()
    stop = threading.Event()
    handler = StopAfter(2, stop)
    published: list[RobotMessage] = []
    seq = itertools.count()
    mission = SearchMission(
        LockstepSimBackend(world, "r1", camera_hz=10.0),
        FarthestPointPlanner(stop_fraction=0.95),
        detector,
        handler,
        CoverageMap(scene.width_m, scene.height_m),
        ("demo", "r1"),
        published.append,
        lambda: next(seq),
        start=START,
        config=AgentConfig(max_duration_s=90.0),
    )
    handler.mission = mission
    try:
        mission.run(stop)
    finally:
        detector.close()
        world.close()
    assert len(handler.encounters) >= 2, f"reached {len(handler.encounters)} people in {world.time_s:.0f} s"
    truth = [(v.x_m, v.y_m) for v in scene.victims]
    matched = {
        min(range(3), key=lambda i: math.dist(truth[i], (e.victim_position.x_m, e.victim_position.y_m)))
        for e in handler.encounters
    }
    assert len(matched) >= 2  # two different people, not one twice
    for e in handler.encounters:
        assert min(math.dist(t, (e.victim_position.x_m, e.victim_position.y_m)) for t in truth) < 1.5
    detections = [m for m in published if isinstance(m, PersonDetection)]
    assert detections and all(d.detector == "blazepose" and d.landmarks and d.snapshot for d in detections)
    assert all(len(d.model_dump_json()) < 512 * 1024 for d in detections)
    assert sum(isinstance(m, VictimReport) for m in published) >= 2
    assert handler.gyro_biases[0] != handler.gyro_biases[1]  # re-learnt while standing at the first
    assert any(isinstance(m, TrackSample) for m in published)
