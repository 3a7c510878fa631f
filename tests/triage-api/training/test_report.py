"""The report's decomposition of a macro-F1 difference into per-level shares."""

from typing import Any

import pytest

from artemis_triage.training import markdown, report
from artemis_triage.training.evaluation import SHIPPED
from artemis_triage.training.experiments import KT, NH


def _argmax(f1s: list[float], recalls: list[float]) -> dict[str, Any]:
    per_level = [
        {"level": float(level), "precision": 0.5, "recall": recall, "f1": f1, "support": 10}
        for level, f1, recall in zip(range(1, 6), f1s, recalls, strict=True)
    ]
    return {"argmax": {"macro_f1": sum(f1s) / 5, "per_level": per_level}}


RESULTS = {
    SHIPPED: _argmax([0.74, 0.64, 0.71, 0.75, 0.31], [0.7, 0.6, 0.7, 0.8, 0.2]),
    "gradient_boosting": _argmax([0.72, 0.62, 0.70, 0.75, 0.50], [0.6, 0.6, 0.7, 0.8, 0.4]),
    "random_forest": _argmax([0.70, 0.60, 0.70, 0.70, 0.40], [0.6, 0.6, 0.7, 0.7, 0.3]),
}


def test_the_rival_is_the_best_baseline_and_the_shares_add_up_to_the_difference() -> None:
    gap = report.macro_f1_gap(RESULTS, KT)

    assert gap["rival"] == "gradient_boosting"
    assert gap["macro_f1_difference"] == pytest.approx((0.02 + 0.02 + 0.01 + 0.0 - 0.19) / 5)
    shares = [level["share_of_macro_f1_difference"] for level in gap["levels"]]
    assert sum(shares) == pytest.approx(gap["macro_f1_difference"])
    assert shares[4] == pytest.approx(-0.19 / 5)
    assert [level["rival_recall"] for level in gap["levels"]] == [0.6, 0.6, 0.7, 0.8, 0.4]


def test_the_sentence_names_the_level_with_the_largest_loss_and_the_rest() -> None:
    text = markdown.macro_f1_gap({"macro_f1_gap": {KT: report.macro_f1_gap(RESULTS, KT)}})

    assert "macro-F1 -0.028" in text
    assert "L5 -0.190 (-0.038)" in text
    assert "level 5's: the shipped model's argmax finds 20.0% of level-5 rows, the baseline 40.0%" in text
    assert "the other four levels together: +0.010" in text


def _scored(macro_f1: float, kappa: float, level_5_recall: float) -> dict[str, Any]:
    per_level = [{"recall": 0.5}] * 4 + [{"recall": level_5_recall}]
    return {
        "accuracy": 0.6,
        "macro_f1": macro_f1,
        "quadratic_kappa": kappa,
        "per_level": per_level,
        "under_triage": 0.2,
        "over_triage": 0.2,
    }


def test_the_prior_shift_table_sets_each_model_beside_the_best_smote_baseline() -> None:
    results = {
        SHIPPED: {"argmax": _scored(0.63, 0.72, 0.2)},
        "gradient_boosting": {"argmax": _scored(0.66, 0.70, 0.4)},
    }
    shift = {
        "equal_priors": _scored(0.62, 0.69, 0.6),
        "best_macro_f1": {"t": 0.3, **_scored(0.65, 0.71, 0.45)},
        "best_quadratic_kappa": {"t": 0.2, **_scored(0.64, 0.73, 0.4)},
    }
    fake = {
        "macro_f1_gap": {d: {"rival": "gradient_boosting"} for d in ("nhamcs_2020", KT)},
        "results": {d: results for d in ("nhamcs_2020", KT)},
        "prior_shift": {d: {SHIPPED: shift} for d in ("nhamcs_2020", KT)},
    }

    text = markdown.prior_shift(fake)

    smote_row = "| Gradient boosting + SMOTE | argmax (SMOTE: equal priors) | 60.0% | 0.660 | 0.700 | 40.0%"
    assert text.count(smote_row) == 2
    assert text.count("| equal priors (t = 1) | 60.0% | 0.620 | 0.690 | 60.0%") == 2
    assert text.count("| best t for macro-F1, oracle (t = 0.30) | 60.0% | 0.650 | 0.710 | 45.0%") == 2
    assert "(t = 0.30) 0.650, and at the best t for kappa (t = 0.20) kappa 0.730" in text


def test_the_validation_chosen_shift_is_its_own_bold_row_with_the_folds_range_of_t() -> None:
    shift = {
        "equal_priors": _scored(0.62, 0.69, 0.6),
        "best_macro_f1": {"t": 0.3, **_scored(0.65, 0.71, 0.45)},
        "best_quadratic_kappa": {"t": 0.2, **_scored(0.64, 0.73, 0.4)},
    }
    results = {
        SHIPPED: {"argmax": _scored(0.63, 0.72, 0.2)},
        "gradient_boosting": {"argmax": _scored(0.66, 0.7, 0.4)},
    }
    fake = {
        "macro_f1_gap": {d: {"rival": "gradient_boosting"} for d in ("nhamcs_2020", KT)},
        "results": {d: results for d in ("nhamcs_2020", KT)},
        "prior_shift": {
            "nhamcs_2020": {SHIPPED: shift},
            KT: {SHIPPED: shift},
            "validated": {
                "nhamcs_2020": {"t": 0.45, **_scored(0.64, 0.7, 0.3)},
                KT: {"t": 0.25, "t_min": 0.1, "t_max": 0.6, **_scored(0.645, 0.715, 0.35)},
            },
        },
    }

    text = markdown.prior_shift(fake)

    assert "| **t chosen on validation rows (t = 0.45)** | 60.0% | 0.640 | 0.700 | 30.0%" in text
    assert "| **t chosen on validation rows (t per fold 0.10-0.60, median 0.25)** | 60.0% | 0.645 |" in text
    assert "With t chosen on validation rows: macro-F1 0.645, kappa 0.715." in text


def _rates(accuracy: float, under: float, over: float, recall: float) -> dict[str, float]:
    keys = ("accuracy", "under_triage", "over_triage", "recall_levels_1_2")
    return {
        **dict(zip(keys, (accuracy, under, over, recall), strict=True)),
        "recall_level_1": 0.5,
        "macro_f1": 0.4,
        "quadratic_kappa": 0.5,
    }


def test_the_served_section_sets_the_served_acuity_beside_the_decision_layer_and_the_nurses() -> None:
    floors = {
        "capped_at_2_or_1": 0.264,
        "capped_at_1": 0.047,
        "rule_counts": {"esi_d_danger_heart_rate": 200},
    }
    one = {
        "decision": _rates(0.65, 0.094, 0.254, 0.825),
        "served": _rates(0.552, 0.069, 0.379, 0.870),
        "raised_by_floors": 0.169,
        "floors": floors,
    }
    text = markdown.served(
        {"served": {NH: one, KT: one}, "nurses": {"all": _rates(0.853, 0.103, 0.043, 0.862)}}
    )
    assert (
        "| KTAS, out-of-fold | **served: decision layer + ESI floors** | 55.2% | 6.9% | 37.9% | 87.0% |"
        in text
    )
    assert "| KTAS, out-of-fold | KTAS triage nurses (same rows) | 85.3% | 10.3% | 4.3% | 86.2% |" in text
    assert "over-triage 25.4% -> 37.9%, under-triage 9.4% -> 6.9%, levels-1-2 recall 82.5% -> 87.0%" in text
    assert "`esi_d_danger_heart_rate` 200" in text
