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
"""

from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import pandas as pd

from artemis_triage.training import calibration, data, decision, mlp
from artemis_triage.training.arrays import Array

KTAS_BATCH_SHARE = 0.2
MAX_UNDER_TRIAGE = 0.103  # the KTAS nurses' under-triage rate (ktas/PROVENANCE.md)
MAX_OVER_TRIAGE = 0.25  # the goal for the operating point


ENSEMBLE_SEEDS = (0, 1, 2, 3, 4)


@dataclass
class JointModel:
    spec: dict[str, Any]
    network: mlp.Ensemble
    temperature: float
    bias: Array
    decision: decision.Decision
    validation: dict[str, Any]

    def proba(self, frame: pd.DataFrame) -> Array:
        logits = mlp.logits(self.network, data.encode(frame, self.spec))
        return calibration.apply(logits, self.temperature, self.bias)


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
    x: Array, y: Array, x_val: Array, y_val: Array, sample_w: Array, val_w: Array, desc: str
) -> tuple[mlp.Ensemble, list[int]]:
    """One network per seed, each checkpointed on the validation log-loss; averaged as logits."""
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
            desc=f"{desc} #{seed}",
        )
        nets.append(fitted.net)
        steps.append(fitted.best_step)
    ensemble = mlp.Ensemble(nets)
    ensemble.eval()
    return ensemble, steps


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
    network, steps = _members(x, y, x_val, y_val, sample_w, val_w, desc)
    logits_val = mlp.logits(network, x_val)
    temperature, bias = calibration.fit(logits_val, y_val, val_w)
    k_proba = calibration.apply(logits_val[len(nh_val) :], temperature, bias)
    chosen = decision.choose(k_proba, data.labels(k_val), MAX_UNDER_TRIAGE, MAX_OVER_TRIAGE)
    summary = {
        "best_steps": steps,
        "ktas_validation_rows": len(k_val),
        "ktas_validation_rates": decision.rates(data.labels(k_val), decision.decide(k_proba, chosen)),
    }
    return JointModel(spec, network, temperature, bias, chosen, summary)
