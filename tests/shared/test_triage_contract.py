"""The triage request refuses impossible or empty input, naming the field and the allowed range."""

import pytest
from pydantic import ValidationError

from artemis_shared.triage import TriageRequest, TriageResponse


def test_all_fields_are_optional_but_one_is_needed() -> None:
    assert TriageRequest(chief_complaint="chest pain").chief_complaint == "chest pain"
    with pytest.raises(ValidationError, match="no usable field"):
        TriageRequest()
    with pytest.raises(ValidationError, match="no usable field"):
        TriageRequest(heart_rate_bpm=None, sex=None)


@pytest.mark.parametrize(
    ("field", "value", "allowed"),
    [
        ("spo2_pct", 101, "0-100 %"),
        ("heart_rate_bpm", 400, "0-350"),
        ("resp_rate_per_min", -2, "0-150"),
        ("temperature_c", 5, "10-47"),
    ],
)
def test_impossible_vitals_name_field_and_range(field: str, value: float, allowed: str) -> None:
    with pytest.raises(ValidationError) as caught:
        TriageRequest(**{field: value})
    error = caught.value.errors()[0]
    assert error["loc"] == (field,)
    assert allowed in error["msg"]


@pytest.mark.parametrize(
    "raw", ['{"spo2_pct": NaN}', '{"heart_rate_bpm": Infinity}', '{"temperature_c": 1e999}']
)
def test_non_finite_vitals_are_impossible(raw: str) -> None:
    with pytest.raises(ValidationError) as caught:
        TriageRequest.model_validate_json(raw)
    (error,) = caught.value.errors()
    assert error["type"] == "impossible_value"
    assert "allowed range is" in error["msg"]


def test_a_range_error_carries_the_limits_and_a_type_error_keeps_its_own_message() -> None:
    with pytest.raises(ValidationError) as caught:
        TriageRequest(heart_rate_bpm=351)
    (error,) = caught.value.errors()
    assert (error["type"], error["ctx"]) == ("impossible_value", {"low": 0, "high": 350, "unit": "beats/min"})
    with pytest.raises(ValidationError) as caught:
        TriageRequest.model_validate({"heart_rate_bpm": "fast"})
    (error,) = caught.value.errors()
    assert error["type"] == "float_parsing"


NUMBER_FIELDS = [
    name
    for name, schema in TriageRequest.model_json_schema()["properties"].items()
    if any(option.get("type") in ("number", "integer") for option in schema["anyOf"])
]


@pytest.mark.parametrize("field", NUMBER_FIELDS)
@pytest.mark.parametrize("flag", [True, False])
def test_a_number_field_refuses_true_and_false(field: str, flag: bool) -> None:
    # lax pydantic would read true as 1: a heart rate of 1, or an adult aged 1 held to a child's limits
    with pytest.raises(ValidationError) as caught:
        TriageRequest.model_validate_json(f'{{"{field}": {str(flag).lower()}, "chief_complaint": "fall"}}')
    (error,) = caught.value.errors()
    assert (error["loc"], error["type"]) == ((field,), "number_not_boolean")


def test_every_number_field_is_checked_for_booleans() -> None:
    assert len(NUMBER_FIELDS) == 8  # age, six vitals, pain


def test_the_json_schema_documents_each_vital_range() -> None:
    properties = TriageRequest.model_json_schema()["properties"]
    number = next(s for s in properties["spo2_pct"]["anyOf"] if s.get("type") == "number")
    assert (number["minimum"], number["maximum"]) == (0, 100)


def test_age_and_pain_are_bounded() -> None:
    with pytest.raises(ValidationError, match="age_years"):
        TriageRequest(age_years=130)
    with pytest.raises(ValidationError, match="pain_0_10"):
        TriageRequest(pain_0_10=11)


def test_enumerations_are_checked() -> None:
    with pytest.raises(ValidationError, match="mental_status"):
        TriageRequest(mental_status="drowsy")  # type: ignore[arg-type]
    assert TriageRequest(sex="female", mental_status="pain").mental_status == "pain"


def test_response_round_trips_with_integer_levels() -> None:
    response = TriageResponse(
        acuity=2,
        probabilities={1: 0.1, 2: 0.6, 3: 0.2, 4: 0.05, 5: 0.05},
        mci_category="delayed",
        rules_fired=["esi_d.danger_zone_hr"],
        model={"name": "mlp", "version": "1", "sha256": "a" * 64},
    )
    assert TriageResponse.model_validate_json(response.model_dump_json()) == response


def test_response_probabilities_must_cover_every_level_and_sum_to_one() -> None:
    model = {"name": "mlp", "version": "1", "sha256": "a" * 64}
    with pytest.raises(ValidationError, match="every level"):
        TriageResponse(
            acuity=1, probabilities={1: 1.0}, mci_category="immediate", rules_fired=[], model=model
        )
    with pytest.raises(ValidationError, match="sum to 1"):
        TriageResponse(
            acuity=1,
            probabilities=dict.fromkeys(range(1, 6), 0.5),
            mci_category="immediate",
            rules_fired=[],
            model=model,
        )
