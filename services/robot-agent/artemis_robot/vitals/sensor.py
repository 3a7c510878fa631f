"""The vitals sensor interface, and the simulator's sensor that reads the victim's record.

A real sensor (a contact-free radar/thermal head, a pulse oximeter the victim is asked to hold)
implements ``VitalsSensor`` and nothing else changes. A sensor that cannot read gives no value and
the reason (FHIR data-absent-reason), never a guess.
"""

import math
import random
from collections.abc import Callable, Mapping
from typing import Protocol

from artemis_robot.mission.encounter import Encounter
from artemis_robot.vitals.noise import NoiseModel
from artemis_shared.limits import VITAL_LIMITS
from artemis_shared.messages import AbsentReason, Measurement
from artemis_sim.scene import PatientRecord, Scene

VitalSigns = Mapping[str, Measurement]  # VitalsReading field name -> reading


class VitalsSensor(Protocol):
    name: str

    def read(self, encounter: Encounter) -> VitalSigns:
        """Measure the person of this encounter; a field per vital the sensor measures."""
        ...


TruthLookup = Callable[[Encounter], PatientRecord | None]
FAILED = Measurement(absent_reason=AbsentReason.ERROR)


def _value(signs: VitalSigns, vital: str) -> float | None:
    reading = signs.get(vital)
    return None if reading is None else reading.value


def accepted(signs: VitalSigns) -> tuple[dict[str, Measurement], list[str]]:
    """The readings as the contract takes them, and the vitals it would refuse, now failed readings.

    A sensor's impossible number (SpO2 101, a diastolic above the systolic) made the whole
    ``VitalsReading`` invalid, and the error ended the mission before the victim's report went out:
    one bad value must cost that vital only.
    """
    kept = {vital: reading for vital, reading in signs.items() if vital in VITAL_LIMITS}
    refused = [
        vital
        for vital in kept
        if (value := _value(kept, vital)) is not None
        and not VITAL_LIMITS[vital].low <= value <= VITAL_LIMITS[vital].high
    ]
    systolic, diastolic = _value(kept, "systolic_bp_mmhg"), _value(kept, "diastolic_bp_mmhg")
    if systolic is not None and diastolic is not None and diastolic > systolic:
        refused += [v for v in ("systolic_bp_mmhg", "diastolic_bp_mmhg") if v not in refused]
    refused += [vital for vital in signs if vital not in VITAL_LIMITS]
    return {**kept, **{vital: FAILED for vital in refused if vital in VITAL_LIMITS}}, refused


class SimVitalsSensor:
    """Reads the simulated victim's record through ``NoiseModel``; seeded, so runs repeat."""

    name = "sim-noisy-record"

    def __init__(self, truth: TruthLookup, noise: NoiseModel | None = None, seed: int = 0) -> None:
        self._truth = truth
        self._noise = noise or NoiseModel()
        self._rng = random.Random(seed)

    def read(self, encounter: Encounter) -> VitalSigns:
        record = self._truth(encounter)
        if record is None:  # no one the simulator knows is there: nothing to measure
            return {v: Measurement(absent_reason=AbsentReason.UNKNOWN) for v in self._noise.per_vital}
        if self._rng.random() < self._noise.sensor_failure_p:
            return {v: Measurement(absent_reason=AbsentReason.ERROR) for v in self._noise.per_vital}
        return _one_cuff({v: self._read_one(v, getattr(record, v)) for v in self._noise.per_vital})

    def _read_one(self, vital: str, truth: float | None) -> Measurement:
        if truth is None:  # the record never had it: the simulator cannot invent it
            return Measurement(absent_reason=AbsentReason.UNKNOWN)
        if self._rng.random() < self._noise.vital_failure_p:
            return Measurement(absent_reason=AbsentReason.ERROR)
        return Measurement(value=self._noise.read(vital, truth, self._rng))


def _one_cuff(signs: dict[str, Measurement]) -> dict[str, Measurement]:
    """A cuff reads both pressures off one oscillation curve, so its diastolic never tops its
    systolic; the two noises drawn apart did so in 5% of reads at 80/72."""
    systolic, diastolic = _value(signs, "systolic_bp_mmhg"), _value(signs, "diastolic_bp_mmhg")
    if systolic is not None and diastolic is not None and diastolic > systolic:
        signs["diastolic_bp_mmhg"] = Measurement(value=systolic)
    return signs


def record_beside(scene: Scene, victim_in_front: Callable[[], str | None]) -> TruthLookup:
    """Truth for the sim sensor from the world: the record of the victim the robot truly stands
    beside. A real sensor measures whoever it touches, wherever the robot believes it is; looking
    the victim up at the drifted position estimate instead lost the vitals of every victim whose
    reported position was more than 2 m off."""
    victims = {v.victim_id: v for v in scene.victims}

    def lookup(_encounter: Encounter) -> PatientRecord | None:
        victim = victims.get(victim_in_front() or "")
        return victim.record if victim else None

    return lookup


def nearest_record(scene: Scene, max_distance_m: float = 2.0) -> TruthLookup:
    """Truth for the sim sensor: the record of the scene victim nearest the encounter's position."""

    def lookup(encounter: Encounter) -> PatientRecord | None:
        here = (encounter.victim_position.x_m, encounter.victim_position.y_m)
        near = [(math.dist(here, (v.x_m, v.y_m)), v) for v in scene.victims]
        near = [(d, v) for d, v in near if d <= max_distance_m]
        return min(near, key=lambda dv: dv[0])[1].record if near else None

    return lookup
