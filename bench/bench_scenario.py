"""One whole scripted scenario, scored: 3 searching robots, ~10 victims with real NHAMCS 2020 records,
the MuJoCo world, hub and triage-api as real processes on 127.0.0.1, for a bounded time
(ARTEMIS_BENCH_SCENARIO_S, default 600 s); then the scorer's figures (found, time to each and to the
level-1/2 victims, location error, HR/RR within tolerance, acuity exact/under/over, complaints)."""

import os
import secrets
import shutil
import socket
import subprocess
import sys
import time
import urllib.request
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from artemis_sim.demo import robot_starts
from artemis_sim.records import bind_records
from artemis_sim.scene import generate_scene
from artemis_sim.score_cli import score_from_hub, write

BIN = Path(sys.executable).parent
RESULTS = Path(__file__).resolve().parent.parent / "bench-results" / "scenario"


def _port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])


def _wait(url: str, timeout_s: float) -> None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        try:
            with urllib.request.urlopen(url, timeout=2):
                return
        except OSError:
            time.sleep(0.5)
    raise TimeoutError(url)


def _start(work: Path, name: str, argv: list[str], env: dict[str, str]) -> subprocess.Popen[bytes]:
    log = (work / f"{name}.log").open("wb")
    return subprocess.Popen(
        [str(BIN / argv[0]), *argv[1:]], env={**os.environ, **env}, stdout=log, stderr=subprocess.STDOUT
    )


def _site(
    work: Path, scene_path: Path, starts: list[tuple[str, float, float, float]], token: str
) -> tuple[int, list[subprocess.Popen[bytes]]]:
    hub, triage, zenoh, world = _port(), _port(), _port(), _port()
    children = [_start(work, "triage", ["artemis-triage", "--port", str(triage)], {})]
    children.append(
        _start(
            work,
            "hub",
            ["artemis-hub", "--port", str(hub)],
            {
                "DATABASE_URL": f"sqlite:///{work / 'hub.db'}",
                "ARTEMIS_TOKENS": f"admin:bench:{token}",
                "ARTEMIS_ZENOH__LISTEN": f'["tcp/127.0.0.1:{zenoh}"]',
                "ARTEMIS_TRIAGE_URL": f"http://127.0.0.1:{triage}",
            },
        )
    )
    _wait(f"http://127.0.0.1:{triage}/readyz", 60)
    _wait(f"http://127.0.0.1:{hub}/healthz", 60)
    robots = [a for rid, x, y, yaw in starts for a in ("--robot", f"{rid}:{x},{y},{yaw}")]
    children.append(
        _start(
            work,
            "world",
            [
                "artemis-sim",
                "world",
                "--scene",
                str(scene_path),
                "--listen",
                f"tcp/127.0.0.1:{world}",
                *robots,
            ],
            {"MUJOCO_GL": "egl"},
        )
    )
    for robot_id, x, y, yaw in starts:
        children.append(
            _start(
                work,
                robot_id,
                [
                    "artemis-robot",
                    "--robot-id",
                    robot_id,
                    "--scene",
                    str(scene_path),
                    "--mission",
                    "search",
                    "--state-dir",
                    str(work),
                ],
                {
                    "ARTEMIS_ROBOT_ZENOH__CONNECT": f'["tcp/127.0.0.1:{zenoh}"]',
                    "ARTEMIS_ROBOT_SIM_ENDPOINT": f"tcp/127.0.0.1:{world}",
                    "ARTEMIS_ROBOT_START_X_M": str(x),
                    "ARTEMIS_ROBOT_START_Y_M": str(y),
                    "ARTEMIS_ROBOT_START_YAW_RAD": str(yaw),
                },
            )
        )
    return hub, children


def run() -> dict[str, Any]:
    duration = float(os.environ.get("ARTEMIS_BENCH_SCENARIO_S", "600"))
    scene = bind_records(generate_scene(seed=7, victims=10, width_m=30, height_m=30, rubble=30), "nhamcs2020")
    token = secrets.token_urlsafe(24)
    # The run's logs, database and scene stay beside the score, so a poor figure can be explained.
    work = RESULTS / "run"
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir(parents=True)
    scene.save(work / "scene.json")
    started = datetime.now(UTC)
    hub, children = _site(work, work / "scene.json", robot_starts(scene, 3), token)
    try:
        time.sleep(duration)
        score = score_from_hub(scene, f"http://127.0.0.1:{hub}", token, started)
    finally:
        for child in reversed(children):
            child.terminate()
        for child in children:
            child.wait(timeout=20)
    write(score, RESULTS, f"ARTEMIS scenario: 3 robots, {len(scene.victims)} victims, {duration:.0f} s")
    figures = score.model_dump(exclude={"per_victim"})
    return figures | {"duration_s": duration, "markdown": str(RESULTS / "score.md")}
