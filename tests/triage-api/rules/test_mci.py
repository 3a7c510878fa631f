"""START (adults) and JumpSTART (children) from what the robot knows, with the documented mapping
of missing inputs; and the way the colour and the ESI floors combine in ``rules.apply``."""

from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from artemis_shared.triage import MciCategory, TriageRequest
from artemis_triage import rules
from artemis_triage.rules import mci

IMMEDIATE, DELAYED, MINOR = MciCategory.IMMEDIATE, MciCategory.DELAYED, MciCategory.MINOR


def colour(**fields: Any) -> tuple[MciCategory, str | None]:
    return mci.colour(TriageRequest(**fields))


@pytest.mark.parametrize(
    ("fields", "expected"),
    [
        ({"ambulatory": True, "resp_rate_per_min": 40}, (MINOR, "start_walking")),  # walking is asked first
        ({"resp_rate_per_min": 0}, (IMMEDIATE, "start_apnea_airway_not_repositioned")),
        ({"resp_rate_per_min": 31}, (IMMEDIATE, "start_resp_rate_above_30")),
        ({"resp_rate_per_min": 30}, (DELAYED, None)),
        ({"heart_rate_bpm": 0}, (IMMEDIATE, "start_no_pulse")),
        ({"systolic_bp_mmhg": 79}, (IMMEDIATE, "start_sbp_below_80_no_radial_pulse")),
        ({"systolic_bp_mmhg": 80}, (DELAYED, None)),
        ({"mental_status": "verbal"}, (IMMEDIATE, "start_cannot_follow_commands")),
        ({"mental_status": "unresponsive"}, (IMMEDIATE, "start_cannot_follow_commands")),
        ({"mental_status": "alert", "resp_rate_per_min": 18}, (DELAYED, None)),
        ({"ambulatory": False, "chief_complaint": "leg hurts"}, (DELAYED, None)),
    ],
)
def test_start_for_adults(fields: dict[str, Any], expected: tuple[MciCategory, str | None]) -> None:
    assert colour(age_years=35, **fields) == expected


@pytest.mark.parametrize(
    ("fields", "expected"),
    [
        ({"ambulatory": True}, (MINOR, "jumpstart_walking")),
        ({"resp_rate_per_min": 0}, (IMMEDIATE, "jumpstart_apnea_rescue_breaths_needed")),
        ({"resp_rate_per_min": 14.9}, (IMMEDIATE, "jumpstart_resp_rate_outside_15_45")),
        ({"resp_rate_per_min": 15}, (DELAYED, None)),
        ({"resp_rate_per_min": 45}, (DELAYED, None)),
        ({"resp_rate_per_min": 45.1}, (IMMEDIATE, "jumpstart_resp_rate_outside_15_45")),
        ({"heart_rate_bpm": 0}, (IMMEDIATE, "jumpstart_no_pulse")),
        ({"mental_status": "pain"}, (IMMEDIATE, "jumpstart_avpu_p_or_u")),
        ({"mental_status": "verbal"}, (DELAYED, None)),  # V is not a JumpSTART trigger
        ({"systolic_bp_mmhg": 70}, (DELAYED, None)),  # no pressure proxy for children
    ],
)
def test_jumpstart_for_children(fields: dict[str, Any], expected: tuple[MciCategory, str | None]) -> None:
    assert colour(age_years=5, **fields) == expected


def test_algorithm_by_age() -> None:
    assert colour(age_years=7.9, resp_rate_per_min=12)[0] is IMMEDIATE  # JumpSTART: under 15
    assert colour(age_years=8.0, resp_rate_per_min=12)[0] is DELAYED  # START from 8 years
    assert colour(resp_rate_per_min=12)[0] is DELAYED  # unknown age: START
    assert colour(age_years=0.5, resp_rate_per_min=35)[0] is DELAYED  # infants follow JumpSTART


def test_unknown_walking_is_never_minor_and_nothing_known_is_delayed() -> None:
    assert colour(chief_complaint="scratch on my arm", pain_0_10=1) == (DELAYED, None)
    assert colour(heart_rate_bpm=72) == (DELAYED, None)


@settings(max_examples=200, deadline=None)
@given(
    age=st.none() | st.floats(0, 125),
    rr=st.none() | st.floats(0, 150),
    hr=st.none() | st.floats(0, 350),
    mental=st.none() | st.sampled_from(["alert", "verbal", "pain", "unresponsive"]),
    walks=st.none() | st.booleans(),
)
def test_the_service_never_answers_expectant(
    age: float | None, rr: float | None, hr: float | None, mental: str | None, walks: bool | None
) -> None:
    request = TriageRequest(
        age_years=age,
        resp_rate_per_min=rr,
        heart_rate_bpm=hr,
        mental_status=mental,
        ambulatory=walks,
        chief_complaint="x",
    )
    assert rules.apply(request, 5).mci_category is not MciCategory.EXPECTANT


def test_every_step_name_is_declared() -> None:
    seen = {
        colour(age_years=age, **fields)[1]
        for age in (5, 35)
        for fields in (
            {"ambulatory": True},
            {"resp_rate_per_min": 0},
            {"resp_rate_per_min": 60},
            {"heart_rate_bpm": 0},
            {"systolic_bp_mmhg": 50},
            {"mental_status": "pain"},
        )
    }
    assert seen - {None} == set(mci.STEP_NAMES)


# --- combining model, floors and colour -------------------------------------------------------


def test_rules_only_raise_urgency() -> None:
    calm = TriageRequest(age_years=40, heart_rate_bpm=80, spo2_pct=98)
    assert rules.apply(calm, 4).acuity == 4  # nothing fires: the model's level stands
    assert rules.apply(calm, 2).acuity == 2
    sick = TriageRequest(age_years=40, spo2_pct=91)
    assert rules.apply(sick, 4).acuity == 2
    assert rules.apply(sick, 1).acuity == 1  # a more urgent model answer is kept


@settings(max_examples=200, deadline=None)
@given(
    model_level=st.integers(1, 5),
    spo2=st.none() | st.floats(0, 100),
    hr=st.none() | st.floats(0, 350),
    rr=st.none() | st.floats(0, 150),
    mental=st.none() | st.sampled_from(["alert", "verbal", "pain", "unresponsive"]),
)
def test_answer_is_never_less_urgent_than_model_or_any_fired_rule(
    model_level: int, spo2: float | None, hr: float | None, rr: float | None, mental: str | None
) -> None:
    request = TriageRequest(
        spo2_pct=spo2, heart_rate_bpm=hr, resp_rate_per_min=rr, mental_status=mental, chief_complaint="x"
    )
    answer = rules.apply(request, model_level)
    caps = {r.name: r.cap for r in rules.esi.ESI_RULES}
    assert answer.acuity <= model_level
    assert all(answer.acuity <= caps[name] for name in answer.rules_fired if name in caps)
    assert answer.acuity == min([model_level, *(caps[n] for n in answer.rules_fired if n in caps)])


def test_level_1_is_always_coloured_immediate() -> None:
    walking_but_hypoxic = TriageRequest(age_years=30, ambulatory=True, spo2_pct=85)
    answer = rules.apply(walking_but_hypoxic, 3)
    assert (answer.acuity, answer.mci_category) == (1, IMMEDIATE)
    assert answer.rules_fired == [
        "esi_a_spo2_below_90",
        "esi_d_spo2_below_92",
        "start_walking",
        rules.ACUITY_1_IS_IMMEDIATE,
    ]
    assert rules.apply(TriageRequest(chief_complaint="cardiac arrest"), 1).mci_category is IMMEDIATE
    assert rules.apply(TriageRequest(ambulatory=True), 4).mci_category is MINOR


@settings(max_examples=200, deadline=None)
@given(
    st.lists(
        st.fixed_dictionaries(
            {
                "age_years": st.none() | st.sampled_from([0.1, 5, 7.99, 8, 35]),
                "ambulatory": st.none() | st.booleans(),
                "resp_rate_per_min": st.none() | st.sampled_from([0, 14.9, 15, 30, 30.1, 45, 45.1]),
                "heart_rate_bpm": st.none() | st.sampled_from([0, 0.5, 80]),
                "systolic_bp_mmhg": st.none() | st.sampled_from([79.9, 80, 120]),
                "mental_status": st.none() | st.sampled_from(["alert", "verbal", "pain", "unresponsive"]),
                "chief_complaint": st.just("x"),
            }
        ),
        min_size=1,
        max_size=30,
    ),
    st.lists(st.integers(1, 5), min_size=30, max_size=30),
)
def test_batch_colours_and_rules_equal_one_by_one(batch: list[dict[str, Any]], levels: list[int]) -> None:
    requests = [TriageRequest(**fields) for fields in batch]
    levels = levels[: len(requests)]
    ruled = rules.apply_batch(requests, levels)
    one_by_one = [rules.apply(r, level) for r, level in zip(requests, levels, strict=True)]
    assert list(zip(*ruled, strict=True)) == one_by_one
