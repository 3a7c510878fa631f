"""Metric definitions the report and the goals rely on, on hand-checkable examples."""

import numpy as np
import pytest

from artemis_triage.training import decision, metrics


def test_under_and_over_triage_follow_the_nurse_convention() -> None:
    y = np.array([1, 2, 3, 4, 5, 3])
    pred = np.array([2, 3, 1, 4, 5, 5])
    s = metrics.summary(y, pred)
    assert s["under_triage"] == pytest.approx(3 / 6)  # 1->2, 2->3, 3->5: predicted less urgent
    assert s["over_triage"] == pytest.approx(1 / 6)  # 3->1
    assert s["adjacent_error_share"] == pytest.approx(2 / 4)  # 1->2 and 2->3 are one level off
    assert s["recall_levels_1_2"] == pytest.approx(1 / 2)  # the level-1 row stays <= 2, the level-2 row not
    assert s["accuracy"] == pytest.approx(2 / 6)
    assert s["confusion"][0][1] == 1 and s["confusion"][2][0] == 1


def test_ece_is_zero_when_confidence_matches_accuracy() -> None:
    proba = np.tile([0.75, 0.25, 0, 0, 0], (4, 1))
    assert metrics.expected_calibration_error(proba, np.array([1, 1, 1, 2])) == pytest.approx(0.0)
    assert metrics.expected_calibration_error(proba, np.array([2, 2, 2, 2])) == pytest.approx(0.75)


def test_choose_respects_the_under_triage_ceiling() -> None:
    rng = np.random.default_rng(0)
    y = rng.integers(1, 6, 400)
    proba = np.full((400, 5), 0.05)
    proba[np.arange(400), y - 1] += 0.75  # informative but not perfect
    proba = proba[rng.permutation(400)] * 0.5 + proba * 0.5  # blur half the signal
    chosen = decision.choose(proba, y, max_under=0.05, max_over=0.25)
    rates = decision.rates(y, decision.decide(proba, chosen))
    assert rates["under_triage"] <= 0.05
    assert decision.rates(y, decision.decide(proba, decision.Decision()))["under_triage"] > 0.05
