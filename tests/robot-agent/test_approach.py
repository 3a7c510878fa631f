import math

import pytest

from artemis_robot.control.approach import (
    ApproachConfig,
    ApproachState,
    Observation,
    Phase,
    next_search,
    step,
)
from artemis_robot.control.yaw import forward_speed, p_yaw_rate

CFG = ApproachConfig(yaw_gain=2.0, max_yaw_rate_rad_s=1.0, arrive_range_m=1.0)


def test_p_controller_turns_toward_the_bearing_and_saturates() -> None:
    assert p_yaw_rate(0.2, 2.0, 1.0) == pytest.approx(0.4)
    assert p_yaw_rate(-0.2, 2.0, 1.0) == pytest.approx(-0.4)
    assert p_yaw_rate(3.0, 2.0, 1.0) == 1.0
    assert p_yaw_rate(2 * math.pi + 0.1, 2.0, 1.0) == pytest.approx(0.2)  # wrapped
    with pytest.raises(ValueError, match="gain"):
        p_yaw_rate(0.1, -1.0, 1.0)


def test_forward_speed_is_zero_when_facing_away() -> None:
    assert forward_speed(0.0, 0.5, 0.6) == pytest.approx(0.5)
    assert forward_speed(1.0, 0.5, 0.6) == 0.0


def test_search_hands_driving_to_the_planner_until_someone_is_seen() -> None:
    state, cmd = step(ApproachState(), Observation(t=0, heading_rad=0, range_m=None), CFG)
    assert state.phase is Phase.SEARCH and cmd is None
    state, cmd = step(state, Observation(t=0.1, heading_rad=0, range_m=None, bearing_rad=0.3), CFG)
    assert state.phase is Phase.APPROACH and cmd is not None
    assert cmd.yaw_rate_rad_s == pytest.approx(0.6) and cmd.vx_m_s > 0


def test_the_target_heading_survives_turning_between_sightings() -> None:
    state, _ = step(ApproachState(), Observation(t=0, heading_rad=0, range_m=None, bearing_rad=0.4), CFG)
    # The robot has turned 0.4 rad left and sees nothing this frame: the person is now dead ahead.
    state, cmd = step(state, Observation(t=0.5, heading_rad=0.4, range_m=None), CFG)
    assert cmd is not None and cmd.yaw_rate_rad_s == pytest.approx(0.0, abs=1e-9)


def test_arrives_when_the_range_falls_under_zeta_a_with_the_person_ahead() -> None:
    state, _ = step(ApproachState(), Observation(t=0, heading_rad=0, range_m=3.0, bearing_rad=0.0), CFG)
    state, cmd = step(state, Observation(t=1, heading_rad=0, range_m=1.2, bearing_rad=0.0), CFG)
    assert state.phase is Phase.APPROACH
    state, cmd = step(state, Observation(t=2, heading_rad=0, range_m=0.9, bearing_rad=0.05), CFG)
    assert state.phase is Phase.ARRIVED and cmd is not None and cmd.vx_m_s == 0.0
    assert next_search(state).phase is Phase.SEARCH


def test_a_near_echo_off_to_the_side_is_not_an_arrival() -> None:
    state, _ = step(ApproachState(), Observation(t=0, heading_rad=0, range_m=None, bearing_rad=0.8), CFG)
    state, cmd = step(state, Observation(t=0.1, heading_rad=0, range_m=0.7, bearing_rad=0.8), CFG)
    assert state.phase is Phase.APPROACH and cmd is not None
    assert cmd.vx_m_s == 0.0 and cmd.yaw_rate_rad_s > 0


def test_rubble_between_robot_and_person_makes_it_sidestep() -> None:
    state, _ = step(ApproachState(), Observation(t=0, heading_rad=0, range_m=None, bearing_rad=0.0), CFG)
    obs = Observation(t=0.1, heading_rad=0, range_m=0.6, bearing_rad=0.0, image_range_m=5.0)
    state, cmd = step(state, obs, CFG)
    assert state.phase is Phase.APPROACH and cmd is not None and cmd.vy_m_s > 0


def test_a_person_lost_for_too_long_is_given_up() -> None:
    state, _ = step(ApproachState(), Observation(t=0, heading_rad=0, range_m=None, bearing_rad=0.1), CFG)
    state, cmd = step(state, Observation(t=CFG.lost_after_s + 0.1, heading_rad=0, range_m=None), CFG)
    assert state.phase is Phase.SEARCH and cmd is None


def test_an_approach_that_never_arrives_is_given_up_even_while_the_person_is_seen() -> None:
    seen = Observation(t=0, heading_rad=0, range_m=None, bearing_rad=0.0, image_range_m=3.0)
    state, _ = step(ApproachState(), seen, CFG)
    state, cmd = step(
        state, Observation(t=CFG.give_up_after_s - 1, heading_rad=0, range_m=None, bearing_rad=0.0), CFG
    )
    assert state.phase is Phase.APPROACH and not state.gave_up and cmd is not None
    late = Observation(t=CFG.give_up_after_s + 0.1, heading_rad=0, range_m=None, bearing_rad=0.0)
    state, cmd = step(state, late, CFG)
    assert state.phase is Phase.SEARCH and state.gave_up and cmd is None
    assert not next_search(state).gave_up
