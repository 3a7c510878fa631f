"""Seeded MCI scenes as files, so that every run can be reproduced.

A scene is the site's extent, its rubble (axis-aligned boxes) and its victims (position, posture,
whether they walk or answer, and optionally the patient record that gives their ground truth).
"""

import math
import random
from pathlib import Path
from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field

from artemis_shared.messages import Identifier


class Box(BaseModel):
    model_config = ConfigDict(extra="forbid")

    x_min_m: float
    y_min_m: float
    x_max_m: float
    y_max_m: float

    def contains(self, x: float, y: float, margin: float = 0.0) -> bool:
        return (
            self.x_min_m - margin <= x <= self.x_max_m + margin
            and self.y_min_m - margin <= y <= self.y_max_m + margin
        )


class PatientRecord(BaseModel):
    """Ground truth bound to a victim: which real record, and the values a sensor would read."""

    model_config = ConfigDict(extra="forbid")

    source: str  # e.g. "ktas:row 17" or "nhamcs:2020:row 512"
    acuity: Annotated[int, Field(ge=1, le=5)]
    age_years: float | None = None
    heart_rate_bpm: float | None = None
    resp_rate_per_min: float | None = None
    spo2_pct: float | None = None
    systolic_bp_mmhg: float | None = None
    diastolic_bp_mmhg: float | None = None
    temperature_c: float | None = None
    complaint: str | None = None  # what the victim says hurts (KTAS: as written; NHAMCS: its RFV1 label)
    # The complaint's true category, where the record codes it (NHAMCS RFV1); else the mapper's
    # reading of ``complaint`` is the truth
    complaint_category: str | None = None
    mental_status: str | None = None  # AVPU as recorded (KTAS only)
    arrived_by_ambulance: bool | None = None


class SceneVictim(BaseModel):
    model_config = ConfigDict(extra="forbid")

    victim_id: Identifier
    x_m: float
    y_m: float
    posture: Literal["lying", "sitting", "standing"]
    walks: bool
    responsive: bool
    record: PatientRecord | None = None
    # How the figure looks in the rendered world (see artemis_sim.figures): which real photo,
    # its size relative to an adult, and which way it faces. Defaults keep old scene files valid.
    photo: Literal["astronaut", "grace_hopper", "cameraman"] = "astronaut"
    scale: Annotated[float, Field(ge=0.5, le=1.5)] = 1.0
    facing_rad: Annotated[float, Field(ge=-math.pi, le=math.pi)] = 0.0


class Scene(BaseModel):
    model_config = ConfigDict(extra="forbid")

    name: str
    seed: int
    width_m: Annotated[float, Field(gt=0)]
    height_m: Annotated[float, Field(gt=0)]
    rubble: list[Box]
    victims: list[SceneVictim]

    def save(self, path: Path) -> None:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(self.model_dump_json(indent=2))

    @classmethod
    def load(cls, path: Path) -> "Scene":
        return cls.model_validate_json(path.read_text())


def _random_box(rng: random.Random, width: float, height: float) -> Box:
    w, h = rng.uniform(0.5, 4.0), rng.uniform(0.5, 4.0)
    x, y = rng.uniform(0, width - w), rng.uniform(0, height - h)
    return Box(x_min_m=x, y_min_m=y, x_max_m=x + w, y_max_m=y + h)


def _free_point(rng: random.Random, scene_w: float, scene_h: float, rubble: list[Box]) -> tuple[float, float]:
    for _ in range(10_000):
        x, y = rng.uniform(1, scene_w - 1), rng.uniform(1, scene_h - 1)
        if not any(box.contains(x, y, margin=0.8) for box in rubble):
            return x, y
    raise ValueError("no free ground left for a victim: use fewer rubble boxes")


def _looks(seed: int, victim: SceneVictim) -> SceneVictim:
    """Photo, scale and facing from a generator of their own, so positions stay what they were."""
    rng = random.Random(f"{seed}:{victim.victim_id}:looks")
    return victim.model_copy(
        update={
            "photo": rng.choice(["astronaut", "grace_hopper", "cameraman"]),
            "scale": round(rng.uniform(0.85, 1.15), 3),
            "facing_rad": round(rng.uniform(-math.pi, math.pi), 3),
        }
    )


def generate_scene(
    seed: int, victims: int, width_m: float = 40, height_m: float = 40, rubble: int = 25
) -> Scene:
    """Rubble first, then victims on free ground, all from one seeded generator."""
    rng = random.Random(seed)
    boxes = [_random_box(rng, width_m, height_m) for _ in range(rubble)]
    people = []
    for index in range(victims):
        x, y = _free_point(rng, width_m, height_m, boxes)
        posture = rng.choice(["lying", "lying", "sitting", "standing"])
        people.append(
            SceneVictim(
                victim_id=f"v{index + 1}",
                x_m=round(x, 2),
                y_m=round(y, 2),
                posture=posture,
                walks=posture == "standing" and rng.random() < 0.7,
                responsive=rng.random() < 0.85,
            )
        )
    people = [_looks(seed, person) for person in people]
    return Scene(
        name=f"seed-{seed}", seed=seed, width_m=width_m, height_m=height_m, rubble=boxes, victims=people
    )
