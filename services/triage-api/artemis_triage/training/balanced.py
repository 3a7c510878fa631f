"""The SMOTE baselines' decision rule applied to any model: equal level priors, and between.

SMOTE grows every level to the largest level's count before a baseline is fitted, so that
baseline's argmax is, roughly, the Bayes decision when all five levels are equally likely. A
calibrated model's argmax is the decision under the real level frequencies: the most accurate
one, but it seldom names a rare level (level 5 is a few percent of visits), and macro-F1, the
plain mean of the five per-level F1s, punishes exactly that. Dividing calibrated probabilities by
the level frequencies of the rows the model learnt from gives the equal-prior decision, with no
threshold to choose. Scored on the test rows, it says whether a macro-F1 gap lies in the
probabilities or in the rule that turns them into one level. It is an analysis: triage-api serves
the decision layer (``decision.py``), not this rule.

``tempered`` moves part of the way: P(level | x) / P(level)^t, t = 0 the argmax, t = 1 equal
priors. ``best_tempering`` picks t on the rows it is given: on the very rows it scores that is an
optimistic bound on what any one prior shift can do with these probabilities, not a result;
``choose_tempering`` picks it on validation rows (``joint.fit``), which gives a result.
"""

from collections.abc import Callable

import numpy as np
from sklearn.metrics import f1_score

from artemis_triage.training.arrays import Array

LEVELS = 5
TEMPERINGS = tuple(np.round(np.arange(0.0, 1.0001, 0.05), 2))


def prior(y: Array) -> Array:
    """Level frequencies 1..5 of ``y``; a level absent from ``y`` gets a tiny one, not zero."""
    counts = np.bincount(np.asarray(y, dtype=int) - 1, minlength=LEVELS).astype(float)
    out: Array = np.maximum(counts, 0.5) / max(counts.sum(), 1.0)
    return out


def decide(proba: Array, level_prior: Array) -> Array:
    """The level with the largest P(level | x) / P(level): the argmax under equal priors."""
    out: Array = np.asarray((proba / level_prior).argmax(axis=-1) + 1, dtype=int)
    return out


def tempered(proba: Array, level_prior: Array, t: float) -> Array:
    """The level with the largest P(level | x) / P(level)^t."""
    return decide(proba, level_prior**t)


def best_tempering(score: Callable[[float], float]) -> tuple[float, float]:
    """(t, score) of the tempering with the highest ``score(t)`` on the grid; ties: the smaller t."""
    scored = [(score(float(t)), -float(t)) for t in TEMPERINGS]
    value, neg_t = max(scored)
    return -neg_t, value


def choose_tempering(proba: Array, y: Array, level_prior: Array) -> float:
    """The t with the best macro-F1 on these (validation) rows."""

    def macro_f1(t: float) -> float:
        pred = tempered(proba, level_prior, t)
        levels = list(range(1, LEVELS + 1))
        return float(f1_score(y, pred, labels=levels, average="macro", zero_division=0))

    return best_tempering(macro_f1)[0]
