"""Physiological limits that separate a possible measurement from an impossible one.

These are deliberately wide: they reject sensor garbage and typing errors (SpO2 of 120, a heart
rate of 900), not abnormal values. Abnormal-but-possible values are exactly what triage must see.
Sources for the extremes: documented survivals (core temperature 13.7 C, Bagenholm 1999; 46.5 C,
Slovis 1979), and device ranges of clinical monitors (HR 0-350, RR 0-150).
"""

from typing import Any, NamedTuple

from pydantic import BeforeValidator, GetCoreSchemaHandler, GetJsonSchemaHandler
from pydantic.json_schema import JsonSchemaValue
from pydantic_core import CoreSchema, PydanticCustomError, core_schema


class Limit(NamedTuple):
    low: float
    high: float
    unit: str


VITAL_LIMITS: dict[str, Limit] = {
    "heart_rate_bpm": Limit(0, 350, "beats/min"),  # 0 = pulseless, a real finding
    "resp_rate_per_min": Limit(0, 150, "breaths/min"),  # 0 = apnoea, a real finding
    "spo2_pct": Limit(0, 100, "%"),
    "systolic_bp_mmhg": Limit(0, 300, "mmHg"),
    "diastolic_bp_mmhg": Limit(0, 250, "mmHg"),
    "temperature_c": Limit(10, 47, "degC"),
}

AGE_LIMIT = Limit(0, 125, "years")
PAIN_LIMIT = Limit(0, 10, "NRS 0-10")


def allowed_range(limit: Limit) -> str:
    return f"allowed range is {limit.low:g}-{limit.high:g} {limit.unit}"


def check_vital(field: str, value: float) -> float:
    """Raise ValueError naming the allowed range when a vital sign is physically impossible."""
    limit = VITAL_LIMITS[field]
    if not limit.low <= value <= limit.high:
        raise ValueError(f"{value:g} is impossible: {allowed_range(limit)}")
    return value


class PossibleVital:
    """``Annotated[float, PossibleVital("spo2_pct")]``: ``check_vital`` done inside pydantic-core.

    The range check runs in Rust, with no Python call per value, because a batch carries thousands
    of vitals. Type errors ("fast") keep pydantic's own message; only an out-of-range number (NaN
    and infinity included) gets the ``impossible_value`` error, which names the allowed range.
    """

    def __init__(self, field: str) -> None:
        self.limit = VITAL_LIMITS[field]

    def __get_pydantic_core_schema__(self, source: Any, handler: GetCoreSchemaHandler) -> CoreSchema:
        low, high, unit = self.limit
        in_range = core_schema.custom_error_schema(
            core_schema.float_schema(ge=low, le=high),
            custom_error_type="impossible_value",
            custom_error_message=f"the value is impossible: {allowed_range(self.limit)}",
            custom_error_context={"low": low, "high": high, "unit": unit},
        )
        return core_schema.chain_schema([handler(source), in_range])

    def __get_pydantic_json_schema__(
        self, schema: CoreSchema, handler: GetJsonSchemaHandler
    ) -> JsonSchemaValue:
        json_schema = handler(schema)  # a chain documents its first step: the plain number
        return {**json_schema, "minimum": self.limit.low, "maximum": self.limit.high}


def _refuse_boolean(value: Any) -> Any:
    if isinstance(value, bool):
        raise PydanticCustomError("number_not_boolean", "a number is needed here, not true or false")
    return value


# pydantic's lax mode reads true as 1 and false as 0: "heart_rate_bpm": true (a pulse is there)
# would be triaged as a heart rate of 1, "age_years": true as a one-year-old held to a child's
# danger-zone limits, which an adult's heart rate of 150 does not reach.
NotBoolean = BeforeValidator(_refuse_boolean)
