"""The fast batch decoder accepts only what the contract accepts, with the same values, and in the
contract's strict domain (JSON numbers, exact enum values) accepts everything the contract does."""

import json
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pydantic import ValidationError

from artemis_shared.limits import AGE_LIMIT, VITAL_LIMITS
from artemis_shared.triage import TriageBatchRequest, TriageRequest
from artemis_triage.assessment import wire
from artemis_triage.columns import NUMBER_FIELDS, TEXT_FIELDS, Batch

ENUMS = {
    "sex": ["female", "male", "unknown"],
    "mental_status": ["alert", "verbal", "pain", "unresponsive"],
}
RANGES = {name: (limit.low, limit.high) for name, limit in {**VITAL_LIMITS, "age_years": AGE_LIMIT}.items()}


def _number(low: float, high: float) -> st.SearchStrategy[Any]:
    inside = st.floats(low, high) | st.integers(int(low), int(high))
    edges = st.sampled_from([low, high, low - 0.001, high + 0.001, -1, 1e308])
    return inside | edges


def _strict(name: str) -> st.SearchStrategy[Any]:
    """Values of the JSON type the contract names, in and just out of range."""
    if name in ENUMS:
        return st.sampled_from(ENUMS[name])
    if name in ("injury", "ambulatory"):
        return st.booleans()
    if name == "pain_0_10":
        return st.integers(-2, 12)
    if name == "chief_complaint":
        return st.text(max_size=5) | st.sampled_from(["chest pain", "x" * 2000, "x" * 2001])
    return _number(*RANGES[name])


ODD = st.sampled_from(["72", "true", "Alert", "", 3.0, 2.5, True, False, 0, [], {}, 10**30, "NaN"])


def items(strict_only: bool) -> st.SearchStrategy[dict[str, Any]]:
    fields = (*NUMBER_FIELDS, *TEXT_FIELDS)
    odd = st.nothing() if strict_only else ODD
    value = {name: st.none() | _strict(name) | odd for name in fields}
    item = st.fixed_dictionaries({}, optional=value)
    if strict_only:
        return item
    return item | st.fixed_dictionaries({"heart_rate_bpm": st.just(80), "surprise": st.just(1)})


def bodies(strict_only: bool) -> st.SearchStrategy[bytes]:
    batch = st.fixed_dictionaries({"items": st.lists(items(strict_only), max_size=6)})
    if not strict_only:
        batch = batch | st.just({"items": [{"spo2_pct": 95}], "extra": 1}) | st.just([{"spo2_pct": 95}])
        return batch.map(lambda body: json.dumps(body).encode()) | st.sampled_from(
            [b"", b"{", b'{"items": [{"spo2_pct": NaN}]}', b'{"items": [{"spo2_pct": Infinity}]}']
        )
    return batch.map(lambda body: json.dumps(body).encode())


def contract(body: bytes) -> TriageBatchRequest | None:
    try:
        return TriageBatchRequest.model_validate_json(body)
    except ValidationError:
        return None


def assert_same(decoded: Batch, expected: Batch) -> None:
    assert decoded.size == expected.size
    for name in NUMBER_FIELDS:
        np.testing.assert_array_equal(decoded.numbers[name], expected.numbers[name], err_msg=name)
    for name in TEXT_FIELDS:
        assert getattr(decoded, name) == getattr(expected, name), name


@settings(max_examples=400, deadline=None)
@given(bodies(strict_only=False))
def test_accepts_only_what_the_contract_accepts_with_its_values(body: bytes) -> None:
    decoded, validated = wire.decode_batch(body), contract(body)
    if decoded is not None:
        assert validated is not None, body
        assert_same(decoded, Batch.of_requests(validated.items))


@settings(max_examples=300, deadline=None)
@given(bodies(strict_only=True))
def test_in_the_strict_domain_it_accepts_all_the_contract_accepts(body: bytes) -> None:
    assert (wire.decode_batch(body) is None) == (contract(body) is None), body


@pytest.mark.parametrize(
    "item",
    [{}, {"systolic_bp_mmhg": 90, "diastolic_bp_mmhg": 95}, {"chief_complaint": None, "injury": None}],
)
def test_cross_field_refusals_go_to_the_contract(item: dict[str, Any]) -> None:
    body = json.dumps({"items": [{"spo2_pct": 95}, item]}).encode()
    assert contract(body) is None
    assert wire.decode_batch(body) is None


def test_real_ktas_rows_take_the_fast_path() -> None:
    ktas = pytest.importorskip("artemis_triage.training.ktas")
    frame = ktas.load()
    rows = [b for b, ok in zip(ktas.request_bodies(frame), ktas.contract_rows(frame), strict=True) if ok]
    body = json.dumps({"items": rows[:1000]}).encode()
    decoded = wire.decode_batch(body)
    assert decoded is not None
    assert_same(decoded, Batch.of_requests([TriageRequest(**row) for row in rows[:1000]]))


def test_a_schema_shape_it_cannot_mirror_is_an_error() -> None:
    with pytest.raises(wire.UnsupportedSchemaError):
        wire._scalar({"type": "number", "exclusiveMinimum": 0})
    with pytest.raises(wire.UnsupportedSchemaError):
        wire._scalar({"type": "string", "pattern": "^a$"})
    with pytest.raises(wire.UnsupportedSchemaError):
        wire._optional(
            {"anyOf": [{"type": "number"}, {"type": "string"}, {"type": "null"}], "default": None}, {}
        )


def test_number_fields_are_the_contracts_numbers_and_booleans() -> None:
    # ``columns.NUMBER_FIELDS`` is every field not named text; a new text field must be named there.
    properties = TriageRequest.model_json_schema()["properties"]
    kinds = {name: {o.get("type") for o in properties[name]["anyOf"]} - {"null"} for name in NUMBER_FIELDS}
    assert all(kind <= {"number", "integer", "boolean"} and kind for kind in kinds.values()), kinds
