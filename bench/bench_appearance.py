"""Can torso colours tell the simulator's people apart? (perception/appearance.py)

Renders every photo in every posture at 1.2-5 m from eleven sides (0 = facing the camera, up to
180 = from behind) and runs BlazePose on each region of each frame, as the agent does. The views
of one figure from one side, at every distance, stand for what a robot keeps on its way up to a
person. Every other view within 4 m is then compared with them, as a later sighting would be:

* the same figure from another side: how often it looks unlike all of them (the robot then sets
  out toward someone it has reached; by the angle between the two sides);
* another photo in the same posture from within 45 degrees of that side: how often it looks like
  them (that person stays unapproached, as before the test).
"""

import itertools
import math
from collections import defaultdict
from typing import Any

from bench_detection import POSTURES, _render

from artemis_robot.perception.appearance import DIFFERENT_ABOVE, Appearance, distance
from artemis_robot.perception.detector import REGIONS, PersonDetector
from artemis_sim.figures import PHOTOS

DISTANCES = (1.2, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0)
SIDES_DEG = (0, 20, -20, 30, -45, 60, -90, 120, 135, -150, 180)
LATER_WITHIN_M = 4.0
THRESHOLDS = (0.4, DIFFERENT_ABOVE, 0.6)

Figure = tuple[str, str, int]  # posture, photo, side
Views = dict[Figure, list[tuple[float, Appearance]]]


def _views(detector: PersonDetector) -> Views:
    views: Views = defaultdict(list)
    for posture, photo, side, d in itertools.product(POSTURES, PHOTOS, SIDES_DEG, DISTANCES):
        frame, fov = _render(posture, photo, d, math.radians(side))
        for region in REGIONS:
            sighting = detector.detect(frame, fov, region)
            if sighting is not None and sighting.appearance is not None:
                views[(posture, photo, side)].append((d, sighting.appearance))
    return views


def _angle_bucket(a_deg: int, b_deg: int) -> int:
    apart = abs(math.degrees(math.remainder(math.radians(a_deg - b_deg), math.tau)))
    return min(180, int((apart + 15) // 30 * 30))


def _counts(views: Views, threshold: float) -> tuple[dict[int, list[int]], list[int]]:
    unlike_self: dict[int, list[int]] = defaultdict(lambda: [0, 0])  # by angle: [unlike, views]
    like_other = [0, 0]
    for (posture, photo, side), kept_views in views.items():
        kept = [looks for _d, looks in kept_views]
        if len(kept) < 2:
            continue
        for (p, other_photo, other_side), later in views.items():
            if p != posture:
                continue
            for d, looks in later:
                if d > LATER_WITHIN_M:
                    continue
                nearest = min(distance(looks, k) for k in kept)
                if other_photo == photo and other_side != side:
                    bucket = unlike_self[_angle_bucket(side, other_side)]
                    bucket[0] += nearest > threshold
                    bucket[1] += 1
                elif other_photo != photo and _angle_bucket(side, other_side) <= 30:
                    like_other[0] += nearest <= threshold
                    like_other[1] += 1
    return unlike_self, like_other


def _share(counts: list[int]) -> str:
    return f"{counts[0]}/{counts[1]} ({counts[0] / counts[1]:.1%})" if counts[1] else "0/0"


def run() -> dict[str, Any]:
    detector = PersonDetector()
    try:
        views = _views(detector)
    finally:
        detector.close()
    figures: dict[str, Any] = {
        "views_with_a_torso": sum(len(v) for v in views.values()),
        "agent_threshold": DIFFERENT_ABOVE,
    }
    for threshold in THRESHOLDS:
        unlike_self, like_other = _counts(views, threshold)
        everyone = [sum(c[0] for c in unlike_self.values()), sum(c[1] for c in unlike_self.values())]
        figures[f"at {threshold:g}"] = {
            "same person from another side looks unlike the kept views": _share(everyone),
            "by degrees between the sides": {str(k): _share(v) for k, v in sorted(unlike_self.items())},
            "another photo within 45 degrees looks like them": _share(like_other),
        }
    return figures
