"""The distillation pieces of the shipped recipe: soft targets in mlp.train, the teacher's boosting."""

from dataclasses import replace

import numpy as np
import pandas as pd
import pytest

from artemis_triage.training import data, joint, mlp


@pytest.fixture(scope="module")
def rows(ktas_frame: pd.DataFrame, nhamcs_2020: pd.DataFrame) -> pd.DataFrame:
    return pd.concat([ktas_frame, nhamcs_2020.head(2000)], ignore_index=True)


def test_one_hot_soft_targets_are_the_hard_loss(rows: pd.DataFrame) -> None:
    """Soft cross-entropy to one-hot targets is plain cross-entropy: the same net comes out."""
    _, (x,) = data.fit_encode(rows)
    y = data.labels(rows)
    config = replace(mlp.ARTEMIS, steps=100, eval_every=50, seed=3)
    hard = mlp.train(x, y, x[:300], y[:300], config)
    one_hot = np.eye(5)[y - 1]
    soft = mlp.train(x, y, x[:300], y[:300], config, soft_target=one_hot, soft_share=1.0)
    assert hard.best_step == soft.best_step
    np.testing.assert_allclose(mlp.logits(hard.net, x), mlp.logits(soft.net, x), atol=1e-4)


def test_soft_targets_pull_the_student_to_the_teacher(rows: pd.DataFrame) -> None:
    """Trained on a teacher's probabilities, a net is closer to the teacher than one trained on labels."""
    _, (x,) = data.fit_encode(rows)
    y = data.labels(rows)
    rng = np.random.default_rng(0)
    teacher = rng.dirichlet(np.ones(5), size=len(y))  # unrelated to the labels
    config = replace(mlp.ARTEMIS, steps=300, eval_every=50, patience=None)
    val_y = rng.integers(1, 6, size=300)  # checkpoint rule blind to both
    kl = {}
    for share in (0.0, 0.5, joint.DISTILL_SOFT_SHARE):
        fitted = mlp.train(x, y, x[:300], val_y, config, soft_target=teacher, soft_share=share)
        lp = joint.log_softmax(mlp.logits(fitted.net, x))
        kl[share] = float((teacher * (np.log(teacher) - lp)).sum(axis=1).mean())
    assert joint.DISTILL_SOFT_SHARE == 1.0  # the shipped recipe (1.2.0): the teacher's targets only
    assert kl[1.0] < kl[0.5] < kl[0.0]


def test_boosting_stops_at_its_best_validation_round(rows: pd.DataFrame) -> None:
    """fit_boosting keeps the round of the lowest weighted validation log-loss, no later round
    within the patience is better, and the cut model equals a fresh fit of that many rounds."""
    _, (x,) = data.fit_encode(rows)
    y = data.labels(rows)
    train, val = np.arange(len(y)) % 4 != 0, np.arange(len(y)) % 4 == 0
    w = np.ones(int(train.sum()))
    w_val = np.where(y[val] <= 2, 3.0, 1.0)  # unequal validation weights, as in training
    model, best = joint.fit_boosting(x[train], y[train], x[val], y[val], w, w_val)
    assert model.n_iter_ == len(model._predictors) == best
    weights = w * joint.class_weights(y[train], w)[y[train] - 1]
    weights = weights / weights.mean()
    full = joint._boosting(best + joint.GB_PATIENCE, early_stopping=False)
    full.fit(x[train], y[train], sample_weight=weights)
    staged = list(full.staged_decision_function(x[val]))
    losses = [joint._weighted_nll(s, y[val], w_val) for s in staged]
    assert int(np.argmin(losses)) + 1 == best  # no later round within the patience was better
    fresh = joint._boosting(best, early_stopping=False).fit(x[train], y[train], sample_weight=weights)
    np.testing.assert_allclose(fresh.decision_function(x), model.decision_function(x), atol=1e-9)
    np.testing.assert_allclose(staged[best - 1], joint.gb_scores(model, x[val]), atol=1e-9)
    proba = joint.teacher_proba(mlp.Ensemble([mlp.build(x.shape[1], mlp.ARTEMIS)]), model, x[val])
    np.testing.assert_allclose(proba.sum(axis=1), 1.0, atol=1e-9)
