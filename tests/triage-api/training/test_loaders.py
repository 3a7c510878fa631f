"""Loaders on the real files: columns read, sentinels, units, label filtering."""

import numpy as np
import pandas as pd
import pytest

from artemis_triage.training import ktas, nhamcs


def test_nhamcs_reads_only_triage_time_columns() -> None:
    raw = nhamcs.read_raw(2020, row_limit=500)
    assert list(raw.columns) == list(nhamcs.RAW_COLUMNS)
    assert len(raw) == 500
    leaks = {"DIAG1", "ADMITHOS", "DIEDED", "LOV", "WAITTIME", "RFV2", "CAUSE1"}
    assert not leaks & set(raw.columns)


def test_nhamcs_sentinels_become_missing() -> None:
    raw = pd.DataFrame({c: [0.0] * 6 for c in nhamcs.RAW_COLUMNS})
    raw["IMMEDR"] = [3, 0, 7, -8, -9, 1]  # only levels 1-5 survive
    raw["PULSE"] = [998, 0, 80, 80, 80, -9]  # Doppler code, zero, blank -> missing
    raw["BPDIAS"] = [998, 70, 70, 70, 70, 0]
    raw["TEMPF"] = [986, 986, 986, 986, 986, -9]  # tenths of a degree F
    raw["POPCT"] = [-9, 97, 97, 97, 97, 0]
    raw["PAINSCALE"] = [-8, 5, 5, 5, 5, 10]
    raw["SEX"] = [1, 2, 2, 2, 2, 2]
    raw["RFV1"] = [10500, 10500, 10500, 10500, 10500, -9]
    raw["INJPOISAD"] = [1, 4, 4, 4, 4, -8]
    clean = nhamcs.clean(raw)
    assert clean["label"].tolist() == [3, 1]
    first, last = clean.iloc[0], clean.iloc[1]
    assert np.isnan(first["heart_rate_bpm"]) and np.isnan(last["heart_rate_bpm"])
    assert np.isnan(first["diastolic_bp_mmhg"]) and np.isnan(last["diastolic_bp_mmhg"])
    assert first["temperature_c"] == pytest.approx(37.0)
    assert np.isnan(last["temperature_c"]) and np.isnan(first["spo2_pct"]) and np.isnan(last["spo2_pct"])
    assert np.isnan(first["pain_0_10"]) and last["pain_0_10"] == 10
    assert first["sex"] == "female" and last["sex"] == "male"
    assert first["complaint_category"] == "chest_pain" and last["complaint_category"] == "unknown"
    assert first["injury"] == 1.0 and np.isnan(last["injury"])


def test_nhamcs_2020_matches_its_provenance(nhamcs_2020: pd.DataFrame) -> None:
    # PROVENANCE.md: 9624 usable rows in 2020, levels 100 / 1496 / 4964 / 2661 / 403.
    assert nhamcs_2020["label"].value_counts().sort_index().tolist() == [100, 1496, 4964, 2661, 403]
    assert (nhamcs_2020["year"] == 2020).all()
    for column in (
        "heart_rate_bpm",
        "resp_rate_per_min",
        "spo2_pct",
        "systolic_bp_mmhg",
        "diastolic_bp_mmhg",
    ):
        values = nhamcs_2020[column].dropna()
        assert values.min() > 0 and values.max() < 300, column  # no sentinel survives
    assert nhamcs_2020["temperature_c"].dropna().between(25, 45).all()
    assert nhamcs_2020["mental_status"].isna().all()  # NHAMCS has no AVPU


def test_ktas_markers_and_pain(ktas_frame: pd.DataFrame) -> None:
    assert len(ktas_frame) == 1267
    assert ktas_frame["label"].value_counts().sort_index().tolist() == [26, 220, 487, 459, 75]
    # PROVENANCE.md: SBP '??' 25 times, Saturation empty 688 + '??' 9 times.
    assert ktas_frame["systolic_bp_mmhg"].isna().sum() == 25
    assert ktas_frame["spo2_pct"].isna().sum() == 697
    # Pain = 0 rows: a blank NRS means no pain (0); 3 rows with Pain = 1 and a blank NRS stay unknown.
    assert ktas_frame["pain_0_10"].isna().sum() == 3
    assert (ktas_frame["pain_0_10"] == 0).sum() == 553
    assert ktas_frame["mental_status"].value_counts().to_dict() == {
        "alert": 1187,
        "verbal": 39,
        "pain": 28,
        "unresponsive": 13,
    }
    assert ktas_frame["spo2_pct"][ktas_frame["site"] == 1].isna().all()  # the site-1 recording gap


def test_ktas_leaking_columns_are_not_inputs(ktas_frame: pd.DataFrame) -> None:
    inputs = set(ktas_frame.columns) - {"label", "nurse_level", "site", "arrived_by_ambulance"}
    for leak in (*ktas.LEAKING_COLUMNS, *ktas.CONTEXT_COLUMNS):
        assert leak not in inputs
