"""The command post holds a searching robot, releases it, then calls it back to its start, through
the real chain: the hub's REST API, Zenoh, the robot process on the MuJoCo world, and the robot's own
status back to the hub. One site for both orders: starting it is most of the test's time."""

import math
import time
from pathlib import Path
from typing import Any

import httpx
import pytest
from helpers.hub import RESPONDER, bearer
from helpers.processes import Processes, get_json, wait_until
from helpers.site import start_site

from artemis_sim.scene import generate_scene

pytestmark = [pytest.mark.e2e, pytest.mark.timeout(420)]
START = (2.0, 2.0)


def _post(url: str, body: dict[str, Any] | None = None) -> Any:
    response = httpx.post(url, json=body, headers=bearer(RESPONDER), timeout=10, trust_env=False)
    response.raise_for_status()
    return response.json()


def test_a_held_robot_stands_and_searches_on_when_released_and_one_called_back_walks_back(
    processes: Processes, tmp_path: Path
) -> None:
    generate_scene(seed=3, victims=1, width_m=12, height_m=12, rubble=0).save(tmp_path / "scene.json")
    hub, _ = start_site(
        processes, tmp_path, tmp_path / "scene.json", {"r1": (*START, 0.785)}, with_triage=False
    )
    robot_url = f"http://127.0.0.1:{hub}/api/v1/robots/r1"

    def robot() -> Any:
        return get_json(robot_url, token=RESPONDER)

    wait_until(lambda: robot()["mode"] in ("searching", "approaching"), 120, "r1 to search")
    _post(f"{robot_url}/hold", {"reason": "test"})
    # Within a status period or two, unless it reached the victim meanwhile: an interview under
    # way (about a minute) is finished first.
    held = wait_until(lambda: (r := robot())["mode"] == "held" and r, 120, "r1 to say it is held")
    time.sleep(4)  # four status periods standing
    still = robot()
    assert still["mode"] == "held" and still["last_seen_at"] > held["last_seen_at"]
    assert math.dist((held["x_m"], held["y_m"]), (still["x_m"], still["y_m"])) < 0.3
    _post(f"{robot_url}/release")
    wait_until(lambda: robot()["mode"] != "held", 30, "r1 to go on when released")
    assert not robot()["hold"]

    wait_until(lambda: math.dist((robot()["x_m"], robot()["y_m"]), START) > 1.5, 120, "r1 to walk off")
    _post(f"{robot_url}/return", {"reason": "test"})
    modes: list[str] = []

    def back_at_start() -> Any:
        modes.append((r := robot())["mode"])
        return r["mode"] == "returned" and r

    # An interview under way is finished first (about a minute), as a hold is.
    back = wait_until(back_at_start, 180, "r1 to walk back to its start")
    assert "returning" in modes and back["return_to_start"]
    assert math.dist((back["x_m"], back["y_m"]), START) < 1.0  # its own reckoning: within reach of it
