"""The vitals sensor interface and the simulator's noisy sensor."""

import random

from hypothesis import given
from hypothesis import strategies as st

from artemis_robot.mission.encounter import Encounter
from artemis_robot.vitals.noise import NoiseModel, VitalNoise
from artemis_robot.vitals.sensor import SimVitalsSensor, VitalsSensor, nearest_record, record_beside
from artemis_shared.limits import VITAL_LIMITS
from artemis_shared.messages import AbsentReason, PersonDetection, Pose2D, SitePoint, VitalsReading
from artemis_sim.scene import PatientRecord, Scene, SceneVictim

RECORD = PatientRecord(
    source="test", acuity=2, heart_rate_bpm=128, resp_rate_per_min=28, spo2_pct=99.5,
    systolic_bp_mmhg=90, diastolic_bp_mmhg=60, temperature_c=36.6,
)  # fmt: skip
NO_FAILURES = NoiseModel(vital_failure_p=0.0, sensor_failure_p=0.0)


def encounter(x: float = 4.0, y: float = 1.0) -> Encounter:
    pose = Pose2D(x_m=3.0, y_m=1.0, yaw_rad=0.0)
    detection = PersonDetection(
        incident_id="inc", robot_id="r1", seq=0, encounter_id="e1", detector="scripted", bearing_rad=0.0,
        robot_pose=pose, confidence=1.0,
    )  # fmt: skip
    return Encounter("e1", detection, pose, SitePoint(x_m=x, y_m=y), 0.5)


@given(st.integers(0, 10_000))
def test_the_simulated_cuff_never_reads_a_diastolic_above_its_systolic(seed: int) -> None:
    narrow = RECORD.model_copy(update={"systolic_bp_mmhg": 80.0, "diastolic_bp_mmhg": 72.0})
    signs = SimVitalsSensor(lambda _e: narrow, NO_FAILURES, seed=seed).read(encounter())
    VitalsReading(incident_id="inc", robot_id="r1", seq=1, encounter_id="e1", sensor="sim", **signs)


def test_every_contract_vital_has_a_noise_model() -> None:
    assert set(NoiseModel().per_vital) == set(VITAL_LIMITS)


@given(st.integers(0, 10_000))
def test_readings_stay_within_the_documented_tolerance(seed: int) -> None:
    sensor: VitalsSensor = SimVitalsSensor(lambda _e: RECORD, NO_FAILURES, seed=seed)
    signs = sensor.read(encounter())
    for vital, noise in NO_FAILURES.per_vital.items():
        value = signs[vital].value
        assert value is not None
        assert abs(value - getattr(RECORD, vital)) <= noise.tolerance + 1e-9, vital
    assert signs["spo2_pct"].value is not None and signs["spo2_pct"].value <= 100
    VitalsReading(incident_id="inc", robot_id="r1", seq=1, encounter_id="e1", sensor=sensor.name, **signs)


def test_readings_are_noisy_not_the_record_copied() -> None:
    sensor = SimVitalsSensor(lambda _e: RECORD, NO_FAILURES, seed=1)
    heart_rates = {sensor.read(encounter())["heart_rate_bpm"].value for _ in range(50)}
    assert len(heart_rates) >= 4


def test_same_seed_same_readings() -> None:
    def read(seed: int) -> list[float | None]:
        signs = SimVitalsSensor(lambda _e: RECORD, seed=seed).read(encounter())
        return [m.value for m in signs.values()]

    assert read(3) == read(3)


def test_a_failing_sensor_gives_no_reading_and_says_why() -> None:
    broken = SimVitalsSensor(lambda _e: RECORD, NoiseModel(sensor_failure_p=1.0))
    assert {m.absent_reason for m in broken.read(encounter()).values()} == {AbsentReason.ERROR}
    flaky = SimVitalsSensor(lambda _e: RECORD, NoiseModel(vital_failure_p=1.0, sensor_failure_p=0.0))
    assert all(
        m.value is None and m.absent_reason is AbsentReason.ERROR for m in flaky.read(encounter()).values()
    )


def test_a_vital_the_record_lacks_is_absent_not_invented() -> None:
    partial = PatientRecord(source="test", acuity=3, heart_rate_bpm=80)
    signs = SimVitalsSensor(lambda _e: partial, NO_FAILURES).read(encounter())
    assert signs["heart_rate_bpm"].value is not None
    assert signs["spo2_pct"].value is None and signs["spo2_pct"].absent_reason is AbsentReason.UNKNOWN


OTHER = PatientRecord(source="other", acuity=5, heart_rate_bpm=70)


def two_victims() -> Scene:
    """v1 with RECORD at (4.2, 1.1), v2 with OTHER at (8, 8)."""
    people = [
        SceneVictim(victim_id=vid, x_m=x, y_m=y, posture="lying", walks=False, responsive=True, record=record)
        for vid, x, y, record in (("v1", 4.2, 1.1, RECORD), ("v2", 8.0, 8.0, OTHER))
    ]
    return Scene(name="s", seed=0, width_m=10, height_m=10, rubble=[], victims=people)


def test_nearest_record_finds_the_victim_at_the_encounter() -> None:
    scene = two_victims()
    lookup = nearest_record(scene, max_distance_m=2.0)
    assert lookup(encounter(4.0, 1.0)) is RECORD
    assert lookup(encounter(1.0, 9.0)) is None


def test_record_beside_reads_whom_the_world_says_the_robot_touches_wherever_it_believes_it_is() -> None:
    scene = two_victims()
    beside: list[str | None] = ["v2"]
    lookup = record_beside(scene, lambda: beside[0])
    assert lookup(encounter(4.0, 1.0)) is OTHER  # the drifted estimate says v1; the robot is at v2
    beside[0] = None
    assert lookup(encounter(8.0, 8.0)) is None


def test_noise_model_rejects_bad_settings() -> None:
    for bad in ({"vital_failure_p": 1.5}, {"per_vital": {"pulse": VitalNoise(1, 1)}}):
        try:
            NoiseModel(**bad)  # type: ignore[arg-type]
        except ValueError as exc:
            assert next(iter(bad)) in str(exc)
        else:
            raise AssertionError(f"{bad} must be rejected")


def test_rounding_never_leaves_the_tolerance() -> None:
    noise = VitalNoise(tolerance=0.3, resolution=0.1)
    rng = random.Random(0)
    assert all(abs(noise.apply(36.65, rng, 10, 47) - 36.65) <= 0.3 + 1e-9 for _ in range(500))
