"""Shared fixtures: message factories, and real processes on 127.0.0.1 that are always stopped."""

from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest
from helpers.processes import Processes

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


@pytest.fixture
def processes(tmp_path: Path, request: pytest.FixtureRequest) -> Iterator[Processes]:
    procs = Processes(tmp_path)
    yield procs
    procs.stop_all()
    report = getattr(request.node, "rep_call", None)
    if report is not None and report.failed:
        print(procs.logs())


@pytest.hookimpl(wrapper=True)
def pytest_runtest_makereport(item: pytest.Item, call: pytest.CallInfo[None]) -> Iterator[None]:
    report = yield
    setattr(item, f"rep_{report.when}", report)
    return report
