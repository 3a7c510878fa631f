import math
import random

import pytest

from artemis_robot.backend.base import VelocityCommand
from artemis_robot.localisation.dead_reckoning import DeadReckoner, Pose, gyro_bias
from artemis_robot.localisation.victim import victim_position


def test_straight_walk_integrates_the_commanded_speed() -> None:
    dr = DeadReckoner(Pose(1.0, 2.0, 0.0))
    cmd = VelocityCommand(0.5, 0.0, 0.0)
    for k in range(101):
        dr.update(k * 0.1, 0.0, cmd)
    assert dr.pose.x_m == pytest.approx(6.0) and dr.pose.y_m == pytest.approx(2.0)
    assert dr.distance_m == pytest.approx(5.0)


def test_a_circle_closes_when_the_gyro_bias_is_calibrated() -> None:
    rng = random.Random(1)
    bias = 0.01
    still = [bias + rng.gauss(0, 0.002) for _ in range(200)]
    dr = DeadReckoner(Pose(0.0, 0.0, 0.0), gyro_bias_rad_s=gyro_bias(still))
    rate, speed, dt = 0.5, 0.5, 0.01
    cmd = VelocityCommand(speed, 0.0, rate)
    steps = round(2 * math.pi / rate / dt)
    for k in range(steps + 1):
        dr.update(k * dt, rate + bias + rng.gauss(0, 0.002), cmd)
    assert math.hypot(dr.pose.x_m, dr.pose.y_m) < 0.1  # back at the start after one full circle


def test_an_uncalibrated_bias_bends_the_track() -> None:
    dr = DeadReckoner(Pose(0.0, 0.0, 0.0))
    for k in range(201):
        dr.update(k * 0.1, 0.02, VelocityCommand(0.5, 0.0, 0.0))
    assert abs(dr.pose.y_m) > 0.5


def test_sideways_command_moves_left_in_the_body_frame() -> None:
    dr = DeadReckoner(Pose(0.0, 0.0, math.pi / 2))
    dr.update(0.0, 0.0, VelocityCommand(0.0, 1.0, 0.0))
    dr.update(1.0, 0.0, VelocityCommand(0.0, 0.0, 0.0))
    assert dr.pose.x_m == pytest.approx(-1.0) and dr.pose.y_m == pytest.approx(0.0, abs=1e-9)


def test_leg_odometry_wins_over_the_command_so_pushing_against_rubble_does_not_move_the_estimate() -> None:
    dr = DeadReckoner(Pose(0.0, 0.0, 0.0))
    walking = VelocityCommand(0.5, 0.0, 0.0)
    for k in range(11):  # 1 s walking freely, the legs agree with the command
        dr.update(k * 0.1, 0.0, walking, (0.5, 0.0))
    for k in range(11, 51):  # 4 s pressed against a wall: still commanded forward, the legs say 0
        dr.update(k * 0.1, 0.0, walking, (0.0, 0.0))
    assert dr.pose.x_m == pytest.approx(0.525, abs=0.01)  # 0.5 m, plus half a step of slowing down
    assert dr.distance_m == pytest.approx(dr.pose.x_m)


def test_holding_skips_the_time_the_body_stood_still() -> None:
    dr = DeadReckoner(Pose(0.0, 0.0, 0.0))
    dr.update(0.0, 0.0, VelocityCommand(0.5, 0.0, 0.0), (0.5, 0.0))
    dr.hold(60.0)  # a minute beside a victim: the last walking reading must not be integrated
    dr.update(60.1, 0.3, VelocityCommand(0.0, 0.0, 0.0), (0.0, 0.0))
    assert abs(dr.pose.x_m) < 1e-9 and dr.pose.yaw_rad == pytest.approx(0.03)


def test_gyro_bias_needs_samples() -> None:
    with pytest.raises(ValueError, match="still_yaw_rates"):
        gyro_bias([])


def test_victim_lies_beyond_the_range_reading_straight_ahead() -> None:
    x, y = victim_position(Pose(2.0, 3.0, math.pi / 2), 0.8)
    assert x == pytest.approx(2.0) and y == pytest.approx(3.0 + 0.33 + 0.8 + 0.05)
