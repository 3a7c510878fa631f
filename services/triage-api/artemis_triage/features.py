"""TriageRequest fields -> the model's input vector. Shared by training and serving.

Training builds every row through ``encode_rows`` and serving calls ``encode`` on the request,
with the same ``spec`` (the ``preprocessing`` block of ``models/model.json``), so the two cannot
drift. Only numpy and the shared complaint mapper are imported here: triage-api serves with it.

The vector, in order (``feature_names(spec)`` spells it out):

* each continuous input, clipped to a fixed plausible range, missing values replaced by the
  training median, then z-scored with the training split's mean and standard deviation;
* one missing-indicator per continuous input (a vital the robot could not read is information:
  NHAMCS leaves SpO2 blank more often for the least urgent visits);
* ESI danger-zone flags (AHRQ ESI v4: age-banded heart and breathing rate limits, SpO2 < 92),
  and fever (>= 38 C), each 0 when the vital is missing;
* sex (female, male; unknown and missing are both zeros);
* AVPU mental status one-hot plus a missing flag (NHAMCS never records it);
* injury (0/1) plus a missing flag;
* the complaint category, one-hot over ``artemis_shared.complaints.CATEGORY_NAMES``.

A row may carry ``complaint_category`` instead of free text: NHAMCS complaints are already coded
(RFV codes, mapped by ``complaints.category_for_rfv``); any other caller sends ``chief_complaint``.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from typing import Any, Final

import numpy as np
import numpy.typing as npt

from artemis_shared import complaints

SPEC_VERSION: Final = 1
CONTINUOUS: Final[tuple[str, ...]] = (
    "age_years",
    "heart_rate_bpm",
    "resp_rate_per_min",
    "spo2_pct",
    "systolic_bp_mmhg",
    "diastolic_bp_mmhg",
    "temperature_c",
    "pain_0_10",
    "shock_index",
)
# Beyond these the training data has (almost) no rows, so a value outside says "extreme"
# and no more; clipping keeps a sensor glitch from driving the network far off its inputs.
CLIP: Final[dict[str, tuple[float, float]]] = {
    "age_years": (0.0, 100.0),
    "heart_rate_bpm": (20.0, 250.0),
    "resp_rate_per_min": (4.0, 60.0),
    "spo2_pct": (50.0, 100.0),
    "systolic_bp_mmhg": (40.0, 280.0),
    "diastolic_bp_mmhg": (20.0, 180.0),
    "temperature_c": (30.0, 43.0),
    "pain_0_10": (0.0, 10.0),
    "shock_index": (0.2, 3.0),
}
FLAGS: Final[tuple[str, ...]] = ("danger_heart_rate", "danger_resp_rate", "spo2_below_92", "fever")
SEXES: Final[tuple[str, ...]] = ("female", "male")
MENTAL: Final[tuple[str, ...]] = ("alert", "verbal", "pain", "unresponsive")
# ESI v4 decision point D, by age: (age below, heart rate over, respiratory rate over).
DANGER_ZONE: Final = ((0.25, 180.0, 50.0), (3.0, 160.0, 40.0), (8.0, 140.0, 30.0), (math.inf, 100.0, 20.0))


def _number(value: Any) -> float:
    """A float, or NaN for None / NaN / anything non-numeric (pandas hands us NaN for blanks)."""
    if value is None or isinstance(value, str):
        return math.nan
    number = float(value)
    return number if math.isfinite(number) else math.nan


def _text(value: Any) -> str | None:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return None
    return str(value)


def complaint_category(fields: Mapping[str, Any]) -> str:
    coded = _text(fields.get("complaint_category"))
    if coded is not None:
        return coded
    return complaints.primary(_text(fields.get("chief_complaint")))


def raw_continuous(fields: Mapping[str, Any]) -> list[float]:
    """The continuous inputs in ``CONTINUOUS`` order, NaN where missing, before clipping."""
    values = {name: _number(fields.get(name)) for name in CONTINUOUS[:-1]}
    sbp, hr = values["systolic_bp_mmhg"], values["heart_rate_bpm"]
    # Shock index = HR / SBP; a classic single number for hidden shock in trauma. No measurable
    # pressure with a pulse is the most shocked reading (clipped to the top), not a missing one:
    # imputed, a child's SBP 0 read as normal and came out less urgent than an SBP of 1.
    values["shock_index"] = hr / sbp if sbp > 0 else (math.inf if sbp == 0 and hr > 0 else math.nan)
    return [values[name] for name in CONTINUOUS]


def _flags(fields: Mapping[str, Any]) -> list[float]:
    age = _number(fields.get("age_years"))
    age = 30.0 if math.isnan(age) else age  # unknown age: adult limits (the common case)
    _, hr_limit, rr_limit = next(band for band in DANGER_ZONE if age < band[0])
    hr, rr = _number(fields.get("heart_rate_bpm")), _number(fields.get("resp_rate_per_min"))
    spo2, temp = _number(fields.get("spo2_pct")), _number(fields.get("temperature_c"))
    # Comparisons with NaN are False, so a missing vital never raises a flag.
    return [float(hr > hr_limit), float(rr > rr_limit), float(spo2 < 92.0), float(temp >= 38.0)]


def _one_hot(value: str | None, levels: Sequence[str]) -> list[float]:
    return [float(value == level) for level in levels]


def _categorical(fields: Mapping[str, Any], categories: Sequence[str]) -> list[float]:
    mental = _text(fields.get("mental_status"))
    injury = _number(fields.get("injury"))
    return [
        *_one_hot(_text(fields.get("sex")), SEXES),
        *_one_hot(mental, MENTAL),
        float(mental not in MENTAL),
        0.0 if math.isnan(injury) else float(injury > 0),
        float(math.isnan(injury)),
        *_one_hot(complaint_category(fields), categories),
    ]


def _scale(raw: Sequence[float], spec: Mapping[str, Any]) -> list[float]:
    scaled = []
    for value, column in zip(raw, spec["continuous"], strict=True):
        low, high = column["clip"]
        filled = column["impute"] if math.isnan(value) else min(max(value, low), high)
        scaled.append((filled - column["mean"]) / column["std"])
    return scaled


def encode(fields: Mapping[str, Any], spec: Mapping[str, Any]) -> npt.NDArray[np.float32]:
    """One request (TriageRequest field names; every field optional) -> float32 vector."""
    raw = raw_continuous(fields)
    missing = [float(math.isnan(v)) for v in raw[: len(CONTINUOUS) - 1]]
    vector = [
        *_scale(raw, spec),
        *missing,
        *_flags(fields),
        *_categorical(fields, spec["complaint_categories"]),
    ]
    return np.asarray(vector, dtype=np.float32)


def encode_rows(rows: Iterable[Mapping[str, Any]], spec: Mapping[str, Any]) -> npt.NDArray[np.float32]:
    return np.stack([encode(row, spec) for row in rows]).astype(np.float32)


def feature_names(spec: Mapping[str, Any]) -> list[str]:
    return [
        *(f"z_{c}" for c in CONTINUOUS),
        *(f"missing_{c}" for c in CONTINUOUS[:-1]),
        *FLAGS,
        *(f"sex_{s}" for s in SEXES),
        *(f"mental_{m}" for m in MENTAL),
        "missing_mental_status",
        "injury",
        "missing_injury",
        *(f"complaint_{c}" for c in spec["complaint_categories"]),
    ]


def _column_stats(values: npt.NDArray[np.float64], name: str) -> dict[str, Any]:
    low, high = CLIP[name]
    observed = np.clip(values[~np.isnan(values)], low, high)
    median = float(np.median(observed)) if observed.size else (low + high) / 2
    filled = np.where(np.isnan(values), median, np.clip(values, low, high))
    std = float(filled.std())
    return {
        "name": name,
        "clip": [low, high],
        "impute": median,
        "mean": float(filled.mean()),
        "std": std if std > 1e-9 else 1.0,
    }


def fit(rows: Iterable[Mapping[str, Any]]) -> dict[str, Any]:
    """The preprocessing spec from the training rows only (medians, means, standard deviations)."""
    raw = np.asarray([raw_continuous(row) for row in rows], dtype=np.float64)
    spec: dict[str, Any] = {
        "version": SPEC_VERSION,
        "continuous": [_column_stats(raw[:, i], name) for i, name in enumerate(CONTINUOUS)],
        **vocabulary(),
    }
    spec["feature_names"] = feature_names(spec)
    return spec


def vocabulary() -> dict[str, Any]:
    """What this code encodes categories and flags by, as a spec records it (JSON: no infinity)."""
    return {
        "complaint_categories": list(complaints.CATEGORY_NAMES),
        "sex_levels": list(SEXES),
        "mental_status_levels": list(MENTAL),
        "danger_zone": [list(band) for band in DANGER_ZONE[:-1]] + [[None, *DANGER_ZONE[-1][1:]]],
    }


def decide(probabilities: npt.ArrayLike, decision: Mapping[str, Any]) -> npt.NDArray[np.int64]:
    """The decision layer (``decision`` block of model.json): calibrated P(level) -> level.

    Ordinal quantile: the least urgent level k with P(level < k) <= alpha (alpha 0.5 = median;
    smaller alpha = more urgent). Critical guard: P(level <= 2) >= critical caps the level at 2.
    Works on one row (shape (5,)) or a batch (shape (n, 5)).
    """
    proba = np.atleast_2d(np.asarray(probabilities, dtype=np.float64))
    cumulative = np.cumsum(proba, axis=1)
    level = (cumulative > float(decision["alpha"])).argmax(axis=1) + 1
    guarded = cumulative[:, 1] >= float(decision["critical"])
    out: npt.NDArray[np.int64] = np.where(guarded, np.minimum(level, 2), level).astype(np.int64)
    return out if np.ndim(probabilities) > 1 else out[:1]
