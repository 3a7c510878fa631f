"""Victim figures: real person photos (shipped inside registry packages) on simple bodies.

Each figure is a photo block (head and torso) plus a plain box for the rest of the body, posed
standing, sitting or lying (the lying photo is turned 90 degrees, as a person on the ground looks to
a low camera). The photos are public-domain/CC0 images that ship in scikit-image and matplotlib, so
nothing is fetched at run time.

The block is as deep as a torso and MuJoCo puts the photo on each of its faces, so a figure seen
side-on shows a narrow view of the photo, as a person shows their profile. The 4 cm panel it
replaced vanished edge-on: BlazePose found it in none of 180 side-on views at 2-6 m, where it now
finds 7-37% of standing and sitting figures, but only 3-7% of lying ones (seen from head or feet).
"""

import math
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import cv2
import numpy as np
import numpy.typing as npt

from artemis_sim.scene import SceneVictim

PHOTOS = ("astronaut", "grace_hopper", "cameraman")
ARM_LENGTH_M = 0.55
TORSO_HALF_DEPTH_M = 0.12  # chest depth of an adult, about 0.24 m


@cache
def photo_rgb(name: str) -> npt.NDArray[np.uint8]:
    """The named photo as an H x W x 3 uint8 array (from the package that ships it)."""
    if name == "astronaut":
        import skimage.data

        return np.ascontiguousarray(skimage.data.astronaut())  # type: ignore[no-untyped-call]
    if name == "cameraman":
        import skimage.data

        gray = skimage.data.camera()  # type: ignore[no-untyped-call]
        return np.ascontiguousarray(np.stack([gray] * 3, axis=-1))
    if name == "grace_hopper":
        from matplotlib import cbook

        path = Path(cbook.get_sample_data("grace_hopper.jpg", asfileobj=False))
        data = np.frombuffer(path.read_bytes(), dtype=np.uint8)
        bgr = cv2.imdecode(data, cv2.IMREAD_COLOR)
        return np.ascontiguousarray(cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB))
    raise ValueError(f"photo must be one of {PHOTOS}, got {name!r}")


def texture_png(name: str, lying: bool) -> bytes:
    """PNG bytes for MuJoCo's asset table; lying figures get the photo turned a quarter turn."""
    rgb = photo_rgb(name)
    if lying:
        rgb = np.ascontiguousarray(np.rot90(rgb))
    ok, png = cv2.imencode(".png", cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
    if not ok:
        raise RuntimeError(f"could not encode the {name} texture")
    return bytes(png.tobytes())


def texture_name(victim: SceneVictim) -> str:
    return f"{victim.photo}{'_lying' if victim.posture == 'lying' else ''}"


@dataclass(frozen=True)
class Part:
    """One box of a figure, in the figure's frame (x = the way it faces, z up), half-sizes in m."""

    name: str
    centre: tuple[float, float, float]
    half: tuple[float, float, float]
    material: str  # "photo" for the panel, else a plain colour name


def figure_parts(victim: SceneVictim) -> list[Part]:
    """The boxes that make up a victim, sized by victim.scale."""
    s = victim.scale
    if victim.posture == "standing":
        return [
            Part("panel", (0, 0, 1.34 * s), (TORSO_HALF_DEPTH_M, 0.28 * s, 0.34 * s), "photo"),
            Part("legs", (0, 0, 0.5 * s), (0.1, 0.17 * s, 0.5 * s), "cloth"),
        ]
    if victim.posture == "sitting":
        return [
            Part("panel", (0, 0, 0.79 * s), (TORSO_HALF_DEPTH_M, 0.28 * s, 0.34 * s), "photo"),
            Part("legs", (0.2 * s, 0, 0.22 * s), (0.25 * s, 0.2 * s, 0.22 * s), "cloth"),
        ]
    return [  # lying: the panel is the upper body seen side-on, the legs continue along the ground
        Part("panel", (0, 0, 0.3 * s), (TORSO_HALF_DEPTH_M, 0.34 * s, 0.28 * s), "photo"),
        Part("legs", (0, 0.78 * s, 0.14 * s), (0.1, 0.44 * s, 0.14 * s), "cloth"),
    ]


def arm_centre(victim: SceneVictim, raised: bool) -> tuple[float, float, float]:
    """Where the right arm box sits (figure frame): alongside the torso, or held up above it."""
    s = victim.scale
    panel = figure_parts(victim)[0]
    side = -(panel.half[1] + 0.06 * s)
    if victim.posture == "lying":
        top = panel.centre[2] + panel.half[2]
        return (0.04, side * 0.5, top + ARM_LENGTH_M * s / 2) if raised else (0.04, side, 0.1 * s)
    shoulder = panel.centre[2] + 0.1 * s
    lift = ARM_LENGTH_M * s / 2 if raised else -ARM_LENGTH_M * s / 2
    return (0.04, side, shoulder + lift)


def to_site(victim: SceneVictim, local: tuple[float, float, float]) -> tuple[float, float, float]:
    """A point of the figure's frame in site coordinates."""
    c, s = math.cos(victim.facing_rad), math.sin(victim.facing_rad)
    x, y, z = local
    return victim.x_m + c * x - s * y, victim.y_m + s * x + c * y, z
