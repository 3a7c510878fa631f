"""Bind scene victims to real patient records (NHAMCS 2020, the triage model's test year, or KTAS).

Rows come through the triage package's loaders (``artemis_triage.training.nhamcs.load_year`` and
``ktas.load``), which read the data in place from ``ARTEMIS_DATA_DIR`` (default ``../shared/data``)
and cache only under the ignored ``.cache/``. A bound scene holds patient values, so it is written
only to ``var/`` or a temporary folder, never into the tracked tree (``check_output_path``).

What the record decides about the figure, and why:
* cannot answer: KTAS mental status "pain" or "unresponsive" (AVPU P/U do not respond to voice).
  NHAMCS records no mental status: a level-1 record keeps the scene's own draw, and any other
  record answers, because an unresponsive patient is level 1 by definition (ESI decision point A)
  — a silent level-4 victim would make the robot's right answer (level 1) count as over-triage.
* walks: a walk-in arrival (not by ambulance) with acuity 3-5, the START "walking wounded"
  proxy; a victim who walks stands, one who cannot answer lies.
* what hurts: KTAS victims say their chief complaint as written. NHAMCS victims say their first
  reason for visit in the NCHS code list's words ("Shortness of breath", "Knee pain, ache,
  soreness, discomfort"), not the category the model uses: saying the category ("It is limb joint
  pain") would hand the robot's complaint mapper its answer. The category of the code stays the
  truth the scorer holds the robot to. A code the 2016-2019 list lacks is said as its category.
NHAMCS 2020 is the held-out year; KTAS rows are all used in the model's cross-validation, so a
KTAS-bound scene tests the robot, not the model's generalisation.
"""

import math
import random
import re
from collections.abc import Iterable
from pathlib import Path
from typing import Any, Literal

from artemis_sim.scene import PatientRecord, Scene, SceneVictim

RecordSource = Literal["ktas", "nhamcs2020"]
REPO_ROOT = Path(__file__).resolve().parents[2]
_VITALS = (
    "heart_rate_bpm",
    "resp_rate_per_min",
    "spo2_pct",
    "systolic_bp_mmhg",
    "diastolic_bp_mmhg",
    "temperature_c",
)


class RecordsUnavailableError(RuntimeError):
    """The triage loaders or the data they read are not usable here."""


def _frame(source: RecordSource) -> Any:
    try:
        if source == "ktas":
            from artemis_triage.training import ktas

            return ktas.load()
        from artemis_triage.training import nhamcs

        frame = nhamcs.load_year(2020)
        labels = nhamcs.rfv_labels()
        whole = whole_words(labels.values())
        frame["reason_for_visit"] = frame["rfv1"].map(lambda code: spoken_reason(labels.get(code), whole))
        return frame
    except (ImportError, OSError, KeyError, ValueError) as exc:
        raise RecordsUnavailableError(
            f"cannot read {source} records through artemis_triage.training ({type(exc).__name__}: {exc}); "
            "install the 'train' extra and check ARTEMIS_DATA_DIR"
        ) from exc


def _number(value: Any) -> float | None:
    return None if value is None or (isinstance(value, float) and math.isnan(value)) else float(value)


def _text(value: Any) -> str | None:
    return None if value is None or (isinstance(value, float) and math.isnan(value)) else str(value)


# The code list's shorthand, as a person would say it; "not otherwise specified" is said by nobody.
_SAID_AS = {"oth": "other", "relat": "related", "nos": "", "nec": ""}
_DANGLING = {"and", "or", "of", "to", "the", "due", "in", "on", "by", "for", "any", "an", "a"}


def _words(label: str) -> list[str]:
    return re.findall(r"[A-Za-z0-9']+", label.removesuffix("..."))


def whole_words(labels: Iterable[str]) -> frozenset[str]:
    """Every word of the labels the list did not cut: the words a cut label may end in whole."""
    return frozenset(w.lower() for label in labels if not label.endswith("...") for w in _words(label))


def spoken_reason(label: str | None, whole: frozenset[str]) -> str | None:
    """A code list label as said aloud: its 40-character cut and shorthand undone. A cut label's last
    word stays if the list uses it elsewhere ("... of head..."), else the cut split it ("discom...")."""
    if not label:
        return None
    words = _words(label)
    if label.endswith("...") and words and words[-1].lower() not in whole:
        words.pop()
    said = [w for w in (_SAID_AS.get(w.lower(), w) for w in words) if w]
    while said and said[-1].lower() in _DANGLING:
        said.pop()
    return " ".join(said).lower() or None


def record_from_row(source: RecordSource, index: int, row: dict[str, Any]) -> PatientRecord:
    category = None if source == "ktas" else _text(row.get("complaint_category"))
    if source == "ktas":
        complaint = _text(row.get("chief_complaint"))
    else:
        complaint = _text(row.get("reason_for_visit")) or category
    ambulance = _number(row.get("arrived_by_ambulance"))
    return PatientRecord(
        source=f"ktas:row {index}" if source == "ktas" else f"nhamcs:2020:row {index}",
        acuity=int(row["label"]),
        age_years=_number(row.get("age_years")),
        complaint=complaint,
        complaint_category=category,
        mental_status=_text(row.get("mental_status")),
        arrived_by_ambulance=None if ambulance is None else ambulance > 0.5,
        **{name: _number(row.get(name)) for name in _VITALS},
    )


def load_records(source: RecordSource, count: int, seed: int) -> list[PatientRecord]:
    """count distinct rows drawn with a seeded generator (the same seed gives the same patients)."""
    frame = _frame(source)
    if count > len(frame):
        raise ValueError(f"{source} has only {len(frame)} rows")
    rows = random.Random(f"{seed}:{source}:records").sample(range(len(frame)), count)
    return [record_from_row(source, i, frame.iloc[i].to_dict()) for i in rows]


def _bound(victim: SceneVictim, record: PatientRecord) -> SceneVictim:
    responsive = victim.responsive or record.acuity >= 2
    if record.mental_status is not None:
        responsive = record.mental_status in ("alert", "verbal")
    walks = responsive and record.arrived_by_ambulance is False and record.acuity >= 3
    posture = "standing" if walks else ("lying" if not responsive else victim.posture)
    if posture == "standing" and not walks and record.acuity <= 2:
        posture = "sitting"  # an emergent patient who cannot walk is not on their feet
    return victim.model_copy(
        update={"record": record, "responsive": responsive, "walks": walks, "posture": posture}
    )


def bind_records(scene: Scene, source: RecordSource) -> Scene:
    records = load_records(source, len(scene.victims), scene.seed)
    victims = [_bound(v, r) for v, r in zip(scene.victims, records, strict=True)]
    return scene.model_copy(update={"victims": victims, "name": f"{scene.name}-{source}"})


def check_output_path(path: Path) -> None:
    """A scene with patient records may go to var/, .cache/ or outside the repository only."""
    target = path.resolve()
    # Only the tree matters: outside it (a temporary folder, a field laptop's disk) anything goes. The
    # repository itself may live under /tmp (a CI clone), so "under the temp folder" proves nothing.
    allowed = [REPO_ROOT / "var", REPO_ROOT / ".cache"]
    if target.is_relative_to(REPO_ROOT) and not any(target.is_relative_to(a) for a in allowed):
        raise ValueError(
            f"{path}: scenes with patient records go to var/ or a temporary folder, never the tree"
        )
