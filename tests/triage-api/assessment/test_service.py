"""The batch path answers exactly what the one-patient path answers, and ``wire.encode`` writes exactly
the JSON the shared response contract would write, without re-validating through it."""

from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from artemis_shared.triage import ModelRef, TriageBatchResponse, TriageRequest, TriageResponse
from artemis_triage.assessment import wire
from artemis_triage.assessment.service import Answer, BatchAnswer, assess_batch, assess_one
from artemis_triage.model.inference import ModelFields, OnnxModel
from artemis_triage.model.registry import load_model
from artemis_triage.training.paths import models_dir


@pytest.fixture(scope="module")
def model(model_dir: Path) -> OnnxModel:
    state = load_model(model_dir)
    assert state.model is not None, state.reason
    return state.model


def consistent(fields: dict[str, object]) -> bool:
    systolic, diastolic = fields.get("systolic_bp_mmhg"), fields.get("diastolic_bp_mmhg")
    if isinstance(systolic, float) and isinstance(diastolic, float) and diastolic > systolic:
        return False
    return any(value is not None for value in fields.values())


requests = st.fixed_dictionaries(
    {},
    optional={
        "age_years": st.none() | st.floats(0, 125) | st.sampled_from([0.25, 3.0, 8.0]),
        "sex": st.none() | st.sampled_from(["female", "male", "unknown"]),
        "heart_rate_bpm": st.none() | st.floats(0, 350) | st.sampled_from([0.0, 40.0, 150.0]),
        "resp_rate_per_min": st.none() | st.floats(0, 150) | st.sampled_from([0.0, 8.0, 35.0]),
        "spo2_pct": st.none() | st.floats(0, 100) | st.sampled_from([90.0, 92.0]),
        "systolic_bp_mmhg": st.none() | st.floats(0, 300) | st.just(80.0),
        "diastolic_bp_mmhg": st.none() | st.floats(0, 250),
        "temperature_c": st.none() | st.floats(10, 47),
        "pain_0_10": st.none() | st.integers(0, 10),
        "mental_status": st.none() | st.sampled_from(["alert", "verbal", "pain", "unresponsive"]),
        "chief_complaint": st.none() | st.sampled_from(["chest pain", "ankle", "", "cough"]),
        "injury": st.none() | st.booleans(),
        "ambulatory": st.none() | st.booleans(),
    },
).filter(consistent)


# A near-zero systolic pressure (hypothesis draws subnormal floats) overflows the shock index to inf; both
# encoders then clip it alike. numpy warns about the overflow; the answers are still compared.
@pytest.mark.filterwarnings("ignore:overflow encountered in divide:RuntimeWarning")
@settings(max_examples=80, deadline=None)
@given(st.lists(requests, min_size=1, max_size=25))
def test_batch_answers_equal_one_by_one(model: OnnxModel, bodies: list[dict[str, object]]) -> None:
    batch = [TriageRequest.model_validate(body) for body in bodies]
    assert assess_batch(batch, model)["results"] == [assess_one(r, model) for r in batch]


def test_serialisers_write_the_contracts_json(model: OnnxModel) -> None:
    batch = [
        TriageRequest(age_years=67, heart_rate_bpm=128, spo2_pct=88, mental_status="verbal"),
        TriageRequest(chief_complaint="twisted my ankle", ambulatory=True),
        TriageRequest(age_years=0.1, resp_rate_per_min=0),
    ]
    answer = assess_batch(batch, model)
    contract = TriageBatchResponse.model_validate(answer).model_dump_json().encode()
    assert wire.encode(answer) == contract
    one = assess_one(batch[0], model)
    assert wire.encode(one) == TriageResponse.model_validate(one).model_dump_json().encode()


def test_answer_types_have_the_contracts_fields_in_order() -> None:
    # The serialiser follows the typed dicts; a field added to the contract must be added there too.
    assert list(Answer.__annotations__) == list(TriageResponse.model_fields)
    assert list(BatchAnswer.__annotations__) == list(TriageBatchResponse.model_fields)
    assert list(ModelFields.__annotations__) == list(ModelRef.model_fields)


@pytest.fixture(scope="module")
def shipped() -> OnnxModel:
    """The committed model: the age effect below is a property of what triage-api serves."""
    state = load_model(models_dir())
    assert state.model is not None, state.reason
    return state.model


LEG = {
    "heart_rate_bpm": 96.0, "resp_rate_per_min": 18.0, "spo2_pct": 97.0, "pain_0_10": 6,
    "mental_status": "alert", "injury": True, "chief_complaint": "my leg is broken",
}  # fmt: skip


def test_a_missing_age_is_read_as_an_old_persons_where_that_is_more_urgent(shipped: OnnxModel) -> None:
    model = shipped
    young, old = (assess_one(TriageRequest(age_years=age, **LEG), model) for age in (30, 90))
    assert old["acuity"] < young["acuity"]  # the model's urgency rises with age
    unknown = assess_one(TriageRequest(**LEG), model)
    assert (unknown["acuity"], unknown["probabilities"]) == (old["acuity"], old["probabilities"])
    assert unknown["rules_fired"][0] == "age_unknown_read_as_old"
    assert "age_unknown_read_as_old" not in young["rules_fired"] + old["rules_fired"]
    (in_batch,) = assess_batch([TriageRequest(**LEG)], model)["results"]
    assert in_batch == unknown


def test_a_missing_age_keeps_the_models_own_reading_where_that_is_as_urgent(shipped: OnnxModel) -> None:
    model = shipped
    chest = TriageRequest(heart_rate_bpm=88, spo2_pct=96, chief_complaint="chest pain", mental_status="alert")
    answer = assess_one(chest, model)
    assert answer["acuity"] == 2 and "age_unknown_read_as_old" not in answer["rules_fired"]
