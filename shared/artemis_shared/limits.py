"""Physiological limits that separate a possible measurement from an impossible one.

These are deliberately wide: they reject sensor garbage and typing errors (SpO2 of 120, a heart
rate of 900), not abnormal values. Abnormal-but-possible values are exactly what triage must see.
Sources for the extremes: documented survivals (core temperature 13.7 C, Bagenholm 1999; 46.5 C,
Slovis 1979), and device ranges of clinical monitors (HR 0-350, RR 0-150).
"""

from typing import NamedTuple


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


def check_vital(field: str, value: float) -> float:
    """Raise ValueError naming the allowed range when a vital sign is physically impossible."""
    low, high, unit = VITAL_LIMITS[field]
    if not low <= value <= high:
        raise ValueError(f"{value:g} is impossible: allowed range is {low:g}-{high:g} {unit}")
    return value
