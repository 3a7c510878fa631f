"""The simulated sensor's noise model: how far a reading may stray from the truth, and how often
the sensor fails to read at all.

Tolerances (the half-width every reading stays within):
- heart rate +-5 bpm and respiratory rate +-3 /min: the DARPA Triage Challenge's scoring
  tolerances (../shared/docs/triage-references.md), i.e. a reading inside them scores as right;
- skin temperature +-0.3 C: Dr. Spot's contact-free figure after compensation (same document);
- SpO2 +-2 %: a typical pulse-oximeter accuracy claim (our assumption, not a measured figure);
- blood pressure +-8 mmHg: the standard deviation ISO 81060-2 allows a cuff (our assumption).
Errors are Gaussian with sigma = tolerance / 2, cut off at the tolerance, then rounded to the
sensor's resolution and kept inside physiological limits (SpO2 never above 100).
Each vital fails on its own with ``vital_failure_p`` (no reading, reason "error"), and the whole
sensor (no contact, victim out of view) with ``sensor_failure_p``.
"""

import random
from dataclasses import dataclass, field

from artemis_shared.limits import VITAL_LIMITS


@dataclass(frozen=True)
class VitalNoise:
    tolerance: float
    resolution: float  # readings are rounded to this step

    def apply(self, truth: float, rng: random.Random, low: float, high: float) -> float:
        error = max(-self.tolerance, min(self.tolerance, rng.gauss(0.0, self.tolerance / 2)))
        value = round((truth + error) / self.resolution) * self.resolution
        # Rounding must not carry a reading outside the tolerance it promises.
        value = max(truth - self.tolerance, min(truth + self.tolerance, value))
        return round(max(low, min(high, value)), 3)


def _default_noise() -> dict[str, VitalNoise]:
    return {
        "heart_rate_bpm": VitalNoise(5.0, 1.0),
        "resp_rate_per_min": VitalNoise(3.0, 1.0),
        "spo2_pct": VitalNoise(2.0, 1.0),
        "systolic_bp_mmhg": VitalNoise(8.0, 1.0),
        "diastolic_bp_mmhg": VitalNoise(8.0, 1.0),
        "temperature_c": VitalNoise(0.3, 0.1),
    }


@dataclass(frozen=True)
class NoiseModel:
    per_vital: dict[str, VitalNoise] = field(default_factory=_default_noise)
    vital_failure_p: float = 0.03
    sensor_failure_p: float = 0.02

    def __post_init__(self) -> None:
        unknown = set(self.per_vital) - set(VITAL_LIMITS)
        if unknown:
            raise ValueError(f"per_vital: unknown vitals {sorted(unknown)}")
        for name, p in (
            ("vital_failure_p", self.vital_failure_p),
            ("sensor_failure_p", self.sensor_failure_p),
        ):
            if not 0.0 <= p <= 1.0:
                raise ValueError(f"{name} must be a probability, got {p}")

    def read(self, vital: str, truth: float, rng: random.Random) -> float:
        limit = VITAL_LIMITS[vital]
        return self.per_vital[vital].apply(truth, rng, limit.low, limit.high)
