"""Each ESI safety floor fires exactly past its limit (triage-references.md), and never lowers urgency."""

from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from artemis_shared.triage import TriageRequest
from artemis_triage.rules import esi

ADULT = {"age_years": 40.0}


def fired_names(**fields: Any) -> list[str]:
    return esi.floor(TriageRequest(**fields))[1]


def cap(**fields: Any) -> int:
    return esi.floor(TriageRequest(**fields))[0]


# (rule, field, value that fires, nearest value that does not, other fields)
BOUNDARIES = [
    ("esi_a_spo2_below_90", "spo2_pct", 89.9, 90.0, ADULT),
    ("esi_a_resp_rate_below_8", "resp_rate_per_min", 7.9, 8.0, ADULT),
    ("esi_a_resp_rate_above_35", "resp_rate_per_min", 35.1, 35.0, ADULT),
    ("esi_a_heart_rate_below_40", "heart_rate_bpm", 39.9, 40.0, ADULT),
    ("esi_a_heart_rate_above_150", "heart_rate_bpm", 150.1, 150.0, ADULT),
    ("esi_a_sbp_below_80", "systolic_bp_mmhg", 79.9, 80.0, ADULT),
    ("esi_d_spo2_below_92", "spo2_pct", 91.9, 92.0, ADULT),
    ("esi_d_danger_heart_rate", "heart_rate_bpm", 100.1, 100.0, ADULT),
    ("esi_d_danger_resp_rate", "resp_rate_per_min", 20.1, 20.0, ADULT),
    ("esi_d_danger_heart_rate", "heart_rate_bpm", 140.1, 140.0, {"age_years": 5.0}),
    ("esi_d_danger_resp_rate", "resp_rate_per_min", 30.1, 30.0, {"age_years": 5.0}),
    ("esi_d_danger_heart_rate", "heart_rate_bpm", 160.1, 160.0, {"age_years": 1.0}),
    ("esi_d_danger_resp_rate", "resp_rate_per_min", 40.1, 40.0, {"age_years": 1.0}),
    ("esi_d_danger_heart_rate", "heart_rate_bpm", 180.1, 180.0, {"age_years": 0.1}),
    ("esi_d_danger_resp_rate", "resp_rate_per_min", 50.1, 50.0, {"age_years": 0.1}),
    ("esi_d_febrile_infant_under_3_months", "temperature_c", 38.0, 37.9, {"age_years": 0.2}),
]


@pytest.mark.parametrize(("rule", "field", "fires", "quiet", "others"), BOUNDARIES)
def test_rule_fires_just_past_its_limit_and_not_at_it(
    rule: str, field: str, fires: float, quiet: float, others: dict[str, Any]
) -> None:
    assert rule in fired_names(**others, **{field: fires})
    assert rule not in fired_names(**others, **{field: quiet})


@pytest.mark.parametrize("rule", [r.name for r in esi.ESI_RULES])
def test_every_rule_has_a_boundary_or_state_test(rule: str) -> None:
    covered = {b[0] for b in BOUNDARIES} | {
        "esi_a_unresponsive",
        "esi_a_apnea",
        "esi_a_pulseless",
        "esi_b_responds_to_voice_only",
    }
    assert rule in covered


def test_level_1_states() -> None:
    assert fired_names(resp_rate_per_min=0) == ["esi_a_apnea"]  # apnoea, not also "below 8"
    assert fired_names(heart_rate_bpm=0) == ["esi_a_pulseless"]
    assert fired_names(mental_status="unresponsive") == ["esi_a_unresponsive"]
    assert fired_names(mental_status="pain") == ["esi_a_unresponsive"]  # ESI v4: P or U on AVPU
    assert cap(mental_status="unresponsive") == 1


def test_responds_to_voice_is_at_most_level_2_and_alert_fires_nothing() -> None:
    assert fired_names(mental_status="verbal") == ["esi_b_responds_to_voice_only"]
    assert cap(mental_status="verbal") == 2
    assert fired_names(mental_status="alert") == []


def test_caps_follow_the_decision_point() -> None:
    assert cap(spo2_pct=89) == 1
    assert cap(spo2_pct=91) == 2
    assert cap(spo2_pct=97) == 5  # nothing fired: the rules leave the model's answer alone


def test_unknown_age_uses_the_adult_limits() -> None:
    assert "esi_d_danger_heart_rate" in fired_names(heart_rate_bpm=110)
    assert "esi_a_heart_rate_above_150" in fired_names(heart_rate_bpm=160)
    assert "esi_a_sbp_below_80" in fired_names(systolic_bp_mmhg=70)


def test_normal_child_vitals_do_not_fire_adult_limits() -> None:
    infant = {"age_years": 0.5, "heart_rate_bpm": 150, "resp_rate_per_min": 38, "systolic_bp_mmhg": 75}
    assert fired_names(**infant) == []
    assert fired_names(age_years=8.0, heart_rate_bpm=120) == ["esi_d_danger_heart_rate"]  # 8 is adult


def test_low_limits_apply_to_children_too() -> None:
    assert "esi_a_heart_rate_below_40" in fired_names(age_years=2, heart_rate_bpm=35)
    assert "esi_a_resp_rate_below_8" in fired_names(age_years=2, resp_rate_per_min=6)


def test_fever_rule_only_for_young_infants() -> None:
    assert fired_names(age_years=0.3, temperature_c=39.0) == []
    assert fired_names(temperature_c=40.0) == []


def test_every_fired_rule_is_named_and_several_can_fire() -> None:
    names = fired_names(age_years=50, spo2_pct=85, heart_rate_bpm=160, resp_rate_per_min=40)
    assert set(names) == {
        "esi_a_spo2_below_90",
        "esi_d_spo2_below_92",
        "esi_a_heart_rate_above_150",
        "esi_d_danger_heart_rate",
        "esi_a_resp_rate_above_35",
        "esi_d_danger_resp_rate",
    }


def test_missing_vitals_never_fire() -> None:
    assert fired_names(chief_complaint="chest pain") == []
    assert fired_names(age_years=0.1) == []


# --- monotone: worsening a single vital never relaxes the floor ----------------------------------

# A reference value inside every age band's normal range; "worse" means further from it.
REFERENCE = {
    "heart_rate_bpm": 80.0,
    "resp_rate_per_min": 16.0,
    "spo2_pct": 100.0,
    "systolic_bp_mmhg": 120.0,
    "diastolic_bp_mmhg": 80.0,
    "temperature_c": 37.0,
}
LIMITS = {
    "heart_rate_bpm": (0, 350),
    "resp_rate_per_min": (0, 150),
    "spo2_pct": (0, 100),
    "systolic_bp_mmhg": (0, 300),
    "diastolic_bp_mmhg": (0, 250),
    "temperature_c": (10, 47),
}
MENTAL_ORDER = ["alert", "verbal", "pain", "unresponsive"]

# The other vitals are absent or unremarkable: a patient whose other vitals already force level 1
# would hide a non-monotone rule in the one being worsened.
NORMAL = {
    "heart_rate_bpm": (50, 99),
    "resp_rate_per_min": (10, 20),
    "spo2_pct": (94, 100),
    "systolic_bp_mmhg": (95, 160),
    "diastolic_bp_mmhg": (50, 90),
    "temperature_c": (36, 37.9),
}
ages = st.none() | st.floats(0, 125) | st.sampled_from([0.1, 0.25, 1.0, 3.0, 5.0, 8.0, 30.0])


def patients(vital: str) -> st.SearchStrategy[dict[str, Any]]:
    others = {name: st.none() | st.floats(*NORMAL[name]) for name in REFERENCE if name != vital}
    return st.fixed_dictionaries({"age_years": ages, **others, vital: st.floats(*LIMITS[vital])})


def worsened(value: float, reference: float, fraction: float, low: float, high: float) -> float:
    """A value at least as far from the reference as ``value``, on the same side."""
    edge = high if value > reference else low
    return value + (edge - value) * fraction


def valid(fields: dict[str, Any]) -> bool:
    sbp, dbp = fields.get("systolic_bp_mmhg"), fields.get("diastolic_bp_mmhg")
    return any(v is not None for v in fields.values()) and not (
        sbp is not None and dbp is not None and dbp > sbp
    )


@pytest.mark.parametrize("vital", list(REFERENCE))
@settings(max_examples=150, deadline=None)
@given(data=st.data(), fraction=st.floats(0, 1))
def test_worsening_one_vital_never_relaxes_the_floor(
    vital: str, data: st.DataObject, fraction: float
) -> None:
    patient = data.draw(patients(vital))
    worse = {**patient, vital: worsened(patient[vital], REFERENCE[vital], fraction, *LIMITS[vital])}
    if valid(patient) and valid(worse):
        assert esi.floor(TriageRequest(**worse))[0] <= esi.floor(TriageRequest(**patient))[0]


@settings(max_examples=100, deadline=None)
@given(patients("heart_rate_bpm"), st.sampled_from(MENTAL_ORDER), st.integers(0, 3))
def test_worsening_mental_status_never_relaxes_the_floor(
    patient: dict[str, Any], mental: str, steps: int
) -> None:
    start = MENTAL_ORDER.index(mental)
    better, worse = (
        {**patient, "mental_status": mental},
        {**patient, "mental_status": MENTAL_ORDER[min(start + steps, 3)]},
    )
    assert esi.floor(TriageRequest(**worse))[0] <= esi.floor(TriageRequest(**better))[0]


@settings(max_examples=100, deadline=None)
@given(st.lists(st.sampled_from(list(REFERENCE)).flatmap(patients), min_size=1, max_size=30))
def test_batch_floors_equal_one_by_one(batch: list[dict[str, Any]]) -> None:
    requests = [TriageRequest(**fields) for fields in batch if valid(fields)]
    if requests:
        caps, names = esi.floor_batch(requests)
        assert list(zip(caps.tolist(), names, strict=True)) == [esi.floor(r) for r in requests]


# --- age-band edges: the reference's table, read the more urgent way where its rows meet --------

# (age, heart rate over, resp rate over): triage-references.md, ESI decision point D. A band's lower
# edge ("3 months", "3 years") belongs to the older band, whose limits are lower: the urgent reading.
BAND_EDGES = [
    (0.0, 180.0, 50.0),
    (0.2499, 180.0, 50.0),
    (0.25, 160.0, 40.0),
    (2.9999, 160.0, 40.0),
    (3.0, 140.0, 30.0),
    (7.9999, 140.0, 30.0),
    (8.0, 100.0, 20.0),
    (125.0, 100.0, 20.0),
]


@pytest.mark.parametrize(("age", "heart", "resp"), BAND_EDGES)
def test_danger_zone_limits_at_the_age_band_edges_single_and_batch(
    age: float, heart: float, resp: float
) -> None:
    cases = [
        ({"heart_rate_bpm": heart + 0.1}, "esi_d_danger_heart_rate", True),
        ({"heart_rate_bpm": heart}, "esi_d_danger_heart_rate", False),
        ({"resp_rate_per_min": resp + 0.1}, "esi_d_danger_resp_rate", True),
        ({"resp_rate_per_min": resp}, "esi_d_danger_resp_rate", False),
    ]
    requests = [TriageRequest(age_years=age, **fields) for fields, _, _ in cases]
    _, batch_names = esi.floor_batch(requests)
    for (fields, rule, fires), request, names in zip(cases, requests, batch_names, strict=True):
        assert (rule in esi.floor(request)[1]) is fires, (age, fields)
        assert (rule in names) is fires, (age, fields)
