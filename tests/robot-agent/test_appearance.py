"""A person seen on the line to someone already reached is approached only when they look unlike
every view kept of that person: torso colours, on synthetic images, in the mission, and on the
simulator's rendered figures."""

import math
from dataclasses import replace

import numpy as np
import numpy.typing as npt
import pytest
from helpers.scripted_body import LANDMARKS, BlinkingBody, PersonAhead, mission

from artemis_robot.control.approach import Phase
from artemis_robot.mission.agent import Found, SearchMission
from artemis_robot.perception.appearance import (
    KEPT_VIEWS,
    Appearance,
    distance,
    looks_different,
    torso_colours,
)
from artemis_robot.perception.detector import Sighting
from artemis_shared.messages import Landmark, PersonDetection

# Shoulders at y 0.2, hips at y 0.8, across x 0.2-0.8: the torso box is most of the frame.
TORSO_LANDMARKS = list(LANDMARKS)
for index, (x, y) in {11: (0.8, 0.2), 12: (0.2, 0.2), 23: (0.8, 0.8), 24: (0.2, 0.8)}.items():
    TORSO_LANDMARKS[index] = Landmark(x=x, y=y, z=0.0, visibility=0.9)


def _shirt(rgb: tuple[int, int, int], size: int = 60) -> npt.NDArray[np.uint8]:
    frame = np.zeros((size, size, 3), dtype=np.uint8)
    frame[:, :] = rgb
    return frame


def _looks(rgb: tuple[int, int, int]) -> Appearance:
    colours = torso_colours(_shirt(rgb), TORSO_LANDMARKS)
    assert colours is not None
    return colours


def test_torso_colours_tell_shirts_apart_and_say_nothing_of_a_torso_too_small() -> None:
    red, navy = _looks((200, 30, 30)), _looks((20, 30, 90))
    assert math.isclose(float(red.sum()), 1.0, rel_tol=1e-5)
    assert distance(red, _looks((205, 32, 28))) < 0.1
    assert distance(red, navy) > 0.9
    assert torso_colours(_shirt((200, 30, 30), size=12), TORSO_LANDMARKS) is None  # 5 x 5 px after shrinking


def test_a_view_is_different_only_from_every_kept_view_and_only_with_evidence() -> None:
    red, navy, green = _looks((200, 30, 30)), _looks((20, 30, 90)), _looks((30, 160, 40))
    assert looks_different([navy, green], red)
    assert not looks_different([navy, red, green], red)  # the nearest kept view decides
    assert not looks_different([], red)  # nothing kept: a peer's report, as before
    assert not looks_different([navy], None)  # no torso in view


class LooksLike(PersonAhead):
    """A person straight ahead whose torso has the colours in ``looks``."""

    looks: Appearance | None = None

    def detect(self, rgb: object, horizontal_fov_rad: float, region: str) -> Sighting | None:
        sighting = super().detect(rgb, horizontal_fov_rad, region)
        return None if sighting is None else replace(sighting, appearance=self.looks)


def _seeing(looks: Appearance | None, reached: Found) -> SearchMission:
    """A calibrated mission at (1, 1) facing +x that has reached ``reached`` and sees a person
    straight ahead, on the line to them, for three frames."""
    body, detector = BlinkingBody(), LooksLike(range_m=4.0)
    agent = mission(body, detector, body.events)
    agent.calibrate()
    agent.found.append(reached)
    detector.sees, detector.looks = True, looks
    for _ in range(3):
        agent.tick()
    return agent


def test_someone_on_the_line_to_a_reached_person_is_approached_only_when_unlike_them() -> None:
    red, navy = _looks((200, 30, 30)), _looks((20, 30, 90))
    reached = Found("r1-p1", (4.0, 1.2), 0.0, (red,))
    assert _seeing(red, reached).state.phase is Phase.SEARCH  # that person again
    assert _seeing(navy, reached).state.phase is Phase.APPROACH  # someone beside them
    assert _seeing(None, reached).state.phase is Phase.SEARCH  # no torso in view: as before
    no_views = Found("r1-p1", (4.0, 1.2), 0.0)
    assert _seeing(navy, no_views).state.phase is Phase.SEARCH  # nothing kept to compare: as before
    elsewhere = Found("r1-p1", (1.0, 6.0), 0.0, (red,))
    assert _seeing(red, elsewhere).state.phase is Phase.APPROACH  # not on the line at all


def test_an_arrival_keeps_the_views_of_its_approach_and_forgets_them_after() -> None:
    red = _looks((200, 30, 30))
    body, detector = BlinkingBody(), LooksLike(range_m=2.0)
    agent = mission(body, detector, body.events)
    agent.calibrate()
    detector.sees, detector.looks = True, red
    for _ in range(KEPT_VIEWS + 5):  # more sightings than are kept
        agent.tick()
    assert agent.state.phase is Phase.APPROACH
    body.echo_m = 0.9  # the person is in front
    for _ in range(3):
        agent.tick()
        if agent.found:
            break
    assert len(agent.found) == 1 and len(agent.found[0].looks) == KEPT_VIEWS
    assert all(distance(view, red) < 1e-6 for view in agent.found[0].looks)
    detector.sees = False
    body.echo_m = None
    agent.tick()
    assert agent._looks == []  # the next person's views start afresh


@pytest.fixture(scope="module")
def rendered_views() -> dict[tuple[str, float, float], Appearance | None]:
    """Torso colours BlazePose's landmarks give on the simulator's standing figures."""
    from artemis_robot.perception.detector import PersonDetector
    from artemis_sim.figures import PHOTOS
    from artemis_sim.mjcf import RobotStart
    from artemis_sim.scene import Scene, SceneVictim
    from artemis_sim.world import World

    detector = PersonDetector()
    views: dict[tuple[str, float, float], Appearance | None] = {}
    try:
        for photo in PHOTOS[:2]:
            for distance_m in (2.0, 2.5, 3.0):
                for turn in (0.0, math.radians(30)):
                    facing = math.remainder(math.pi + turn, math.tau)
                    victim = SceneVictim(
                        victim_id="v",
                        x_m=1.33 + distance_m,
                        y_m=10.0,
                        posture="standing",
                        walks=False,
                        responsive=True,
                        photo=photo,
                        facing_rad=facing,
                    )
                    scene = Scene(name="t", seed=0, width_m=30, height_m=20, rubble=[], victims=[victim])
                    world = World(scene, [RobotStart("r1", 1.0, 10.0, 0.0)])
                    try:
                        sighting = detector.detect_any(world.render("r1"), world.camera_fov_rad())
                    finally:
                        world.close()
                    views[(photo, distance_m, turn)] = None if sighting is None else sighting.appearance
    finally:
        detector.close()
    return views


def test_on_rendered_figures_a_person_turned_away_still_looks_like_themselves(
    rendered_views: dict[tuple[str, float, float], Appearance | None],
) -> None:
    """Views kept while walking up face on (2-3 m); the same figure turned 30 degrees is alike, the
    other photo is unlike every kept view."""
    for photo, other in (("astronaut", "grace_hopper"), ("grace_hopper", "astronaut")):
        kept = [
            v for (p, _d, turn), v in rendered_views.items() if p == photo and turn == 0.0 and v is not None
        ]
        turned = [
            v for (p, _d, turn), v in rendered_views.items() if p == photo and turn > 0 and v is not None
        ]
        others = [v for (p, _d, _t), v in rendered_views.items() if p == other and v is not None]
        assert len(kept) >= 2 and turned and others, f"BlazePose missed too many {photo}/{other} views"
        assert not any(looks_different(kept, view) for view in turned), photo
        assert all(looks_different(kept, view) for view in others), photo


def _arrive_told_apart(reached: Found) -> tuple[BlinkingBody, SearchMission]:
    """From (1, 1) facing +x, approach a person 2 m ahead who looks unlike ``reached``, and arrive
    at once: the echo puts them at about (2, 1)."""
    body, detector = BlinkingBody(), LooksLike(range_m=2.0)
    agent = mission(body, detector, body.events)
    agent.calibrate()
    agent.found.append(reached)
    detector.sees, detector.looks = True, _looks((20, 30, 90))
    agent.tick()
    assert agent.state.phase is Phase.APPROACH
    body.echo_m = 0.9
    for _ in range(3):
        agent.tick()
    return body, agent


def test_an_approach_begun_on_looks_that_ends_beside_that_person_does_not_ask_them_again() -> None:
    red = _looks((200, 30, 30))
    body, agent = _arrive_told_apart(Found("earlier", (2.4, 1.0), 0.0, (red,)))
    assert [f.encounter_id for f in agent.found] == ["earlier"]  # the same person, from another side
    assert not [m for kind, m in body.events if kind == "published" and isinstance(m, PersonDetection)]
    assert agent.state.phase is not Phase.ARRIVED
    assert len(agent.found[0].looks) > 1  # this side's views are kept with them
    assert _seeing(_looks((20, 30, 90)), agent.found[0]).state.phase is Phase.SEARCH


def test_an_approach_begun_on_looks_that_ends_beside_someone_else_reports_them() -> None:
    red = _looks((200, 30, 30))
    body, agent = _arrive_told_apart(Found("earlier", (3.5, 1.0), 0.0, (red,)))  # 1.5 m beyond
    detections = [m for kind, m in body.events if kind == "published" and isinstance(m, PersonDetection)]
    assert [f.encounter_id for f in agent.found] == ["earlier", *(d.encounter_id for d in detections)]
    assert len(detections) == 1


def test_an_approach_begun_on_looks_ends_when_the_target_looks_like_that_person_after_all() -> None:
    red, navy = _looks((200, 30, 30)), _looks((20, 30, 90))
    agent = _seeing(navy, Found("earlier", (4.0, 1.2), 0.0, (red,)))
    assert agent.state.phase is Phase.APPROACH
    detector = agent.detector
    assert isinstance(detector, LooksLike)
    detector.looks = None  # no torso in view: no evidence either way, the approach goes on
    agent.tick()
    assert agent.state.phase is Phase.APPROACH
    detector.looks = red  # it was them, seen from another side
    agent.tick()
    assert agent.state.phase is Phase.SEARCH and not agent.found[1:]
    detector.looks = navy  # how they look from here is kept with them now
    agent.tick()
    assert agent.state.phase is Phase.SEARCH
