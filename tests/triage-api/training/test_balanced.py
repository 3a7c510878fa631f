"""The equal-prior decision: calibrated probabilities divided by the level frequencies."""

import numpy as np
import pytest

from artemis_triage.training import balanced


def test_the_prior_is_the_level_frequencies_and_an_absent_level_is_not_zero() -> None:
    p = balanced.prior(np.array([1, 2, 2, 3, 3, 3, 3, 4]))

    assert p[:4] == pytest.approx([1 / 8, 2 / 8, 4 / 8, 1 / 8])
    assert 0 < p[4] < p[0]


def test_a_rare_level_wins_when_its_probability_is_high_for_its_frequency() -> None:
    # Level 4 is likelier, but level 5 is ten times rarer: under equal priors its 0.3 weighs more.
    proba = np.array([[0.0, 0.0, 0.1, 0.6, 0.3]])
    level_prior = np.array([0.01, 0.1, 0.4, 0.44, 0.05])

    assert proba.argmax() + 1 == 4
    assert balanced.decide(proba, level_prior).tolist() == [5]


def test_equal_priors_leave_the_argmax_unchanged() -> None:
    proba = np.random.default_rng(0).dirichlet(np.ones(5), size=(2, 50))

    assert np.array_equal(balanced.decide(proba, np.full(5, 0.2)), proba.argmax(axis=-1) + 1)


def test_tempering_runs_from_the_argmax_to_equal_priors() -> None:
    proba = np.array([[0.0, 0.0, 0.1, 0.6, 0.3]])
    level_prior = np.array([0.01, 0.1, 0.4, 0.44, 0.05])

    assert balanced.tempered(proba, level_prior, 0.0).tolist() == [4]
    assert balanced.tempered(proba, level_prior, 1.0).tolist() == [5]


def test_the_best_tempering_is_the_grid_point_with_the_highest_score_and_ties_go_to_the_smaller() -> None:
    assert balanced.best_tempering(lambda t: -((t - 0.3) ** 2)) == pytest.approx((0.3, 0.0))
    assert balanced.best_tempering(lambda t: 1.0)[0] == 0.0


def test_the_validation_choice_shifts_toward_a_rare_level_only_as_far_as_macro_f1_gains() -> None:
    # Ten level-4 rows and two level-5 rows; the level-5 rows carry P(5) = 0.3 against 0.6 for 4,
    # two level-4 rows carry P(5) = 0.2. Any shift that names the level-5 rows helps macro-F1; one
    # strong enough to name those two level-4 rows as well costs it.
    proba = np.array([[0, 0, 0.1, 0.6, 0.3]] * 2 + [[0, 0, 0.2, 0.6, 0.2]] * 2 + [[0, 0, 0.3, 0.7, 0.0]] * 8)
    y = np.array([5, 5] + [4] * 10)
    level_prior = np.array([0.01, 0.1, 0.4, 0.44, 0.05])

    t = balanced.choose_tempering(proba, y, level_prior)

    assert balanced.tempered(proba, level_prior, t).tolist() == [5, 5] + [4] * 10
    assert 0 < t < 1
