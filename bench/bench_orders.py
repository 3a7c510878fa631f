"""The command post's orders, end to end: how soon a searching robot obeys a hold and a call back.

Real processes on 127.0.0.1 (the hub, the MuJoCo world, one searching robot; no triage-api), a
seeded 16x16 m scene. Each of ``ROUNDS`` rounds waits until the robot is out searching, at least
``OUT_M`` from its start by its own reckoning, then: hold (seconds from the POST until its status
says ``held``; how far its reckoned position moves over ``HOLD_S`` held), release (seconds until it
says something else), call back (seconds until ``returning``, until ``returned``, and how far from
its start it says it stands then), search again (seconds until ``searching`` or ``approaching``).
An order given while the robot interviews someone waits for the interview's end (about a minute):
such rounds are counted, and their figures kept apart. Figures are what the hub reports.
"""

import json
import math
import secrets
import tempfile
import time
import urllib.request
from pathlib import Path
from typing import Any

from fleet_site import site, stop

from artemis_sim.scene import generate_scene

ROUNDS = 3
OUT_M = 3.0
HOLD_S = 10.0
START = (2.0, 2.0, 0.785)
POLL_S = 0.2


class Hub:
    def __init__(self, port: int, token: str) -> None:
        self.base, self.token = f"http://127.0.0.1:{port}/api/v1/robots", token

    def _call(self, path: str, body: dict[str, Any] | None = None) -> Any:
        request = urllib.request.Request(
            f"{self.base}/{path}",
            data=None if body is None else json.dumps(body).encode(),
            method="GET" if body is None else "POST",
            headers={"Authorization": f"Bearer {self.token}", "Content-Type": "application/json"},
        )
        with urllib.request.urlopen(request, timeout=10) as response:
            return json.load(response)

    def robot(self) -> dict[str, Any]:
        try:
            answer: dict[str, Any] = self._call("r1")
        except OSError:
            return {"mode": None, "x_m": None, "y_m": None}
        return answer

    def order(self, verb: str) -> float:
        """POST the order; the time it was sent."""
        sent = time.monotonic()
        self._call(f"r1/{verb}", {"reason": "bench"})
        return sent

    def until(
        self, check: Any, timeout_s: float, since: float | None = None
    ) -> tuple[float | None, dict[str, Any]]:
        """Seconds from ``since`` (default now) until check(robot) holds (None: not within
        timeout_s), and the robot then."""
        began = time.monotonic() if since is None else since
        while time.monotonic() - began < timeout_s:
            robot = self.robot()
            if robot["mode"] is not None and check(robot):
                return round(time.monotonic() - began, 2), robot
            time.sleep(POLL_S)
        return None, self.robot()

    def out_searching(self, timeout_s: float) -> tuple[float | None, dict[str, Any]]:
        return self.until(
            lambda r: r["mode"] in ("searching", "approaching") and _from_start(r) >= OUT_M, timeout_s
        )


def _from_start(robot: dict[str, Any]) -> float:
    return round(math.dist((robot["x_m"], robot["y_m"]), START[:2]), 2)


def _round(hub: Hub) -> dict[str, Any]:
    figures: dict[str, Any] = {}
    figures["walk_out_s"], _ = hub.out_searching(240)
    sent = hub.order("hold")
    figures["mode_when_held"] = hub.robot()["mode"]  # interviewing: the hold waits for its end
    figures["held_after_s"], held = hub.until(lambda r: r["mode"] == "held", 120, since=sent)
    time.sleep(HOLD_S)
    still = hub.robot()
    figures["moved_while_held_m"] = round(
        math.dist((held["x_m"], held["y_m"]), (still["x_m"], still["y_m"])), 2
    )
    sent = hub.order("release")
    figures["released_after_s"], _ = hub.until(lambda r: r["mode"] != "held", 30, since=sent)
    hub.out_searching(120)
    sent = hub.order("return")
    figures["mode_when_called_back"] = hub.robot()["mode"]
    figures["out_m"] = _from_start(hub.robot())
    figures["returning_after_s"], _ = hub.until(lambda r: r["mode"] == "returning", 120, since=sent)
    figures["returned_after_s"], back = hub.until(lambda r: r["mode"] == "returned", 240, since=sent)
    figures["returned_from_start_m"] = _from_start(back)
    sent = hub.order("search")
    figures["searching_after_s"], _ = hub.until(
        lambda r: r["mode"] in ("searching", "approaching"), 120, since=sent
    )
    return figures


def run() -> dict[str, Any]:
    token = secrets.token_urlsafe(24)
    with tempfile.TemporaryDirectory(prefix="artemis-bench-orders-") as tmp:
        work = Path(tmp)
        generate_scene(seed=11, victims=2, width_m=16, height_m=16, rubble=8).save(work / "scene.json")
        port, children = site(
            work, work / "scene.json", [("r1", *START)], f"responder:bench:{token}", with_triage=False
        )
        try:
            hub = Hub(port, token)
            hub.until(lambda r: r["mode"] is not None, 120)
            rounds = [_round(hub) for _ in range(ROUNDS)]
        finally:
            stop(children)
    return {"rounds": rounds, "hold_s": HOLD_S, "out_m": OUT_M, "poll_s": POLL_S} | _summary(rounds)


def _summary(rounds: list[dict[str, Any]]) -> dict[str, Any]:
    """The worst of the rounds whose order did not wait for an interview."""
    hold = [r for r in rounds if r["mode_when_held"] != "interviewing"]
    back = [r for r in rounds if r["mode_when_called_back"] != "interviewing"]

    def worst(subset: list[dict[str, Any]], name: str) -> float | None:
        return max((r[name] for r in subset if r[name] is not None), default=None)

    return {
        "max_held_after_s": worst(hold, "held_after_s"),
        "max_moved_while_held_m": worst(hold, "moved_while_held_m"),
        "max_returning_after_s": worst(back, "returning_after_s"),
        "max_returned_after_s": worst(back, "returned_after_s"),
        "max_returned_from_start_m": worst(back, "returned_from_start_m"),
        "orders_that_waited_for_an_interview": (len(rounds) - len(hold)) + (len(rounds) - len(back)),
        "rounds_not_obeyed": sum(r["held_after_s"] is None or r["returned_after_s"] is None for r in rounds),
    }
