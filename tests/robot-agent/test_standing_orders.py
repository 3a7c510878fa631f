"""The command post holds a robot: it stands where it is, says "held", and goes on when released.

The mission runs on the scripted body of helpers/scripted_body.py; the order arrives over real
Zenoh on 127.0.0.1 as the hub sends it.
"""

import math
from typing import Any

import pytest
from helpers.processes import free_port, wait_until
from helpers.scripted_body import (
    CONFIG,
    PERIOD_S,
    BlinkingBody,
    NoZenoh,
    PersonAhead,
    approaching,
    mission,
    statuses,
)

from artemis_robot.control.approach import STOP, Phase
from artemis_robot.mission.orders import StandingOrders
from artemis_shared.keys import hub_order_key
from artemis_shared.messages import RobotMode, RobotOrder
from artemis_shared.zenoh_session import ZenohSettings, close_session, open_session


def order(revision: int, hold: bool, robot_id: str = "r1") -> RobotOrder:
    return RobotOrder(incident_id="demo", robot_id=robot_id, hold=hold, revision=revision, ordered_by="ic")


def test_the_newest_order_for_this_robot_wins_and_a_late_older_one_changes_nothing() -> None:
    orders = StandingOrders(NoZenoh(), "demo", "r1")
    assert not orders.held
    assert orders.apply(order(2, True)) and orders.held
    assert not orders.apply(order(1, False)) and orders.held  # sent before the hold, arrived after
    assert not orders.apply(order(3, False, robot_id="r2")) and orders.held  # another robot's
    assert orders.apply(order(3, False)) and not orders.held


def test_a_held_robot_stands_still_reports_held_and_goes_on_when_released() -> None:
    orders = StandingOrders(NoZenoh(), "demo", "r1")
    body, _detector, agent = approaching(orders=orders)
    orders.apply(order(1, True, robot_id="r1"))
    del body.events[:]
    for _ in range(int(CONFIG.report_period_s / PERIOD_S) + 2):
        agent.tick()
    commands = [c for kind, c in body.events if kind == "cmd"]
    assert commands and all(c == STOP for c in commands)
    assert statuses(body.events)[0].mode is RobotMode.HELD  # said at once, not a period later
    assert all(s.mode is RobotMode.HELD for s in statuses(body.events))
    assert agent.state.phase is Phase.APPROACH  # the approach waits, it is not dropped
    orders.apply(order(2, False))
    del body.events[:]
    agent.tick()
    assert statuses(body.events)[0].mode is RobotMode.APPROACHING
    assert body._cmd.vx_m_s > 0  # walking on to the person it saw


def test_an_order_sent_on_zenoh_reaches_the_robot_and_a_malformed_one_is_ignored() -> None:
    endpoint = f"tcp/127.0.0.1:{free_port()}"
    hub = open_session(ZenohSettings(listen=[endpoint]))
    robot = open_session(ZenohSettings(connect=[endpoint]))
    orders = StandingOrders(robot, "demo", "r1")
    try:
        key = hub_order_key("demo", "r1")
        hub.put(key, b'{"hold": "yes"}')

        def held() -> bool:
            hub.put(key, order(1, True).model_dump_json())  # as the hub re-sends it after each status
            return orders.held

        wait_until(held, 10, "the robot to hear the hold")
    finally:
        orders.close()
        close_session(robot)
        close_session(hub)


def _hold_for(agent: Any, orders: StandingOrders, seconds: float, revision: int) -> None:
    orders.apply(order(revision, True))
    for _ in range(int(seconds / PERIOD_S) + 1):
        agent.tick()
    orders.apply(order(revision + 1, False))


def test_a_long_hold_mid_approach_does_not_make_the_robot_give_up_the_person() -> None:
    orders = StandingOrders(NoZenoh(), "demo", "r1")
    body, _detector, agent = approaching(orders=orders)
    _hold_for(agent, orders, CONFIG.approach.give_up_after_s + 10, revision=1)
    agent.tick()
    assert agent.state.phase is Phase.APPROACH and not agent.state.gave_up
    assert body._cmd.vx_m_s > 0


def test_a_long_hold_while_driving_to_a_goal_does_not_mark_the_goal_unreachable() -> None:
    orders = StandingOrders(NoZenoh(), "demo", "r1")
    _body, detector, agent = approaching(orders=orders)
    detector.sees = False
    for _ in range(int(CONFIG.approach.lost_after_s / PERIOD_S) + 5):  # the person lost: search again
        agent.tick()
    assert agent.state.phase is Phase.SEARCH and agent._driver.goal is not None
    goal, blocked = agent._driver.goal, int(agent.coverage.blocked.sum())
    _hold_for(agent, orders, CONFIG.driver.goal_timeout_s + 10, revision=1)
    agent.tick()
    assert agent._driver.goal == goal and int(agent.coverage.blocked.sum()) == blocked


def _walking_on(agent: Any, body: BlinkingBody, far_m: float) -> None:
    """Tick until the robot has walked ``far_m`` from its start and is walking on."""
    for _ in range(600):
        agent.tick()
        moved = math.dist((agent.reckoner.pose.x_m, agent.reckoner.pose.y_m), (1.0, 1.0))
        if moved > far_m and body._cmd.vx_m_s > 0.2:
            return
    raise AssertionError("the robot never walked on")


@pytest.mark.parametrize("back", [False, True], ids=["searching", "going-back"])
def test_a_hold_while_walking_is_not_taken_for_being_stuck_once_released(back: bool) -> None:
    """Standing on the order is not pushing against rubble: no rubble is mapped ahead, no backing off."""
    orders = StandingOrders(NoZenoh(), "demo", "r1")
    body = BlinkingBody(turns=True)
    agent = mission(body, PersonAhead(), body.events, orders=orders)
    agent.calibrate()
    _walking_on(agent, body, 1.0)
    if back:
        orders.apply(
            RobotOrder(incident_id="demo", robot_id="r1", hold=False, return_to_start=True, revision=1)
        )
        _walking_on(agent, body, 0.0)
    blocked = int(agent.coverage.blocked.sum())
    _hold_for(agent, orders, CONFIG.follow.stuck_s + 2, revision=2)
    del body.events[:]
    for _ in range(5):
        agent.tick()
    assert all(c.vx_m_s >= 0 for kind, c in body.events if kind == "cmd")
    assert int(agent.coverage.blocked.sum()) == blocked
