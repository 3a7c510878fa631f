"""features.py: the same vector from the training path (data frame rows) and the serving path
(a validated TriageRequest), no leaking column reaching it, and statistics from training rows only."""

import math
from typing import Any

import numpy as np
import pandas as pd
import pytest

from artemis_shared.triage import TriageRequest
from artemis_triage import features
from artemis_triage.training import data, ktas

REQUEST_FIELDS = tuple(TriageRequest.model_fields)


def as_request(row: dict[str, Any]) -> TriageRequest:
    """What a client would send for this KTAS row: NaN -> absent, 0/1 -> bool, pain as an int."""

    def present(v: Any) -> bool:
        return v is not None and not (isinstance(v, float) and math.isnan(v))

    fields = {k: row[k] for k in REQUEST_FIELDS if k in row and present(row[k])}
    if "injury" in fields:
        fields["injury"] = bool(fields["injury"])
    if "pain_0_10" in fields:
        fields["pain_0_10"] = int(fields["pain_0_10"])
    return TriageRequest(**fields)


def test_serving_vector_equals_training_vector(ktas_frame: pd.DataFrame) -> None:
    spec = features.fit(ktas_frame.to_dict("records"))
    rows = ktas_frame.to_dict("records")
    trained = features.encode_rows(rows, spec)
    valid = [
        i for i, r in enumerate(rows) if not (r["diastolic_bp_mmhg"] > r["systolic_bp_mmhg"])
    ]  # the contract rejects these
    served = np.stack([features.encode(as_request(rows[i]).model_dump(), spec) for i in valid])
    np.testing.assert_array_equal(served, trained[valid])
    assert len(valid) > 1200


def test_leaking_columns_cannot_change_the_features(ktas_frame: pd.DataFrame) -> None:
    raw = ktas.read_raw()
    rng = np.random.default_rng(1)
    scrambled = raw.copy()
    for column in (*ktas.LEAKING_COLUMNS, *ktas.CONTEXT_COLUMNS):
        scrambled[column] = rng.permutation(scrambled[column].to_numpy())
    spec = features.fit(ktas_frame.to_dict("records"))
    before = data.encode(ktas.clean(raw), spec)
    after = data.encode(ktas.clean(scrambled), spec)
    np.testing.assert_array_equal(before, after)
    names = " ".join(spec["feature_names"]).lower()
    for word in (
        "ktas",
        "diagnosis",
        "disposition",
        "error",
        "stay",
        "duration",
        "mistriage",
        "ambulance",
        "group",
    ):
        assert word not in names


def test_an_input_change_does_change_the_features(ktas_frame: pd.DataFrame) -> None:
    """The check above would pass vacuously if encoding ignored its input; it does not."""
    spec = features.fit(ktas_frame.to_dict("records"))
    raw = ktas.read_raw()
    changed = raw.copy()
    changed["HR"] = "150"
    assert not np.array_equal(data.encode(ktas.clean(raw), spec), data.encode(ktas.clean(changed), spec))


def test_statistics_come_from_the_rows_given() -> None:
    rows = [{"heart_rate_bpm": v} for v in (60.0, 80.0, 100.0, float("nan"))]
    spec = features.fit(rows)
    hr = next(c for c in spec["continuous"] if c["name"] == "heart_rate_bpm")
    assert hr["impute"] == 80.0
    assert hr["mean"] == pytest.approx(80.0)
    assert hr["std"] == pytest.approx(np.std([60, 80, 100, 80]))


def test_empty_request_is_all_imputed_and_flagged() -> None:
    spec = features.fit(
        [{"age_years": 40.0, "heart_rate_bpm": 90.0}, {"age_years": 60.0, "heart_rate_bpm": 70.0}]
    )
    vector = dict(zip(spec["feature_names"], features.encode({}, spec), strict=True))
    assert vector["z_age_years"] == pytest.approx(0.0)  # median of 40 and 60 = mean
    assert vector["missing_heart_rate_bpm"] == 1.0 and vector["missing_mental_status"] == 1.0
    assert vector["complaint_unknown"] == 1.0 and vector["danger_heart_rate"] == 0.0


def test_danger_zone_flags_follow_esi_age_bands() -> None:
    spec = features.fit([{"age_years": 30.0}])
    names = spec["feature_names"]
    infant = dict(zip(names, features.encode({"age_years": 0.1, "heart_rate_bpm": 170}, spec), strict=True))
    adult = dict(zip(names, features.encode({"age_years": 40, "heart_rate_bpm": 170}, spec), strict=True))
    assert infant["danger_heart_rate"] == 0.0 and adult["danger_heart_rate"] == 1.0


def test_decide_quantile_and_guard() -> None:
    p = np.array([[0.05, 0.10, 0.50, 0.30, 0.05]])
    assert features.decide(p, {"alpha": 0.5, "critical": 1.01}).tolist() == [3]  # median
    assert features.decide(p, {"alpha": 0.1, "critical": 1.01}).tolist() == [2]  # P(level < 3) = 0.15 > 0.1
    assert features.decide(p, {"alpha": 0.5, "critical": 0.15}).tolist() == [2]  # guard: P(<= 2) = 0.15
    assert features.decide(p[0], {"alpha": 0.5, "critical": 1.01}).tolist() == [3]
