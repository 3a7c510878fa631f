"""The command post holds and releases a robot, or calls it back to its start, through the hub:
stored, audited, sent on Zenoh at once and again after each status of that robot. Real hub app,
real Zenoh on 127.0.0.1."""

import itertools
import threading
from collections.abc import Iterator
from typing import Any

import pytest
from fastapi.testclient import TestClient
from helpers.hub import EMS, POSE, RESPONDER, TOKENS, bearer
from helpers.processes import free_port, wait_until

from artemis_hub.config import HubSettings
from artemis_hub.main import create_app
from artemis_shared.keys import encode_message, hub_order_key, key_for
from artemis_shared.messages import RobotMode, RobotOrder, RobotStatus
from artemis_shared.zenoh_session import ZenohSettings, close_session, open_session


class Robot:
    """Robot r1's side of the link: sends statuses, keeps every order it hears."""

    def __init__(self, endpoint: str) -> None:
        self.session = open_session(ZenohSettings(connect=[endpoint]))
        self.orders: list[RobotOrder] = []
        self._lock = threading.Lock()
        self._seq = itertools.count(1)
        self._sub = self.session.declare_subscriber(hub_order_key("inc", "r1"), self._heard)

    def _heard(self, sample: Any) -> None:
        with self._lock:
            self.orders.append(RobotOrder.model_validate_json(sample.payload.to_bytes()))

    def heard(self) -> list[RobotOrder]:
        with self._lock:
            return list(self.orders)

    def forget(self) -> None:
        with self._lock:
            self.orders.clear()

    def status(self) -> None:
        message = RobotStatus(
            incident_id="inc",
            robot_id="r1",
            seq=next(self._seq),
            pose=POSE,
            battery_pct=80,
            mode=RobotMode.SEARCHING,
        )
        self.session.put(key_for(message), encode_message(message))

    def close(self) -> None:
        self._sub.undeclare()
        close_session(self.session)


@pytest.fixture
def site(database_url: str) -> Iterator[tuple[TestClient, Robot]]:
    endpoint = f"tcp/127.0.0.1:{free_port()}"
    settings = HubSettings(
        database_url=database_url,
        tokens=TOKENS,
        incident_id="inc",
        triage_url=f"http://127.0.0.1:{free_port()}",
        zenoh=ZenohSettings(listen=[endpoint]),
    )
    with TestClient(create_app(settings)) as client:
        robot = Robot(endpoint)
        try:

            def known() -> bool:
                robot.status()
                return client.get("/api/v1/robots/r1", headers=bearer(RESPONDER)).status_code == 200

            wait_until(known, 10, "the hub to hear robot r1")
            yield client, robot
        finally:
            robot.close()


def test_a_hold_is_stored_sent_and_released(site: tuple[TestClient, Robot]) -> None:
    client, robot = site
    held = client.post(
        "/api/v1/robots/r1/hold", json={"reason": "medics at the east wall"}, headers=bearer(RESPONDER)
    )
    assert held.status_code == 200
    assert (held.json()["hold"], held.json()["order_by"], held.json()["order_reason"]) == (
        True,
        "medic-1",
        "medics at the east wall",
    )
    wait_until(lambda: any(o.hold for o in robot.heard()), 10, "the robot to hear the hold")
    (first, *_) = [o for o in robot.heard() if o.hold]
    assert (first.revision, first.ordered_by) == (1, "medic-1")
    released = client.post("/api/v1/robots/r1/release", headers=bearer(RESPONDER)).json()
    assert released["hold"] is False
    wait_until(lambda: robot.heard()[-1].revision == 2, 10, "the robot to hear the release")
    assert robot.heard()[-1].hold is False


def test_the_order_is_sent_again_after_each_status(site: tuple[TestClient, Robot]) -> None:
    client, robot = site
    client.post("/api/v1/robots/r1/hold", headers=bearer(RESPONDER))
    wait_until(lambda: bool(robot.heard()), 10, "the robot to hear the hold")
    robot.forget()  # as if the radio had lost it

    def resent() -> bool:
        robot.status()
        return any(o.hold and o.revision == 1 for o in robot.heard())

    wait_until(resent, 10, "the hold sent again after a status")


def test_only_responders_order_and_bad_orders_name_the_problem(site: tuple[TestClient, Robot]) -> None:
    client, _robot = site
    assert client.post("/api/v1/robots/r1/hold", headers=bearer(EMS)).status_code == 403
    assert client.post("/api/v1/robots/nobody/hold", headers=bearer(RESPONDER)).status_code == 404
    long = client.post("/api/v1/robots/r1/hold", json={"reason": "x" * 201}, headers=bearer(RESPONDER))
    assert long.status_code == 422 and "reason" in long.text
    assert client.get("/api/v1/robots/r1", headers=bearer(RESPONDER)).json()["hold"] is False


def test_the_whole_fleet_is_held_and_released_at_once(site: tuple[TestClient, Robot]) -> None:
    client, robot = site
    held = client.post("/api/v1/robots/hold", json={"reason": "gas smell"}, headers=bearer(RESPONDER))
    assert held.status_code == 200
    assert [(r["robot_id"], r["hold"], r["order_reason"]) for r in held.json()] == [("r1", True, "gas smell")]
    wait_until(lambda: any(o.hold for o in robot.heard()), 10, "the robot to hear the fleet hold")
    released = client.post("/api/v1/robots/release", headers=bearer(RESPONDER)).json()
    assert [r["hold"] for r in released] == [False]
    assert client.post("/api/v1/robots/hold", headers=bearer(EMS)).status_code == 403


def _order(client: TestClient, path: str) -> dict[str, Any]:
    answer = client.post(f"/api/v1/robots/{path}", headers=bearer(RESPONDER))
    assert answer.status_code == 200, answer.text
    body: dict[str, Any] = answer.json()
    return body


def test_a_robot_called_back_hears_it_and_a_hold_on_the_way_leaves_it_called_back(
    site: tuple[TestClient, Robot],
) -> None:
    client, robot = site
    back = client.post("/api/v1/robots/r1/return", json={"reason": "battery swap"}, headers=bearer(RESPONDER))
    assert (back.json()["return_to_start"], back.json()["hold"], back.json()["order_reason"]) == (
        True,
        False,
        "battery swap",
    )
    wait_until(lambda: any(o.return_to_start for o in robot.heard()), 10, "the robot to hear the call back")
    held = _order(client, "r1/hold")  # a hazard on its way: it stands, still called back
    assert (held["hold"], held["return_to_start"]) == (True, True)
    released = _order(client, "r1/release")
    assert (released["hold"], released["return_to_start"]) == (False, True)
    searching = _order(client, "r1/search")
    assert (searching["hold"], searching["return_to_start"]) == (False, False)
    wait_until(lambda: robot.heard()[-1].revision == 4, 10, "the robot to hear it may search again")
    assert not robot.heard()[-1].return_to_start and not robot.heard()[-1].hold


def test_a_call_back_ends_a_hold_and_the_fleet_is_called_back_at_once(site: tuple[TestClient, Robot]) -> None:
    client, robot = site
    _order(client, "r1/hold")
    back = _order(client, "r1/return")
    assert (back["hold"], back["return_to_start"]) == (False, True)  # called back means moving
    _order(client, "r1/search")
    fleet = client.post("/api/v1/robots/return", json={"reason": "search over"}, headers=bearer(RESPONDER))
    assert [(r["robot_id"], r["return_to_start"], r["order_reason"]) for r in fleet.json()] == [
        ("r1", True, "search over")
    ]
    wait_until(
        lambda: robot.heard() and robot.heard()[-1].revision == 4, 10, "the robot to hear the fleet call"
    )
    assert robot.heard()[-1].return_to_start
    assert client.post("/api/v1/robots/return", headers=bearer(EMS)).status_code == 403
    assert client.post("/api/v1/robots/nobody/return", headers=bearer(RESPONDER)).status_code == 404
    assert client.post("/api/v1/robots/nobody/search", headers=bearer(RESPONDER)).status_code == 404
