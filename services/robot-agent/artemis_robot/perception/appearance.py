"""Does a sighting look like a person already reached? The colours of the torso, against every view
kept of that person.

The line-of-sight test (search/revisit.py) takes anyone seen along a line that passes within 1.5 m
of a reached person for that person, however far beyond them (the image range is too rough to
say): their reported place is dead-reckoned, so a tighter circle would send the robot back to
people it has already interviewed. But people lie close together at an incident, or one behind
another: in one whole-scenario run, robot-1 set out for a person 5.6 m beyond one it had reached,
on a sighting the line test alone would have set aside, and reached them.

What the camera can add is what the person looks like. The robot keeps the torso colours (a
hue-saturation-value histogram of the box between shoulders and hips) of every sighting on its way
to a person. A later sighting on that person's line is someone else only when it is unlike every
kept view. On the simulator's rendered figures (``python bench/run.py appearance``: three photos,
three postures, 1.2-5 m, eleven sides; the views kept from one side, later views within 4 m):

- another photo seen from within 45 degrees of that side looked like them in 4 of 3,771 views;
- but the same figure from another side looked unlike them in 24% of views (1 of 159 from
  within 15 degrees of that side, 15% from 15-44 degrees, 49% from 90 degrees).

So the test is used with care (mission/agent.py): an approach it begins ends at the first view
that looks like the reached person, and one that arrives within 1 m of them was them; either way
the approach's views are kept with them, so that side does not set the robot off again. It only
lifts the line-of-sight test, never adds to it: a sighting with no torso in view, or a person
reached with no views kept (a peer's report), stays as before. Two people dressed alike are still
taken for one.
"""

from collections.abc import Sequence

import cv2
import numpy as np
import numpy.typing as npt

from artemis_shared.messages import Landmark

Appearance = npt.NDArray[np.float32]

_TORSO = (11, 12, 23, 24)  # shoulders and hips
_SHRINK = 0.2  # of the box on each side: the edges hold background and arms
_MIN_PIXELS = 64  # a torso smaller than this says nothing about its colours
_BINS = (8, 3, 4)  # hue, saturation, value
_RANGES = [0, 180, 0, 256, 0, 256]
# Bhattacharyya distance of a sighting to the nearest kept view; above it, someone else.
DIFFERENT_ABOVE = 0.5
KEPT_VIEWS = 40  # of one person; sightings come at a few a second while approaching


def torso_colours(rgb: npt.NDArray[np.uint8], landmarks: Sequence[Landmark]) -> Appearance | None:
    """The normalised colour histogram of the torso, or None when too little of it is in view."""
    h, w = rgb.shape[:2]
    xs = [landmarks[i].x * w for i in _TORSO]
    ys = [landmarks[i].y * h for i in _TORSO]
    dx, dy = (max(xs) - min(xs)) * _SHRINK, (max(ys) - min(ys)) * _SHRINK
    x0, x1 = int(max(0.0, min(xs) + dx)), int(min(float(w), max(xs) - dx))
    y0, y1 = int(max(0.0, min(ys) + dy)), int(min(float(h), max(ys) - dy))
    if (x1 - x0) * (y1 - y0) < _MIN_PIXELS or x1 <= x0 or y1 <= y0:
        return None
    hsv = cv2.cvtColor(np.ascontiguousarray(rgb[y0:y1, x0:x1]), cv2.COLOR_RGB2HSV)
    hist = cv2.calcHist([hsv], [0, 1, 2], None, list(_BINS), _RANGES).flatten().astype(np.float32)
    return hist / float(hist.sum())


def distance(a: Appearance, b: Appearance) -> float:
    """Bhattacharyya distance: 0 for the same colours, 1 for none in common."""
    return float(cv2.compareHist(a, b, cv2.HISTCMP_BHATTACHARYYA))


def looks_different(kept: Sequence[Appearance], view: Appearance | None) -> bool:
    """True only when there is a view and it is unlike every kept one; no evidence is no."""
    if view is None or not kept:
        return False
    return min(distance(view, k) for k in kept) > DIFFERENT_ABOVE
