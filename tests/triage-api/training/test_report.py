"""The report's decomposition of a macro-F1 difference into per-level shares."""

from typing import Any

import pytest

from artemis_triage.training import markdown, report
from artemis_triage.training.evaluation import SHIPPED
from artemis_triage.training.experiments import KT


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
