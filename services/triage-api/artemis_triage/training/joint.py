"""The model triage-api ships: the paper's 4x50 MLP on a joint NHAMCS + KTAS feature schema.

Why one joint model: NHAMCS brings 40,000 visits of every age with coded complaints and no
mental status; KTAS brings what a robot actually collects (AVPU, free-text complaint) but only
1267 adults. Trained together, the shared layers learn vitals and complaints from NHAMCS while
KTAS rows (a fixed 20% of every batch) teach the AVPU and free-text side. The missing-AVPU flag
tells the network which regime a row is in, and at the victim's side the robot always reports
AVPU. Why no SMOTE: synthetic rows interpolate one-hot complaints and missing-flags into values
no patient has, and shift the level priors; square-root inverse-frequency class weights balance
the loss instead, and the calibration layer (fitted on validation rows) restores the priors.

Recipe per fit: spec and scaling from the training rows only; five MLPs (``mlp.ARTEMIS``, seeds
0-4) whose logits are averaged, because seed-to-seed variance was as large as any recipe change
we tried; each is checkpointed on the validation log-loss (NHAMCS 2019 and the KTAS validation
part weighted equally); temperature and bias are fitted on the same validation rows; decision
thresholds on the KTAS validation part, the data closest to a robot's inputs.

Since 1.1.0 the five nets are distilled from a teacher that is fitted at training time only and
never shipped: the mean of the log-probabilities of the 1.0.0 recipe's own five-MLP ensemble and a
gradient boosting (scikit-learn's HistGradientBoostingClassifier) on the same encoded rows and
weights, its round chosen on the same validation log-loss. That blend was more accurate than the
MLPs alone (``reports/triage/experiments-gb-joint/``) but its ~1,700 trees made serving ~27x
slower. Since 1.2.0 the shipped nets learn from the teacher's probabilities on the training rows
only (``DISTILL_SOFT_SHARE`` 1.0; 1.1.0 took half from the hard labels); architecture, ONNX graph
and serving cost are those of 1.0.0. Both steps won validation-only comparisons with criteria
written before their runs (1.2.0: on fresh KTAS repeats, narrowly):
``reports/triage/experiments-distill/``.
"""

from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
import pandas as pd
from sklearn.ensemble import HistGradientBoostingClassifier
from threadpoolctl import threadpool_limits

from artemis_triage.training import balanced, calibration, data, decision, mlp
from artemis_triage.training.arrays import Array

KTAS_BATCH_SHARE = 0.2
MAX_UNDER_TRIAGE = 0.103  # the KTAS nurses' under-triage rate (ktas/PROVENANCE.md)
MAX_OVER_TRIAGE = 0.25  # the goal for the operating point


ENSEMBLE_SEEDS = (0, 1, 2, 3, 4)
# The teacher (training time only): BLEND_MLP_WEIGHT x log-softmax(MLP ensemble) + the rest x
# log-softmax(gradient boosting), setting "gb_b" of the GB comparison.
BLEND_MLP_WEIGHT = 0.5
GB_PARAMS: dict[str, Any] = {
    "learning_rate": 0.05,
    "max_leaf_nodes": 15,
    "min_samples_leaf": 50,
    "l2_regularization": 1.0,
}
GB_MAX_ROUNDS = 1000
GB_PATIENCE = 100  # stop once no round in this many beat the one before them (see fit_boosting)
DISTILL_SOFT_SHARE = 1.0  # the teacher's share of the student's loss; the hard labels have the rest


@dataclass
class JointModel:
    spec: dict[str, Any]
    network: mlp.Ensemble
    temperature: float
    bias: Array
    decision: decision.Decision
    validation: dict[str, Any]
    # The report's prior-shift analysis (balanced.py), chosen on the validation rows; not exported:
    # triage-api serves the decision layer.
    point_rule: dict[str, float] = field(default_factory=dict)

    def proba(self, frame: pd.DataFrame) -> Array:
        logits = mlp.logits(self.network, data.encode(frame, self.spec))
        return calibration.apply(logits, self.temperature, self.bias)


def log_softmax(z: Array) -> Array:
    shifted = z - z.max(axis=1, keepdims=True)
    out: Array = shifted - np.log(np.exp(shifted).sum(axis=1, keepdims=True))
    return out


def blend(mlp_logits: Array, boosting_scores: Array, mlp_weight: float) -> Array:
    out: Array = mlp_weight * log_softmax(mlp_logits) + (1.0 - mlp_weight) * log_softmax(boosting_scores)
    return out


def gb_scores(model: HistGradientBoostingClassifier, x: Array) -> Array:
    """The boosting's raw per-level scores (their softmax is its probabilities), levels 1..5."""
    with threadpool_limits(1):
        out: Array = np.asarray(model.decision_function(x), dtype=np.float64)
    return out


def _weighted_nll(scores: Array, y: Array, w: Array) -> float:
    return float(-(log_softmax(scores)[np.arange(len(y)), y - 1] * w).sum() / w.sum())


def _domain_weights(n_first: int, n_second: int, second_share: float) -> Array:
    return np.concatenate(
        [np.full(n_first, (1.0 - second_share) / n_first), np.full(n_second, second_share / n_second)]
    )


def class_weights(y: Array, sample_weight: Array) -> Array:
    """Square-root inverse level frequency, under the batch sampling weights, mean 1."""
    freq = np.bincount(y - 1, weights=sample_weight, minlength=5)
    w = np.sqrt(1.0 / np.maximum(freq, 1e-12))
    out: Array = w / w.mean()
    return out


def _members(
    x: Array,
    y: Array,
    x_val: Array,
    y_val: Array,
    sample_w: Array,
    val_w: Array,
    desc: str,
    soft_target: Array | None = None,
) -> tuple[mlp.Ensemble, list[int]]:
    """One network per seed, each checkpointed on the validation log-loss; averaged as logits.

    With ``soft_target`` (the teacher's probabilities of the training rows) each network is
    distilled: ``DISTILL_SOFT_SHARE`` of its loss is the soft cross-entropy to the teacher."""
    nets, steps = [], []
    for seed in ENSEMBLE_SEEDS:
        config = replace(mlp.ARTEMIS, seed=seed)
        fitted = mlp.train(
            x,
            y,
            x_val,
            y_val,
            config,
            sample_weight=sample_w,
            class_weight=class_weights(y, sample_w),
            val_weight=val_w,
            soft_target=soft_target,
            soft_share=DISTILL_SOFT_SHARE if soft_target is not None else 0.0,
            desc=f"{desc} #{seed}",
        )
        nets.append(fitted.net)
        steps.append(fitted.best_step)
    ensemble = mlp.Ensemble(nets)
    ensemble.eval()
    return ensemble, steps


def _boosting(rounds: int, early_stopping: bool) -> HistGradientBoostingClassifier:
    return HistGradientBoostingClassifier(
        **GB_PARAMS,
        max_iter=rounds,
        early_stopping=early_stopping,
        scoring="loss",
        n_iter_no_change=GB_PATIENCE,
        tol=0.0,
        validation_fraction=None,  # the validation rows are given: NHAMCS 2019 + the KTAS part
        random_state=0,
    )


def fit_boosting(
    x: Array, y: Array, x_val: Array, y_val: Array, sample_w: Array, val_w: Array
) -> tuple[HistGradientBoostingClassifier, int]:
    """Gradient boosting on the joint rows, cut at the round with the best validation log-loss.

    The training rows carry the MLP's weights: the domain share (KTAS 20%) times the square-root
    class weights. scikit-learn scores the weighted validation log-loss after every round
    (``validation_score_`` is its negative) and stops once none of the last ``GB_PATIENCE`` rounds
    beat the one before them, or at ``GB_MAX_ROUNDS``; the model is then cut to the best round.
    One thread: on a busy shared 2-core machine OpenMP's spin-waits cost more than a second thread
    gains.
    """
    weights = sample_w * class_weights(y, sample_w)[y - 1]
    weights = weights / weights.mean()  # min_hessian_to_split is absolute: weights of mean 1
    model = _boosting(GB_MAX_ROUNDS, early_stopping=True)
    with threadpool_limits(1):
        model.fit(x, y, sample_weight=weights, X_val=x_val, y_val=y_val, sample_weight_val=val_w)
    best = int(np.argmax(model.validation_score_[1:])) + 1  # [0] is the score before any round
    # Later rounds' trees go (the cut model equals a fresh fit of ``best`` rounds, tested);
    # scikit-learn keeps one entry per round in ``_predictors``.
    model._predictors = model._predictors[:best]
    return model, best


def teacher_proba(network: mlp.Ensemble, boosting: HistGradientBoostingClassifier, x: Array) -> Array:
    """The teacher's level probabilities: softmax of the uncalibrated blend (temperature 1)."""
    out: Array = np.exp(log_softmax(blend(mlp.logits(network, x), gb_scores(boosting, x), BLEND_MLP_WEIGHT)))
    return out


def fit(
    nh_train: pd.DataFrame,
    nh_val: pd.DataFrame,
    k_train: pd.DataFrame,
    k_val: pd.DataFrame,
    *,
    desc: str = "joint",
) -> JointModel:
    train = pd.concat([nh_train, k_train], ignore_index=True)
    val = pd.concat([nh_val, k_val], ignore_index=True)
    spec, (x, x_val) = data.fit_encode(train, val)
    y, y_val = data.labels(train), data.labels(val)
    sample_w = _domain_weights(len(nh_train), len(k_train), KTAS_BATCH_SHARE)
    val_w = _domain_weights(len(nh_val), len(k_val), 0.5)
    teacher, teacher_steps = _members(x, y, x_val, y_val, sample_w, val_w, f"{desc} teacher")
    boosting, rounds = fit_boosting(x, y, x_val, y_val, sample_w, val_w)
    soft = teacher_proba(teacher, boosting, x)
    network, steps = _members(x, y, x_val, y_val, sample_w, val_w, desc, soft_target=soft)
    logits_val = mlp.logits(network, x_val)
    temperature, bias = calibration.fit(logits_val, y_val, val_w)
    k_proba = calibration.apply(logits_val[len(nh_val) :], temperature, bias)
    chosen = decision.choose(k_proba, data.labels(k_val), MAX_UNDER_TRIAGE, MAX_OVER_TRIAGE)
    summary = {
        "best_steps": steps,
        "teacher_best_steps": teacher_steps,
        "teacher_gb_rounds": rounds,
        "ktas_validation_rows": len(k_val),
        "ktas_validation_rates": decision.rates(data.labels(k_val), decision.decide(k_proba, chosen)),
    }
    nh_proba = calibration.apply(logits_val[: len(nh_val)], temperature, bias)
    point_rule = {
        "nhamcs_t": _tempering(nh_proba, nh_train, nh_val),
        "ktas_t": _tempering(k_proba, k_train, k_val),
    }
    return JointModel(spec, network, temperature, bias, chosen, summary, point_rule)


def _tempering(proba: Array, train: pd.DataFrame, val: pd.DataFrame) -> float:
    """The macro-F1 prior shift on one data set's validation rows; the prior of all its fitting rows."""
    level_prior = balanced.prior(data.labels(pd.concat([train, val], ignore_index=True)))
    return balanced.choose_tempering(proba, data.labels(val), level_prior)
