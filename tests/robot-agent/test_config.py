"""Zenoh settings from the environment keep the robot's other defaults."""

import pytest

from artemis_robot.config import RobotSettings


def test_setting_connect_alone_keeps_the_listen_endpoint(monkeypatch: pytest.MonkeyPatch) -> None:
    # The demo and the scenario benchmark set only CONNECT; a robot that then listened nowhere never
    # heard its peers (no shared coverage, no peers' arrivals).
    monkeypatch.setenv("ARTEMIS_ROBOT_ZENOH__CONNECT", '["tcp/127.0.0.1:9999"]')
    zenoh = RobotSettings(robot_id="robot-1").zenoh
    assert zenoh.connect == ["tcp/127.0.0.1:9999"]
    assert zenoh.listen == ["tcp/127.0.0.1:0"]
    assert zenoh.mode == "peer"


def test_listen_can_still_be_switched_off(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("ARTEMIS_ROBOT_ZENOH__LISTEN", "[]")  # docker-compose: clients of a router
    zenoh = RobotSettings(robot_id="robot-1").zenoh
    assert zenoh.listen == []
    assert zenoh.connect == ["tcp/127.0.0.1:7447"]
