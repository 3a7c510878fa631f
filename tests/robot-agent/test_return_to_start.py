"""A robot goes back to where it started: ordered back, its battery low, or its search done.

The pure parts (``navigation/homing.py``) first, then the mission on the scripted body of
helpers/scripted_body.py, here one whose gyro feels the turns it is commanded.
"""

import math
import threading
from dataclasses import replace
from typing import Any

from helpers.scripted_body import CONFIG, PERIOD_S, BlinkingBody, NoZenoh, PersonAhead, mission, statuses

from artemis_robot.control.approach import STOP, Phase
from artemis_robot.localisation.dead_reckoning import Pose
from artemis_robot.mission.agent import SearchMission
from artemis_robot.mission.orders import StandingOrders
from artemis_robot.navigation.follow import PathFollower
from artemis_robot.navigation.homing import ReturnConfig, ReturnReason, WayBack, return_reason
from artemis_robot.search.coverage import CoverageMap
from artemis_robot.search.driver import DriverConfig
from artemis_shared.messages import RobotMode, RobotOrder

HOME = (1.0, 1.0)


def test_the_order_comes_first_then_the_battery_then_the_end_of_the_search() -> None:
    cfg = ReturnConfig()
    assert return_reason(True, True, True, cfg) is ReturnReason.ORDERED
    assert return_reason(False, True, True, cfg) is ReturnReason.BATTERY
    assert return_reason(False, False, True, cfg) is ReturnReason.SEARCH_DONE
    assert return_reason(False, False, True, ReturnConfig(when_done=False)) is None
    assert return_reason(False, False, False, cfg) is None


def _walled_in_home(coverage: CoverageMap) -> None:
    """Rubble marks all round the start, as drifting echoes leave them."""
    row, col = coverage.cell_of(*HOME) or (0, 0)
    coverage.blocked[max(row - 3, 0) : row + 4, max(col - 3, 0) : col + 4] = True
    coverage.blocked[row, col] = False


def test_the_way_back_forgets_phantom_rubble_and_with_no_resets_left_stands_and_says_so() -> None:
    here = Pose(6.0, 6.0, 0.0)
    coverage = CoverageMap(10.0, 10.0)
    _walled_in_home(coverage)
    trip = WayBack(HOME, PathFollower(), ReturnConfig(rubble_resets=1))
    assert trip.command(0.0, here, None, coverage) != STOP and not trip.lost
    assert not coverage.blocked.any()  # forgotten: the marks were only echoes placed by reckoning

    _walled_in_home(coverage)
    stuck = WayBack(HOME, PathFollower(), ReturnConfig(rubble_resets=0))
    assert stuck.command(0.0, here, None, coverage) == STOP and stuck.lost and not stuck.arrived


def _mission(
    body: BlinkingBody, detector: PersonAhead, orders: StandingOrders | None, **config: Any
) -> SearchMission:
    """helpers.scripted_body's mission (from HOME), its config changed by ``config``."""
    return mission(body, detector, body.events, orders=orders, config=replace(CONFIG, **config))


def _walked_out(
    orders: StandingOrders | None = None, battery: float | None = None
) -> tuple[BlinkingBody, SearchMission]:
    """A mission that has walked 2 m out toward a person it sees (heading 0, from HOME)."""
    body, detector = BlinkingBody(turns=True, battery=battery), PersonAhead()
    agent = _mission(body, detector, orders)
    agent.calibrate()
    detector.sees = True
    while agent.reckoner.pose.x_m < HOME[0] + 2.0:
        agent.tick()
    assert agent.state.phase is Phase.APPROACH
    return body, agent


def _order(revision: int, *, back: bool) -> RobotOrder:
    return RobotOrder(incident_id="demo", robot_id="r1", hold=False, return_to_start=back, revision=revision)


def _tick_until_home(agent: SearchMission, seconds: float = 60.0) -> None:
    for _ in range(int(seconds / PERIOD_S)):
        agent.tick()
        if math.dist((agent.reckoner.pose.x_m, agent.reckoner.pose.y_m), HOME) < 0.5 and agent._cmd == STOP:
            return


def test_ordered_back_mid_approach_it_drops_the_person_walks_back_and_stands_there() -> None:
    orders = StandingOrders(NoZenoh(), "demo", "r1")
    body, agent = _walked_out(orders)
    orders.apply(_order(1, back=True))
    del body.events[:]
    _tick_until_home(agent)
    pose = agent.reckoner.pose
    assert math.dist((pose.x_m, pose.y_m), HOME) <= PathFollower().config.reached_m
    assert agent.state.phase is Phase.SEARCH  # the approach was dropped for the order
    modes = [s.mode for s in statuses(body.events)]
    assert modes[0] is RobotMode.RETURNING and modes[-1] is RobotMode.RETURNED
    del body.events[:]
    for _ in range(20):
        agent.tick()
    assert all(c == STOP for kind, c in body.events if kind == "cmd")  # it stays, standing by
    assert {s.mode for s in statuses(body.events)} == {RobotMode.RETURNED}

    orders.apply(_order(2, back=False))  # "search again"
    agent.tick()
    assert statuses(body.events)[-1].mode is RobotMode.SEARCHING


def test_a_low_battery_sends_it_back_on_its_own_and_a_search_order_does_not_keep_it_out() -> None:
    orders = StandingOrders(NoZenoh(), "demo", "r1")
    body, agent = _walked_out(orders, battery=60.0)
    body.battery = 15.0
    orders.apply(_order(1, back=False))
    del body.events[:]
    for _ in range(int(CONFIG.report_period_s / PERIOD_S) + 2):  # the charge is read with each status
        agent.tick()
    assert RobotMode.RETURNING in {s.mode for s in statuses(body.events)}
    body.battery = 25.0  # a reading that wanders up again does not send it back out
    _tick_until_home(agent)
    for _ in range(20):
        agent.tick()
    assert statuses(body.events)[-1].mode is RobotMode.RETURNED


def test_a_search_that_is_done_ends_back_at_the_start() -> None:
    body = BlinkingBody(turns=True)
    agent = _mission(body, PersonAhead(), None, max_duration_s=600.0)
    agent.coverage = CoverageMap(5.0, 5.0)  # small: covered in a minute or two of mission time
    agent.run(threading.Event())
    assert agent.done and agent.t < 600.0
    modes = [s.mode for s in statuses(body.events)]
    assert RobotMode.RETURNING in modes and modes[-1] is RobotMode.DONE
    pose = agent.reckoner.pose
    assert math.dist((pose.x_m, pose.y_m), HOME) <= PathFollower().config.reached_m
    assert statuses(body.events)[-1].last_error is None  # covered: nothing to explain


def test_a_search_cut_off_by_rubble_says_so_rather_than_done_alone_and_comes_back() -> None:
    body = BlinkingBody(turns=True)
    agent = _mission(body, PersonAhead(), None, max_duration_s=600.0, driver=DriverConfig(rubble_resets=0))
    agent.coverage = CoverageMap(8.0, 8.0)
    agent.coverage.blocked[:, 8:10] = True  # rubble from wall to wall at x = 4-5 m: the east cut off
    agent.run(threading.Event())
    last = statuses(body.events)[-1]
    assert agent.done and last.mode is RobotMode.DONE
    assert (
        last.last_error is not None
        and "cut off" in last.last_error
        and "% of the site seen" in last.last_error
    )
    pose = agent.reckoner.pose
    assert math.dist((pose.x_m, pose.y_m), HOME) <= PathFollower().config.reached_m


def test_time_held_does_not_count_toward_the_missions_maximum_duration() -> None:
    orders = StandingOrders(NoZenoh(), "demo", "r1")
    orders.apply(RobotOrder(incident_id="demo", robot_id="r1", hold=True, revision=1))

    class ReleasedAfter20s(BlinkingBody):
        def camera(self):  # type: ignore[no-untyped-def]
            if self.t > 20.0 and orders.held:
                orders.apply(RobotOrder(incident_id="demo", robot_id="r1", hold=False, revision=2))
            return super().camera()

    body = ReleasedAfter20s()
    agent = _mission(body, PersonAhead(), orders, max_duration_s=10.0)
    agent.run(threading.Event())
    assert not agent.done and agent.t > 28.0  # ~20 s held, then 10 s of search
