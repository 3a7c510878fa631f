"""Shared fixtures: message factories for tests across services."""

from collections.abc import Callable
from typing import Any

import pytest

from artemis_shared.messages import Pose2D, RobotStatus


@pytest.fixture
def status_factory() -> Callable[..., RobotStatus]:
    def make(seq: int, robot_id: str = "r1", incident_id: str = "inc", **overrides: Any) -> RobotStatus:
        fields: dict[str, Any] = {
            "incident_id": incident_id,
            "robot_id": robot_id,
            "seq": seq,
            "pose": Pose2D(x_m=float(seq), y_m=0.0, yaw_rad=0.0),
            "battery_pct": 80.0,
            "mode": "searching",
        }
        return RobotStatus(**(fields | overrides))

    return make
