"""The scripted replay's encounter ids and its last status.

Its encounter ids must be contract Identifiers (at most 64 characters) for any scene victim id
(itself up to 64) and robot id (up to config.ROBOT_ID_MAX_CHARS), the same after a restart and
distinct per victim. Stopped, its last status says it stands, as the search's does
(test_mission_end.py).
"""

import itertools
import math
import threading

import pytest
from helpers.processes import wait_until
from helpers.scripted_body import NoZenoh

from artemis_robot.config import ROBOT_ID_MAX_CHARS
from artemis_robot.mission.orders import StandingOrders
from artemis_robot.mission.scripted import ScriptedMission, encounter_id_for_victim
from artemis_shared.messages import (
    PersonDetection,
    RobotMessage,
    RobotMode,
    RobotOrder,
    RobotStatus,
    VictimReport,
    VitalsReading,
)
from artemis_sim.scene import PatientRecord, Scene, generate_scene

START = (1.0, 1.0)
LONGEST_ROBOT = "r" * ROBOT_ID_MAX_CHARS


def _mission(
    scene: Scene,
    sent: list[RobotMessage],
    robot_id: str = "r1",
    *,
    time_scale: float = 10.0,
    orders: StandingOrders | None = None,
) -> ScriptedMission:
    seq = itertools.count(1)
    return ScriptedMission(
        scene,
        "demo",
        robot_id,
        lambda: next(seq),
        sent.append,
        speed_m_s=1.0,
        time_scale=time_scale,
        status_period_s=1.0,
        start=START,
        orders=orders,
    )


def _statuses(sent: list[RobotMessage]) -> list[RobotStatus]:
    return [m for m in list(sent) if isinstance(m, RobotStatus)]


def _encounters(sent: list[RobotMessage]) -> list[str]:
    return [m.encounter_id for m in sent if isinstance(m, VictimReport)]


def test_an_encounter_id_is_robot_dash_victim_while_that_fits() -> None:
    assert encounter_id_for_victim("r1", "v1") == "r1-v1"
    victim = "v" * (64 - len(LONGEST_ROBOT) - 1)
    assert encounter_id_for_victim(LONGEST_ROBOT, victim) == f"{LONGEST_ROBOT}-{victim}"


def test_the_replay_reports_victims_with_the_longest_ids_under_the_longest_robot_id() -> None:
    scene = generate_scene(seed=7, victims=3, width_m=30, height_m=30, rubble=0)
    # 64 characters each, the first two alike but for their last character
    ids = ["a" * 63 + "1", "a" * 63 + "2", "B" + "x" * 63]
    record = PatientRecord(source="synthetic", acuity=3, heart_rate_bpm=90.0)
    scene = scene.model_copy(
        update={
            "victims": [
                v.model_copy(update={"victim_id": i, "record": record})
                for v, i in zip(scene.victims, ids, strict=True)
            ]
        }
    )
    runs: list[list[RobotMessage]] = [[], []]
    for sent in runs:  # a restart replays the scene again
        _mission(scene, sent, LONGEST_ROBOT, time_scale=1000.0).run(threading.Event())
        assert _statuses(sent)[-1].mode is RobotMode.DONE
        encounters = _encounters(sent)
        assert len(encounters) == 3 and len(set(encounters)) == 3  # one per victim, all distinct
        assert all(len(e) <= 64 and e.startswith(f"{LONGEST_ROBOT}-") for e in encounters)
        linked = {m.encounter_id for m in sent if isinstance(m, PersonDetection | VitalsReading)}
        assert linked == set(encounters)
    assert _encounters(runs[0]) == _encounters(runs[1])  # the same ids after a restart
    assert {encounter_id_for_victim(LONGEST_ROBOT, i) for i in ids} == set(_encounters(runs[0]))


# stopped on the way to its last victim (it said "done"), and to its first of several (it said nothing)
@pytest.mark.parametrize("victims", [1, 3])
def test_a_replay_stopped_on_its_way_ends_saying_it_stands_idle_and_why(victims: int) -> None:
    scene = generate_scene(seed=5, victims=victims, width_m=30, height_m=30, rubble=0)
    sent: list[RobotMessage] = []
    mission = _mission(scene, sent)
    stop = threading.Event()
    runner = threading.Thread(target=mission.run, args=(stop,), daemon=True)
    try:
        runner.start()
        wait_until(
            lambda: any(math.dist((s.pose.x_m, s.pose.y_m), START) > 2.0 for s in _statuses(sent)),
            20,
            "the walk out",
        )
        stop.set()
        runner.join(5)
        assert not runner.is_alive()
        last = _statuses(sent)[-1]
        assert last.mode is RobotMode.IDLE
        assert (
            last.last_error == f"mission stopped with 0 of {victims} victims reported: standing where it is"
        )
        assert not _encounters(sent)
    finally:
        stop.set()
        runner.join(5)


def test_a_replay_stopped_back_at_its_start_ends_saying_returned() -> None:
    scene = generate_scene(seed=5, victims=1, width_m=30, height_m=30, rubble=0)
    sent: list[RobotMessage] = []
    orders = StandingOrders(NoZenoh(), "demo", "r1")
    mission = _mission(scene, sent, orders=orders)
    stop = threading.Event()
    runner = threading.Thread(target=mission.run, args=(stop,), daemon=True)
    try:
        runner.start()
        wait_until(lambda: _statuses(sent), 20, "a first status")
        orders.apply(
            RobotOrder(incident_id="demo", robot_id="r1", hold=False, return_to_start=True, revision=1)
        )
        wait_until(lambda: _statuses(sent)[-1].mode is RobotMode.RETURNED, 10, "back at the start")
        stop.set()
        runner.join(5)
        assert not runner.is_alive()
        last = _statuses(sent)[-1]
        assert last.mode is RobotMode.RETURNED and last.last_error is None
    finally:
        stop.set()
        runner.join(5)
