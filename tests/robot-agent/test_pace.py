import math

import pytest

from artemis_robot.backend.base import VelocityCommand
from artemis_robot.control.pace import FrameRate, PaceConfig, paced

FOV = 1.27  # the simulated camera's horizontal field of view, rad
CFG = PaceConfig(turn_per_scan_fov=0.25, travel_per_scan_m=0.5)
CRUISE = VelocityCommand(0.6, 0.0, 0.8)


def test_at_the_cameras_full_rate_the_search_is_not_slowed() -> None:
    scan_s = 4 / 15  # four regions, 15 frames/s
    assert paced(CRUISE, scan_s, FOV, CFG) == CRUISE
    assert paced(CRUISE, None, FOV, CFG) == CRUISE  # no gap measured yet


def test_a_slow_camera_loop_scales_speed_and_turn_together() -> None:
    scan_s = 4 / 3.0  # 3 frames/s
    slowed = paced(CRUISE, scan_s, FOV, CFG)
    turn_per_scan = abs(slowed.yaw_rate_rad_s) * scan_s
    travel_per_scan = slowed.vx_m_s * scan_s
    assert turn_per_scan == pytest.approx(0.25 * FOV)  # the binding limit here
    assert travel_per_scan < 0.5 + 1e-9
    # The same path, driven slower: the turn radius is unchanged.
    assert slowed.vx_m_s / slowed.yaw_rate_rad_s == pytest.approx(CRUISE.vx_m_s / CRUISE.yaw_rate_rad_s)


def test_walking_straight_is_limited_by_the_travel_per_scan() -> None:
    slowed = paced(VelocityCommand(0.6, 0.0, 0.0), 2.0, FOV, CFG)
    assert slowed.vx_m_s == pytest.approx(0.25) and slowed.yaw_rate_rad_s == 0.0


def test_backing_away_from_rubble_and_standing_are_never_slowed() -> None:
    back = VelocityCommand(-0.25, 0.0, 0.0)
    assert paced(back, 10.0, FOV, CFG) == back
    stop = VelocityCommand(0.0, 0.0, 0.0)
    assert paced(stop, 10.0, FOV, CFG) == stop


def test_the_frame_rate_is_a_running_mean_of_gaps_that_skips_pauses() -> None:
    rate = FrameRate(smoothing=0.5)
    rate.frame(0.0)
    assert rate.gap_s is None
    rate.frame(0.1)
    assert rate.gap_s == pytest.approx(0.1)
    rate.frame(0.4)
    assert rate.gap_s == pytest.approx(0.2)  # halfway to the new 0.3 s gap
    rate.pause()  # an interview of half a minute is not a slow camera
    rate.frame(30.0)
    assert rate.gap_s == pytest.approx(0.2)
    rate.frame(30.2)
    assert rate.gap_s == pytest.approx(0.2)
    with pytest.raises(ValueError, match="smoothing"):
        FrameRate(0.0)


def test_the_limits_hold_for_any_rate() -> None:
    for fps in (0.5, 1.0, 2.0, 5.0, 8.0, 15.0, 30.0):
        scan_s = 4 / fps
        for cmd in (CRUISE, VelocityCommand(0.3, 0.1, -1.0), VelocityCommand(0.0, 0.0, 0.5)):
            slowed = paced(cmd, scan_s, FOV, CFG)
            assert abs(slowed.yaw_rate_rad_s) * scan_s <= 0.25 * FOV + 1e-9
            assert math.hypot(slowed.vx_m_s, slowed.vy_m_s) * scan_s <= 0.5 + 1e-9
