import math

import pytest

from artemis_robot.mission.route import leg, nearest_neighbour_order, standoff


def test_nearest_neighbour_order_is_greedy_from_the_start() -> None:
    targets = [(10.0, 0.0), (1.0, 0.0), (5.0, 0.0), (1.0, 8.0)]
    assert nearest_neighbour_order((0.0, 0.0), targets) == [1, 2, 0, 3]


def test_standoff_stops_short_of_the_target() -> None:
    assert standoff((0.0, 0.0), (10.0, 0.0), 1.0) == pytest.approx((9.0, 0.0))
    assert standoff((0.0, 0.0), (0.5, 0.0), 1.0) == (0.0, 0.0)


def test_leg_moves_at_the_given_speed_and_ends_on_target() -> None:
    poses = list(leg((0.0, 0.0), (3.0, 4.0), speed_m_s=1.0, dt_s=0.5))
    assert len(poses) == 10
    assert poses[-1][:2] == pytest.approx((3.0, 4.0))
    assert math.dist(poses[0][:2], (0.0, 0.0)) == pytest.approx(0.5)
    assert poses[0][2] == pytest.approx(math.atan2(4, 3))
