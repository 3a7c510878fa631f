"""The batch encoder builds exactly the vector ``features.encode`` (training's own code) builds."""

from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from artemis_shared.triage import TriageRequest
from artemis_triage import features
from artemis_triage.model.encoding import encode_batch, encode_one

COMPLAINTS = ["chest pain", "fell off ladder, left ankle", "", "??", "cant breathe", "cough", "x" * 300, None]
VITALS = {
    "heart_rate_bpm": (0, 350),
    "resp_rate_per_min": (0, 150),
    "spo2_pct": (0, 100),
    "systolic_bp_mmhg": (0, 300),
    "temperature_c": (10, 47),
}

fields = st.fixed_dictionaries(
    {
        "age_years": st.none() | st.floats(0, 125) | st.sampled_from([0.25, 3.0, 8.0]),
        "sex": st.none() | st.sampled_from(["female", "male", "unknown"]),
        "pain_0_10": st.none() | st.integers(0, 10),
        "mental_status": st.none() | st.sampled_from(["alert", "verbal", "pain", "unresponsive"]),
        "injury": st.none() | st.booleans(),
        "chief_complaint": st.sampled_from(COMPLAINTS) | st.text(max_size=40),
        **{name: st.none() | st.floats(low, high) for name, (low, high) in VITALS.items()},
    }
)
# A request with no field at all is refused by the contract (and never reaches the encoder).
requests = fields.filter(lambda given: any(v is not None for v in given.values())).map(
    lambda given: TriageRequest(**given)
)


@settings(max_examples=60, deadline=None)
@given(st.lists(requests, min_size=1, max_size=20))
def test_batch_encoder_equals_features_encode(spec: dict[str, Any], batch: list[TriageRequest]) -> None:
    one_by_one = np.vstack([encode_one(r, spec) for r in batch])
    assert np.array_equal(encode_batch(batch, spec), one_by_one)


def test_single_request_goes_through_features_encode_unchanged(spec: dict[str, Any]) -> None:
    request = TriageRequest(age_years=30, heart_rate_bpm=110, chief_complaint="chest pain", injury=True)
    direct = features.encode(request.model_dump(), spec)
    assert np.array_equal(encode_one(request, spec)[0], direct)


def test_no_measurable_pressure_with_a_pulse_is_the_most_shocked_reading(spec: dict[str, Any]) -> None:
    """Imputed as missing, a child's SBP 0 read as normal: less urgent than an SBP of 1."""
    index = features.feature_names(spec).index("z_shock_index")
    readings = [
        TriageRequest(age_years=5, heart_rate_bpm=120, systolic_bp_mmhg=sbp) for sbp in (0.0, 1.0, 40.0)
    ]
    shock = encode_batch(readings, spec)[:, index]
    assert shock[0] == shock[1] == shock[2] == shock.max()  # all at the clip's top
    no_pulse = encode_one(TriageRequest(heart_rate_bpm=0, systolic_bp_mmhg=0), spec)[0, index]
    unknown = encode_one(TriageRequest(heart_rate_bpm=80), spec)[0, index]
    assert no_pulse == unknown  # 0/0 says nothing: the pulse rule speaks for it


def ktas_requests(limit: int) -> list[TriageRequest]:
    ktas = pytest.importorskip("artemis_triage.training.ktas")
    frame = ktas.load().head(limit)
    return [TriageRequest(**body) for body in ktas.request_bodies(frame)]


@pytest.fixture(scope="module")
def ktas_rows() -> list[TriageRequest]:
    return ktas_requests(400)


def test_batch_encoder_on_real_ktas_rows(spec: dict[str, Any], ktas_rows: list[TriageRequest]) -> None:
    one_by_one = np.vstack([encode_one(r, spec) for r in ktas_rows])
    assert np.array_equal(encode_batch(ktas_rows, spec), one_by_one)
