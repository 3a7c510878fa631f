"""Triage metrics: the paper's Table 1 layout plus what matters at a mass-casualty incident.

Levels are 1 (most urgent) .. 5. Under-triage = predicted level numerically higher (less urgent)
than the reference level; over-triage = lower. These are the definitions used in
``ktas/PROVENANCE.md`` for the nurses, so model and nurse figures compare directly.
"""

from typing import Any

import numpy as np
from sklearn.metrics import cohen_kappa_score, confusion_matrix, precision_recall_fscore_support

from artemis_triage.training.arrays import Array

LEVELS = (1, 2, 3, 4, 5)


def expected_calibration_error(proba: Array, y: Array, bins: int = 15) -> float:
    """Top-label ECE with equal-width confidence bins (Guo et al. 2017)."""
    confidence = proba.max(axis=1)
    correct = (proba.argmax(axis=1) + 1) == y
    edges = np.linspace(0.0, 1.0, bins + 1)
    which = np.clip(np.digitize(confidence, edges[1:-1]), 0, bins - 1)
    total = 0.0
    for b in range(bins):
        mask = which == b
        if mask.any():
            total += mask.mean() * abs(correct[mask].mean() - confidence[mask].mean())
    return float(total)


def reliability(proba: Array, y: Array, bins: int = 10) -> dict[str, list[float]]:
    """Per confidence bin: mean confidence, accuracy and count, for the reliability plot."""
    confidence = proba.max(axis=1)
    correct = (proba.argmax(axis=1) + 1) == y
    which = np.clip(np.digitize(confidence, np.linspace(0, 1, bins + 1)[1:-1]), 0, bins - 1)
    out: dict[str, list[float]] = {"confidence": [], "accuracy": [], "count": []}
    for b in range(bins):
        mask = which == b
        if mask.any():
            out["confidence"].append(float(confidence[mask].mean()))
            out["accuracy"].append(float(correct[mask].mean()))
            out["count"].append(float(mask.sum()))
    return out


def per_level(y: Array, pred: Array) -> list[dict[str, float]]:
    precision, recall, f1, support = precision_recall_fscore_support(
        y, pred, labels=list(LEVELS), zero_division=0
    )
    return [
        {"level": lvl, "precision": float(p), "recall": float(r), "f1": float(f), "support": int(s)}
        for lvl, p, r, f, s in zip(LEVELS, precision, recall, f1, support, strict=True)
    ]


def _f1_summary(y: Array, pred: Array) -> tuple[float, float]:
    _, _, f1, support = precision_recall_fscore_support(y, pred, labels=list(LEVELS), zero_division=0)
    return float(f1.mean()), float(np.average(f1, weights=support))


def summary(y: Array, pred: Array, proba: Array | None = None) -> dict[str, Any]:
    """Every scalar the report uses, for one set of predictions."""
    y, pred = np.asarray(y, dtype=int), np.asarray(pred, dtype=int)
    errors = pred != y
    macro_f1, weighted_f1 = _f1_summary(y, pred)
    urgent = y <= 2
    out: dict[str, Any] = {
        "n": int(y.size),
        "accuracy": float(np.mean(~errors)),
        "macro_f1": macro_f1,
        "weighted_f1": weighted_f1,
        "quadratic_kappa": float(cohen_kappa_score(y, pred, weights="quadratic", labels=list(LEVELS))),
        "under_triage": float(np.mean(pred > y)),
        "over_triage": float(np.mean(pred < y)),
        "adjacent_error_share": float(np.mean(np.abs(pred - y)[errors] == 1)) if errors.any() else 0.0,
        "recall_levels_1_2": float(np.mean(pred[urgent] <= 2)) if urgent.any() else float("nan"),
        "recall_level_1": float(np.mean(pred[y == 1] == 1)) if (y == 1).any() else float("nan"),
        "per_level": per_level(y, pred),
        "confusion": confusion_matrix(y, pred, labels=list(LEVELS)).tolist(),
    }
    if proba is not None:
        out["ece"] = expected_calibration_error(proba, y)
    return out


def mean_and_sd(runs: list[dict[str, Any]]) -> dict[str, Any]:
    """Scalars averaged over repeats (with their standard deviation); confusion matrices summed."""
    keys = [k for k, v in runs[0].items() if isinstance(v, float | int) and k != "n"]
    out: dict[str, Any] = {"n": runs[0]["n"], "repeats": len(runs)}
    for key in keys:
        values = np.array([run[key] for run in runs], dtype=float)
        out[key] = float(values.mean())
        out[f"{key}_sd"] = float(values.std(ddof=1)) if len(runs) > 1 else 0.0
    out["confusion"] = np.sum([run["confusion"] for run in runs], axis=0).tolist()
    out["per_level"] = [
        {k: float(np.mean([run["per_level"][i][k] for run in runs])) for k in runs[0]["per_level"][i]}
        for i in range(len(LEVELS))
    ]
    return out
