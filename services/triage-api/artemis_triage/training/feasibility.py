"""Can any decision layer on a model's probabilities meet the KTAS operating-point goal at all?

The goal (issue #3): under-triage <= the nurses' 10.3%, over-triage <= 25% and levels-1-2 recall
>= 95%. Here every threshold is chosen on the very rows it is scored on (an oracle), so each figure
is an OPTIMISTIC BOUND on what one rule of a family (one set of thresholds for every row) can do
with these probabilities, never an operating point: any such rule chosen on other rows scores no
better on these rows. If even the bound cannot reach the goal, no rule of that family can, and the
goal needs a better model rather than a better decision layer. (The shipped out-of-fold figures
use thresholds chosen per fold, a different rule in each of the ten folds, which a single-rule
bound does not strictly cover.)

Two families of rules, each a function of one row's five probabilities:

* ``shipped``: the serving rule ``features.decide`` (ordinal quantile ``alpha``, critical guard
  ``critical``) on a grid about four times finer than ``decision.choose``'s.
* ``urgent_first``: a row is urgent when P(level <= 2) >= ``t`` (every distinct value tried); an
  urgent row is level 1 when P(level 1) > ``a1``, else 2; any other row gets the quantile level at
  ``a3``, but never more urgent than 3. Its three thresholds are free, so it contains the shipped
  family (``t = min(alpha, critical)``, ``a1 = a3 = alpha``): its bound is at least as high.

Both put a row at level <= 2 exactly when P(level <= 2) clears a threshold. For calibrated
probabilities that is the ranking that keeps the most urgent patients for a given number of
non-urgent ones flagged (Neyman-Pearson), so ``over_floor`` — the non-urgent rows flagged at the
threshold that first reaches the recall target — bounds the over-triage of any such rule.

Rates pool the rows of every repeat (equal sizes: the same as the mean over repeats).
"""

from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np

from artemis_triage.training.arrays import Array
from artemis_triage.training.decision import Decision, decide

ALPHAS = tuple(np.round(np.arange(0.005, 0.9951, 0.005), 3))
CRITICALS = (1.01, *np.round(np.arange(0.995, 0.0, -0.005), 3))  # 1.01 = guard off
EPS = 1e-12
OBJECTIVES = ("max_recall", "min_over", "goal")


@dataclass(frozen=True)
class Caps:
    max_under: float = 0.1034  # the KTAS nurses' under-triage, as in the goal table
    max_over: float = 0.25
    min_recall: float = 0.95


@dataclass(frozen=True)
class Block:
    """Candidate rules, all arrays of one shape: counts over the rows and the rules' parameters."""

    under: Array
    over: Array
    correct: Array
    urgent_kept: Array  # urgent rows (levels 1-2) predicted at level <= 2 (may be one number)
    params: dict[str, Array]  # each broadcastable to the counts' shape


@dataclass(frozen=True)
class Limits:
    """The caps as counts over ``n`` rows, ``n_urgent`` of them at levels 1-2."""

    n: int
    n_urgent: int
    max_under: int
    max_over: int
    min_kept: int

    @classmethod
    def of(cls, y: Array, caps: Caps) -> "Limits":
        n, n_urgent = len(y), int(np.sum(y <= 2))
        return cls(
            n,
            n_urgent,
            int(np.floor(caps.max_under * n + 1e-9)),
            int(np.floor(caps.max_over * n + 1e-9)),
            int(np.ceil(caps.min_recall * n_urgent - 1e-9)),
        )


def _pool(proba: Array, y: Array) -> tuple[Array, Array]:
    """Stack the repeats of out-of-fold probabilities (shape (repeats, n, 5)) as rows."""
    flat = np.asarray(proba, dtype=np.float64).reshape(-1, 5)  # float64, as features.decide
    return flat, np.tile(np.asarray(y, dtype=int), len(flat) // len(y))


def _counts(pred: Array, y: Array) -> tuple[Array, Array, Array, Array]:
    """Per candidate (axis 0) over the rows (axis 1): under, over, correct, urgent kept <= 2."""
    return (
        (pred > y).sum(axis=1),
        (pred < y).sum(axis=1),
        (pred == y).sum(axis=1),
        ((pred <= 2) & (y <= 2)).sum(axis=1),
    )


def shipped_blocks(proba: Array, y: Array) -> Iterator[Block]:
    """One block per alpha, one candidate per critical."""
    critical = np.array(CRITICALS)
    guard = np.cumsum(proba, axis=1)[None, :, 1] >= critical[:, None]  # as features.decide
    for alpha in ALPHAS:
        level = decide(proba, Decision(float(alpha)))
        pred = np.where(guard, np.minimum(level, 2), level)
        under, over, correct, kept = _counts(pred, y)
        yield Block(under, over, correct, kept, {"alpha": np.array(alpha), "critical": critical})


def _prefix(hit: Array) -> Array:
    """Row-wise running sums with a leading zero row: _prefix(h)[k] sums the first k rows."""
    return np.vstack([np.zeros((1, hit.shape[1]), dtype=int), np.cumsum(hit, axis=0)])


def _cuts(score: Array) -> list[int]:
    """Prefix lengths of rows sorted by descending score that a threshold can produce (no tie split)."""
    return [k for k in range(len(score) + 1) if k in (0, len(score)) or score[k - 1] > score[k]]


def urgent_first_blocks(proba: Array, y: Array, lim: Limits) -> Iterator[Block]:
    """One block per threshold t on P(level <= 2); candidates over a1 (axis 0) x a3 (axis 1).

    Only pruning that cannot lose a qualifying candidate: every urgent row left below the threshold
    is under-triaged and every non-urgent row above it over-triaged, whatever a1 and a3 are."""
    p2 = np.cumsum(proba, axis=1)[:, 1]
    order = np.argsort(-p2, kind="stable")
    proba, y, p2 = proba[order], y[order], p2[order]
    a = np.array(ALPHAS)
    as_urgent = np.where(proba[:, :1] > a[None, :], 1, 2)  # (rows, a1)
    as_other = np.maximum(3, np.stack([decide(proba, Decision(float(x))) for x in a], axis=1))  # (rows, a3)
    col = y[:, None]
    flagged = [_prefix(as_urgent > col), _prefix(as_urgent < col), _prefix(as_urgent == col)]
    other = [_prefix(as_other > col), _prefix(as_other < col), _prefix(as_other == col)]
    kept = np.concatenate([[0], np.cumsum(y <= 2)])
    for k in _cuts(p2):
        if lim.n_urgent - kept[k] > lim.max_under or (k - kept[k] > lim.max_over and kept[k] < lim.min_kept):
            continue
        (fu, fo, fc), (ou, oo, oc) = (f[k] for f in flagged), (o[-1] - o[k] for o in other)
        i1, i3 = fu <= lim.max_under, ou <= lim.max_under
        if not (i1.any() and i3.any()):
            continue
        under, over, correct = (f[i1][:, None] + o[i3][None, :] for f, o in ((fu, ou), (fo, oo), (fc, oc)))
        params = {"t": np.array(p2[k - 1] if k else 1.01), "a1": a[i1][:, None], "a3": a[i3][None, :]}
        yield Block(under, over, correct, np.array(kept[k]), params)


def _objectives(b: Block, lim: Limits) -> dict[str, tuple[Array, Array]]:
    """Per objective: which candidates qualify, and one integer key to maximise (primary * (n + 1)
    + secondary, both counts, so the secondary only breaks ties)."""
    under_ok, over_ok, recall_ok = (
        b.under <= lim.max_under,
        b.over <= lim.max_over,
        b.urgent_kept >= lim.min_kept,
    )
    m = lim.n + 1
    return {
        # the most levels-1-2 recall within both caps, then the most accurate
        "max_recall": (under_ok & over_ok, b.urgent_kept * m + b.correct),
        # the least over-triage with under-triage capped and the recall target met
        "min_over": (under_ok & recall_ok, (lim.n - b.over) * m + b.correct),
        # the most accurate rule meeting all three (the moonshot's exact >= 70% is read here)
        "goal": (under_ok & over_ok & recall_ok, b.correct * m + b.urgent_kept),
    }


def _point(b: Block, i: int, lim: Limits) -> dict[str, float]:
    def at(a: Array) -> float:
        return float(np.broadcast_to(a, b.under.shape).ravel()[i])

    return {
        "accuracy": at(b.correct) / lim.n,
        "under_triage": at(b.under) / lim.n,
        "over_triage": at(b.over) / lim.n,
        "recall_levels_1_2": at(b.urgent_kept) / lim.n_urgent,
        **{name: at(value) for name, value in b.params.items()},
    }


def best(blocks: Iterator[Block], y: Array, caps: Caps) -> dict[str, dict[str, float] | None]:
    """The best candidate of a family for every objective (None: no candidate qualifies)."""
    lim = Limits.of(y, caps)
    found: dict[str, tuple[int, dict[str, float] | None]] = dict.fromkeys(OBJECTIVES, (-1, None))
    for b in blocks:
        for name, (ok, key) in _objectives(b, lim).items():
            score = np.where(ok, key, -1).ravel()
            i = int(score.argmax())
            if score[i] > found[name][0]:
                found[name] = (int(score[i]), _point(b, i, lim))
    return {name: point for name, (_, point) in found.items()}


def over_floor(proba: Array, y: Array, min_recall: float) -> float:
    """Over-triage from the non-urgent rows flagged alone, at the highest threshold on
    P(level <= 2) that keeps ``min_recall`` of the urgent rows at level <= 2."""
    p2 = np.cumsum(proba, axis=1)[:, 1]
    order = np.argsort(-p2, kind="stable")
    urgent = y[order] <= 2
    kept = np.concatenate([[0], np.cumsum(urgent)])
    k = next(c for c in _cuts(p2[order]) if kept[c] >= min_recall * urgent.sum() - EPS)
    return float((k - kept[k]) / len(y))


def bound(proba: Array, y: Array, caps: Caps | None = None) -> dict[str, Any]:
    """The oracle bound of both families on one model's probabilities (repeats pooled)."""
    caps = caps or Caps()
    flat, yy = _pool(proba, y)
    return {
        "rows": len(yy),
        "shipped": best(shipped_blocks(flat, yy), yy, caps),
        "urgent_first": best(urgent_first_blocks(flat, yy, Limits.of(yy, caps)), yy, caps),
        "over_floor_at_min_recall": over_floor(flat, yy, caps.min_recall),
    }


def single_point(y: Array, pred: Array, caps: Caps | None = None) -> dict[str, Any]:
    """A fixed set of decisions (the nurses'): its rates and which of the three caps it meets."""
    caps = caps or Caps()
    y, pred = np.asarray(y, dtype=int), np.asarray(pred, dtype=int)
    r = {
        "accuracy": float(np.mean(pred == y)),
        "under_triage": float(np.mean(pred > y)),
        "over_triage": float(np.mean(pred < y)),
        "recall_levels_1_2": float(np.mean(pred[y <= 2] <= 2)),
    }
    meets = {
        "under": r["under_triage"] <= caps.max_under + EPS,
        "over": r["over_triage"] <= caps.max_over + EPS,
        "recall": r["recall_levels_1_2"] >= caps.min_recall - EPS,
    }
    return {**r, "meets": meets}


def caps_json(caps: Caps | None = None) -> dict[str, float]:
    caps = caps or Caps()
    return {"max_under": caps.max_under, "max_over": caps.max_over, "min_recall": caps.min_recall}
