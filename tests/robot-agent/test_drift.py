"""The reckoned pose's error covariance: closed-form cases, and a Monte Carlo of the noise it models."""

import math
import random
from dataclasses import dataclass, replace

import pytest
from helpers.scripted_body import CONFIG, PERIOD_S, BlinkingBody, approaching, statuses

from artemis_robot.backend.base import RobotBackend, VelocityCommand
from artemis_robot.localisation.dead_reckoning import DeadReckoner, Pose
from artemis_robot.localisation.drift import BIAS, THETA, DriftModel, PoseCovariance
from artemis_robot.localisation.victim import PERSON_EXTENT_SD_M, location_uncertainty_m, pose_uncertainty_m
from artemis_robot.mission.encounter import Encounter, NextSeq, Publish
from artemis_shared.messages import MAX_LOCATION_UNCERTAINTY_M, VictimReport

NO_NOISE = DriftModel(0.0, 0.0, 0.0, 0.0, 0.0)
DT = 1 / 15


def _drive(cov: PoseCovariance, seconds: float, yaw: float, velocity: tuple[float, float]) -> None:
    for _ in range(round(seconds / DT)):
        cov.predict(DT, yaw, velocity)


def test_standing_still_only_the_legs_noise_moves_the_position_while_the_heading_drifts() -> None:
    model = DriftModel()
    cov = PoseCovariance(model)
    _drive(cov, 100.0, 0.3, (0.0, 0.0))
    steps = round(100.0 / DT)  # a heading error swings nothing when nothing is driven
    assert cov.position_sd_m() == pytest.approx(model.odometry_white_m_s * DT * math.sqrt(steps))
    assert cov.heading_sd_rad > 0.1  # the uncalibrated bias alone: 0.003 rad/s x 100 s = 0.3 rad


def test_a_bias_left_after_calibration_bends_a_straight_drive_quadratically() -> None:
    bias_sd, speed, seconds = 0.001, 0.5, 60.0
    cov = PoseCovariance(NO_NOISE)
    cov.p[BIAS, BIAS] = bias_sd**2
    _drive(cov, seconds, 0.0, (speed, 0.0))
    # heading error b t, so the lateral error is the integral of v b t: v b T^2 / 2
    assert cov.position_sd_m() == pytest.approx(speed * bias_sd * seconds**2 / 2, rel=0.01)
    assert cov.heading_sd_rad == pytest.approx(bias_sd * seconds, rel=0.01)


def test_an_odometry_scale_error_stretches_the_distance_driven() -> None:
    cov = PoseCovariance(DriftModel(0.0, 0.0, 0.0, odometry_scale_sd=0.03, odometry_white_m_s=0.0))
    _drive(cov, 20.0, math.pi / 4, (0.5, 0.0))
    assert cov.position_sd_m() == pytest.approx(0.03 * 10.0, rel=0.01)


def test_driving_out_and_back_undoes_the_scale_error_but_not_the_heading_error() -> None:
    cov = PoseCovariance(DriftModel(0.0, 0.0, 0.0, odometry_scale_sd=0.03, odometry_white_m_s=0.0))
    _drive(cov, 20.0, 0.0, (0.5, 0.0))
    _drive(cov, 20.0, 0.0, (-0.5, 0.0))  # the same axis both ways: its scale error cancels
    assert cov.position_sd_m() == pytest.approx(0.0, abs=1e-9)


def test_calibration_leaves_only_the_averaged_white_noise_of_the_bias() -> None:
    model = DriftModel()
    cov = PoseCovariance(model)
    _drive(cov, 30.0, 0.0, (0.5, 0.0))
    heading_before = cov.heading_sd_rad
    cov.calibrated(45)
    assert cov.p[BIAS, BIAS] == pytest.approx(model.gyro_white_rad_s**2 / 45)
    assert cov.p[BIAS, THETA] == 0.0  # the new estimate owes nothing to the old one
    assert cov.heading_sd_rad == heading_before  # the heading already lost stays lost


def test_a_person_ahead_carries_the_heading_error_out_along_the_reach() -> None:
    cov = PoseCovariance(NO_NOISE)
    cov.p[THETA, THETA] = 0.1**2
    near = location_uncertainty_m(cov, Pose(0.0, 0.0, 0.0), 0.2, driven_m=10.0)
    far = location_uncertainty_m(cov, Pose(0.0, 0.0, 0.0), 3.0, driven_m=10.0)
    assert far > near > PERSON_EXTENT_SD_M
    still = location_uncertainty_m(PoseCovariance(NO_NOISE), Pose(0.0, 0.0, 0.0), 0.5, driven_m=10.0)
    assert still == pytest.approx(PERSON_EXTENT_SD_M, abs=0.01)


def test_a_heading_lost_altogether_states_no_more_than_the_drive_allows() -> None:
    cov = PoseCovariance(DriftModel())
    _drive(cov, 3600.0, 0.0, (1.0, 0.0))  # an hour without calibrating: linearised, it explodes
    assert cov.position_sd_m() > 10_000
    stated = location_uncertainty_m(cov, Pose(0.0, 0.0, 0.0), 0.5, driven_m=300.0)
    assert stated <= 2 * 300.0 + 0.88 + PERSON_EXTENT_SD_M
    huge = location_uncertainty_m(cov, Pose(0.0, 0.0, 0.0), 0.5, driven_m=3600.0)
    assert huge == MAX_LOCATION_UNCERTAINTY_M


def _wander(rng: random.Random, model: DriftModel, seconds: float) -> tuple[float, float]:
    """One robot: the true body under the model's noise, and its reckoner. Returns (error, stated)."""
    bias = rng.gauss(0, model.gyro_initial_bias_rad_s)
    scale = (1 + rng.gauss(0, model.odometry_scale_sd), 1 + rng.gauss(0, model.odometry_scale_sd))
    still = [bias + rng.gauss(0, model.gyro_white_rad_s) for _ in range(45)]
    dr = DeadReckoner(Pose(0.0, 0.0, 0.0), drift=model)
    dr.calibrate(0.0, still)
    x = y = yaw = 0.0
    turn = 0.0
    for k in range(round(seconds / DT) + 1):
        if k % 30 == 0:
            turn = rng.uniform(-0.6, 0.6)
        bias += rng.gauss(0, model.gyro_bias_walk_rad_s_sqrt_s * math.sqrt(DT))
        legs = (
            0.5 * scale[0] + rng.gauss(0, model.odometry_white_m_s),
            rng.gauss(0, model.odometry_white_m_s),
        )
        dr.update(
            k * DT, turn + bias + rng.gauss(0, model.gyro_white_rad_s), VelocityCommand(0.5, 0, turn), legs
        )
        x, y = x + 0.5 * math.cos(yaw) * DT, y + 0.5 * math.sin(yaw) * DT
        yaw += turn * DT
    return math.dist((x, y), (dr.pose.x_m, dr.pose.y_m)), dr.uncertainty.position_sd_m()


def test_the_stated_sigma_holds_the_errors_the_modelled_noise_makes() -> None:
    rng = random.Random(7)
    runs = [_wander(rng, DriftModel(), 90.0) for _ in range(150)]
    within = sum(error <= sd for error, sd in runs) / len(runs)
    within_twice = sum(error <= 2 * sd for error, sd in runs) / len(runs)
    # A circle of 1 / 2 worst-direction sigmas holds 39-68% / 86-95% of Gaussian errors (round to flat).
    assert 0.3 <= within <= 0.8
    assert 0.8 <= within_twice <= 0.99


def test_the_robot_states_its_own_drift_as_it_drives_and_more_for_the_person_it_reaches() -> None:
    body, detector, agent = approaching()
    detector.sees = False
    for _ in range(300):  # 30 s of searching on the scripted body
        agent.tick()
    told = [s.pose_uncertainty_m for s in statuses(body.events)]
    assert all(sd is not None for sd in told)
    assert told[-1] > told[len(told) // 2] > told[0]  # it drove on, so it may be further off
    assert told[-1] == pose_uncertainty_m(agent.reckoner.uncertainty, agent.reckoner.distance_m)

    detector.sees, detector.range_m, body.echo_m = True, 1.5, 0.8  # a person close ahead: arrive now
    agent.tick()
    (report,) = [m for kind, m in body.events if kind == "published" and isinstance(m, VictimReport)]
    assert report.location_uncertainty_m is not None
    assert report.location_uncertainty_m > told[-1]  # the reach and the person's extent add to it


def test_an_uncertain_start_is_inherited_and_its_heading_swings_every_metre_driven() -> None:
    cov = PoseCovariance(replace(NO_NOISE, start_position_sd_m=0.25, start_heading_sd_rad=math.radians(5)))
    assert cov.position_sd_m() == pytest.approx(0.25)
    _drive(cov, 40.0, 0.0, (0.5, 0.0))
    assert cov.position_sd_m() == pytest.approx(math.hypot(0.25, 20.0 * math.radians(5)), rel=0.01)


def test_a_robot_set_down_by_hand_states_its_start_spread_before_it_has_driven() -> None:
    """The drive bound caps a heading lost altogether; it must not cap away the start's own spread."""
    placed = PoseCovariance(replace(NO_NOISE, start_position_sd_m=0.25))
    assert pose_uncertainty_m(placed, driven_m=0.0) == pytest.approx(0.25)
    assert pose_uncertainty_m(placed, driven_m=0.05) == pytest.approx(0.25)
    far_off = PoseCovariance(replace(NO_NOISE, start_position_sd_m=3.0))
    assert location_uncertainty_m(far_off, Pose(0.0, 0.0, 0.0), 0.5, driven_m=0.0) >= 3.0


@dataclass
class LongInterview:
    """An arrival handler whose interview takes a minute of the body's clock."""

    body: BlinkingBody | None = None

    def handle(
        self, backend: RobotBackend, encounter: Encounter, publish: Publish, next_seq: NextSeq
    ) -> None:
        assert self.body is not None
        self.body.t += 60.0


def test_the_bias_learnt_after_an_interview_owes_nothing_to_the_minute_stood_before_it() -> None:
    handler = LongInterview()
    body, detector, agent = approaching(handler)
    handler.body = body
    detector.range_m, body.echo_m = 1.5, 0.8
    agent.tick()  # arrives, interviews for a minute, then calibrates standing
    samples = round(CONFIG.calibrate_s / PERIOD_S) + 1
    assert agent.reckoner.uncertainty.p[BIAS, BIAS] == pytest.approx(
        DriftModel().gyro_white_rad_s ** 2 / samples
    )
