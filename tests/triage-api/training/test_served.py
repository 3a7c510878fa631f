"""The report's served acuity is what triage-api answers: its rules, on the data set's own rows."""

import numpy as np
import pandas as pd
import pytest

from artemis_shared.triage import TriageRequest
from artemis_triage import rules
from artemis_triage.training import evaluation, ktas, served

ROWS = 300


@pytest.fixture(scope="module")
def ktas_rows(ktas_frame: pd.DataFrame) -> pd.DataFrame:
    return ktas_frame[ktas.contract_rows(ktas_frame)].head(ROWS).reset_index(drop=True)


def _levels(count: int, seed: int = 0) -> np.ndarray:
    return np.random.default_rng(seed).integers(1, 6, size=count)


def test_served_acuity_is_what_the_service_answers_request_by_request(ktas_rows: pd.DataFrame) -> None:
    levels = _levels(len(ktas_rows))
    requests = [TriageRequest(**body) for body in ktas.request_bodies(ktas_rows)]
    one_by_one = [rules.apply(r, int(level)).acuity for r, level in zip(requests, levels, strict=True)]
    assert served.acuity(ktas_rows, levels).tolist() == one_by_one


def test_floors_only_make_the_answer_more_urgent(ktas_rows: pd.DataFrame) -> None:
    levels = np.full(len(ktas_rows), 5)
    answered = served.acuity(ktas_rows, levels)
    assert (answered <= levels).all()
    assert (answered < levels).any()  # these real rows include tachycardia, low SpO2, AVPU V/P/U
    adult_tachycardia = (ktas_rows["age_years"] >= 8) & (ktas_rows["heart_rate_bpm"] > 100)
    assert adult_tachycardia.any()
    assert (answered[adult_tachycardia.to_numpy()] <= 2).all()


def test_nhamcs_rows_without_avpu_fire_only_vital_sign_rules(nhamcs_2020: pd.DataFrame) -> None:
    rows = nhamcs_2020.head(2000)
    summary = served.floors(rows)
    assert summary["rows"] == len(rows)
    assert 0 < summary["capped_at_2_or_1"] < 1
    assert not any(name.startswith(("esi_a_unresponsive", "esi_b_")) for name in summary["rule_counts"])
    unremarkable = rows["heart_rate_bpm"].between(60, 90) & rows["resp_rate_per_min"].between(12, 18)
    unremarkable &= rows["spo2_pct"].between(96, 100) & rows["systolic_bp_mmhg"].between(100, 140)
    assert (served.acuity(rows[unremarkable], np.full(int(unremarkable.sum()), 4)) == 4).all()


def test_served_scores_refuse_rows_that_are_not_the_stored_ones(ktas_rows: pd.DataFrame) -> None:
    y = ktas_rows["label"].to_numpy()
    decided = np.stack([_levels(len(y), 1), _levels(len(y), 2)])
    scored = evaluation._served_one(ktas_rows, y, decided)
    assert scored["served"]["n"] == len(y)
    assert scored["served"]["under_triage"] <= scored["decision"]["under_triage"]
    with pytest.raises(ValueError, match="not the stored rows"):
        evaluation._served_one(ktas_rows, np.roll(y, 1), decided)
