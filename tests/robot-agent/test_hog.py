"""OpenCV's HOG people detector on a rendered frame (the far-person detector evaluated in bench_detection)."""

import math

import numpy as np

from artemis_robot.perception.hog import HogPeopleDetector
from artemis_sim.mjcf import RobotStart
from artemis_sim.scene import Scene, SceneVictim
from artemis_sim.world import World


def test_hog_finds_a_rendered_standing_person_ahead_and_nothing_in_an_empty_frame() -> None:
    person = SceneVictim(
        victim_id="v",
        x_m=4.33,
        y_m=10.0,
        posture="standing",
        walks=False,
        responsive=True,
        facing_rad=math.pi,
    )
    world = World(
        Scene(name="t", seed=0, width_m=30, height_m=20, rubble=[], victims=[person]),
        [RobotStart("r1", 1.0, 10.0)],
    )
    try:
        frame, fov = world.render("r1"), world.camera_fov_rad()
    finally:
        world.close()
    hog = HogPeopleDetector()
    found = hog.detect(frame)
    assert found is not None and abs(found.bearing_rad(frame.shape[1], fov)) < 0.1
    assert 0.5 < found.confidence <= 1.0
    assert hog.detect(np.full((480, 640, 3), 128, dtype=np.uint8)) is None
