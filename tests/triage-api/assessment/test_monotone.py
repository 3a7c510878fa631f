"""Worsening any single vital never makes the answer less urgent: what the service guarantees.

The guarantee is built from two parts, and these tests check both through the real serving path
(encoding, onnxruntime, decision, rules, colour):

1. The safety floors and the START/JumpSTART colour are monotone: worsening one vital never
   relaxes a floor or a colour (``rules/test_esi.py`` checks the floors alone).
2. The answer is ``min(model level, floors)``; a minimum of monotone functions is monotone.

So the whole answer is monotone wherever the model's own level is, and the floors hold regardless.
A trained network is not monotone by construction: between two readings where no rule changes,
its level can move either way. Here a model that ignores its input stands in for "a monotone
model", which isolates the service's part; with any model, the answer is never less urgent than
the floors of the worse reading. The rate at which the trained model itself is not monotone is
measured on KTAS rows by ``bench/bench_triage.py`` (figure ``monotonicity``), not asserted.
"""

from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from artemis_shared.triage import MciCategory, TriageRequest
from artemis_triage.assessment.service import assess_one
from artemis_triage.model.inference import OnnxModel
from artemis_triage.model.registry import load_model
from artemis_triage.rules import esi

REFERENCE = {
    "heart_rate_bpm": 80.0,
    "resp_rate_per_min": 16.0,
    "spo2_pct": 100.0,
    "systolic_bp_mmhg": 120.0,
    "temperature_c": 37.0,
}
LIMITS = {
    "heart_rate_bpm": (0, 350),
    "resp_rate_per_min": (0, 150),
    "spo2_pct": (0, 100),
    "systolic_bp_mmhg": (0, 300),
    "temperature_c": (10, 47),
}
NORMAL = {
    "heart_rate_bpm": (50, 99),
    "resp_rate_per_min": (15, 20),
    "spo2_pct": (94, 100),
    "systolic_bp_mmhg": (100, 160),
    "temperature_c": (36, 37.9),
}
URGENCY = {MciCategory.MINOR: 0, MciCategory.DELAYED: 1, MciCategory.IMMEDIATE: 2}


def model(folder: Path) -> OnnxModel:
    state = load_model(folder)
    assert state.model is not None, state.reason
    return state.model


def patients(vital: str) -> st.SearchStrategy[dict[str, Any]]:
    others = {name: st.none() | st.floats(*NORMAL[name]) for name in REFERENCE if name != vital}
    return st.fixed_dictionaries(
        {
            "age_years": st.none() | st.floats(0, 125),
            **others,
            vital: st.floats(*LIMITS[vital]),
            "mental_status": st.none() | st.sampled_from(["alert", "verbal"]),
            "ambulatory": st.none() | st.booleans(),
            "chief_complaint": st.sampled_from([None, "chest pain", "ankle"]),
        }
    )


def worsened(value: float, vital: str, fraction: float) -> float:
    low, high = LIMITS[vital]
    edge = high if value > REFERENCE[vital] else low
    return value + (edge - value) * fraction


@pytest.fixture(scope="module", params=[3, 5])
def monotone_model(request: pytest.FixtureRequest, constant_model_dir: Callable[[int], Path]) -> OnnxModel:
    return model(constant_model_dir(request.param))


@pytest.mark.parametrize("vital", list(REFERENCE))
@settings(max_examples=60, deadline=None)
@given(data=st.data(), fraction=st.floats(0, 1))
def test_with_a_monotone_model_worsening_never_lowers_urgency(
    monotone_model: OnnxModel, vital: str, data: st.DataObject, fraction: float
) -> None:
    patient = data.draw(patients(vital))
    before = assess_one(TriageRequest(**patient), monotone_model)
    after = assess_one(
        TriageRequest(**{**patient, vital: worsened(patient[vital], vital, fraction)}), monotone_model
    )
    assert after["acuity"] <= before["acuity"]
    assert URGENCY[after["mci_category"]] >= URGENCY[before["mci_category"]]


@pytest.mark.parametrize("vital", list(REFERENCE))
@settings(max_examples=60, deadline=None)
@given(data=st.data())
def test_with_any_model_the_answer_respects_the_floors(
    model_dir: Path, vital: str, data: st.DataObject
) -> None:
    request = TriageRequest(**data.draw(patients(vital)))
    answer = assess_one(request, model(model_dir))
    assert answer["acuity"] <= esi.floor(request)[0]
