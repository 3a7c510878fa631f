"""The decision layer: calibrated probabilities -> one acuity level, trading over- for under-triage.

Two rules, both thresholds on the calibrated probabilities:

1. Ordinal quantile: predict the least urgent level k whose chance of the patient being more
   urgent than k, P(level < k), is at most ``alpha``. ``alpha = 0.5`` is the median level; a
   smaller alpha predicts more urgent levels. It is the Bayes decision for a cost that charges
   each level of under-triage (1 - alpha) / alpha times a level of over-triage.
2. Critical guard: if P(level <= 2) >= ``critical`` the level is at most 2, so the rare, most
   urgent patients are not lost in the quantile of a mostly-benign distribution.

Both are chosen on validation rows only (``choose``) and shipped in the model metadata. The
selection keeps under-triage at or below the KTAS nurses' rate and over-triage within a cap, and
inside those buys as much levels-1-2 recall as it can: under-triage of the critical is the
deadly error at a mass-casualty incident, and unbounded over-triage swamps the few responders.
"""

from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from artemis_triage import features
from artemis_triage.training.arrays import Array

ALPHAS = tuple(np.round(np.arange(0.02, 0.51, 0.01), 2))
CRITICALS = (1.01, 0.6, 0.5, 0.4, 0.3, 0.25, 0.2, 0.15, 0.1, 0.075, 0.05)  # 1.01 = guard off


@dataclass(frozen=True)
class Decision:
    alpha: float = 0.5
    critical: float = 1.01

    def to_json(self) -> dict[str, Any]:
        return asdict(self)


def decide(proba: Array, decision: Decision) -> Array:
    # The serving code's function, so the thresholds mean the same in training and in triage-api.
    return features.decide(proba, decision.to_json())


def rates(y: Array, pred: Array) -> dict[str, float]:
    urgent = y <= 2
    return {
        "accuracy": float(np.mean(pred == y)),
        "under_triage": float(np.mean(pred > y)),
        "over_triage": float(np.mean(pred < y)),
        "recall_levels_1_2": float(np.mean(pred[urgent] <= 2)) if urgent.any() else 1.0,
    }


def choose(proba: Array, y: Array, max_under: float, max_over: float) -> Decision:
    """The validation point with under-triage <= max_under and over-triage <= max_over that has
    the best levels-1-2 recall (then accuracy). When no point meets both caps, the over-triage
    cap is relaxed in 1-point steps; the under-triage cap never is."""
    scored = [(d, rates(y, decide(proba, d))) for d in (Decision(a, c) for a in ALPHAS for c in CRITICALS)]
    cap = max_over
    while cap <= 1.0:
        ok = [
            (r["recall_levels_1_2"], r["accuracy"], d.critical, d)
            for d, r in scored
            if r["under_triage"] <= max_under and r["over_triage"] <= cap + 1e-12
        ]
        if ok:
            return max(ok, key=lambda t: t[:3])[3]  # ties: the more accurate, then the weaker guard
        cap += 0.01
    return Decision(alpha=min(ALPHAS), critical=min(CRITICALS))  # nothing meets the ceiling


def curve(proba: Array, y: Array) -> list[dict[str, float]]:
    """Under- vs over-triage as alpha sweeps (guard off): the trade-off curve of one model."""
    return [{"alpha": float(a), **rates(y, decide(proba, Decision(a)))} for a in ALPHAS]
