"""A robot whose battery runs low walks back to its start on its own, through the real chain: the
MuJoCo world's simulated pack (here one that lasts a minute), the robot process and its status at
the hub, with no order from anyone."""

import math
from pathlib import Path
from typing import Any

import pytest
from helpers.hub import RESPONDER
from helpers.processes import Processes, get_json, wait_until
from helpers.site import start_site

from artemis_sim.scene import generate_scene

pytestmark = [pytest.mark.e2e, pytest.mark.timeout(300)]
START = (2.0, 2.0)


def test_a_robot_low_on_battery_walks_back_to_its_start_unordered(
    processes: Processes, tmp_path: Path
) -> None:
    generate_scene(seed=3, victims=1, width_m=12, height_m=12, rubble=0).save(tmp_path / "scene.json")
    hub, _ = start_site(
        processes,
        tmp_path,
        tmp_path / "scene.json",
        {"r1": (*START, 0.785)},
        with_triage=False,
        world_args=("--battery-minutes", "1.0"),  # 20% left after 48 s of world time
    )
    robot_url = f"http://127.0.0.1:{hub}/api/v1/robots/r1"
    seen: list[dict[str, Any]] = []

    def back_at_start() -> Any:
        seen.append(robot := get_json(robot_url, token=RESPONDER))
        return robot["mode"] == "returned" and robot

    # An interview under way is finished first (about a minute).
    back = wait_until(back_at_start, 240, "r1 to walk back on its own")
    assert back["battery_pct"] < 20.0 and not back["return_to_start"] and not back["hold"]
    assert math.dist((back["x_m"], back["y_m"]), START) < 1.0
    # It went out first. "returning" itself may pass between two polls: a robot whose battery ran
    # low mid-interview, beside someone near its start, is back within a second of the interview.
    went_out = max(math.dist((r["x_m"], r["y_m"]), START) for r in seen if r["x_m"] is not None)
    assert went_out > 1.0
