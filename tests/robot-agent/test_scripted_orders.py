"""The scripted replay obeys the command post as the search does: held, it stands; called back, it
walks back to its start and stands there; released, it goes on and reports the victim."""

import itertools
import math
import threading

from helpers.processes import wait_until
from helpers.scripted_body import NoZenoh

from artemis_robot.mission.orders import StandingOrders
from artemis_robot.mission.scripted import ScriptedMission
from artemis_shared.messages import RobotMessage, RobotMode, RobotOrder, RobotStatus, VictimReport
from artemis_sim.scene import generate_scene

START = (1.0, 1.0)


def _order(revision: int, *, hold: bool = False, back: bool = False) -> RobotOrder:
    return RobotOrder(incident_id="demo", robot_id="r1", hold=hold, return_to_start=back, revision=revision)


def test_the_replay_stands_when_held_walks_back_when_called_back_and_goes_on_when_released() -> None:
    scene = generate_scene(seed=5, victims=1, width_m=30, height_m=30, rubble=0)
    sent: list[RobotMessage] = []
    orders = StandingOrders(NoZenoh(), "demo", "r1")
    seq = itertools.count(1)
    mission = ScriptedMission(
        scene,
        "demo",
        "r1",
        lambda: next(seq),
        sent.append,
        speed_m_s=1.0,
        time_scale=10.0,
        status_period_s=1.0,
        start=START,
        orders=orders,
    )
    stop = threading.Event()
    runner = threading.Thread(target=mission.run, args=(stop,), daemon=True)

    def last() -> RobotStatus:
        return [m for m in list(sent) if isinstance(m, RobotStatus)][-1]

    def away() -> float:
        return math.dist((last().pose.x_m, last().pose.y_m), START)

    try:
        runner.start()
        wait_until(lambda: any(isinstance(m, RobotStatus) for m in sent) and away() > 2.0, 20, "the walk out")
        orders.apply(_order(1, hold=True))
        wait_until(lambda: last().mode is RobotMode.HELD, 5, "held")
        where = (last().pose.x_m, last().pose.y_m)
        stop.wait(0.5)  # five status periods at this time scale
        assert last().mode is RobotMode.HELD and (last().pose.x_m, last().pose.y_m) == where
        orders.apply(_order(2, hold=False, back=True))
        wait_until(lambda: last().mode is RobotMode.RETURNED, 10, "back at the start")
        assert away() < 0.1
        assert not any(isinstance(m, VictimReport) for m in sent)  # not reached before it went back
        orders.apply(_order(3))
        runner.join(30)
        assert not runner.is_alive() and last().mode is RobotMode.DONE
        assert sum(isinstance(m, VictimReport) for m in sent) == 1
    finally:
        stop.set()
        runner.join(5)
