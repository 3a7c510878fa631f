"""The site as real processes on 127.0.0.1 for the whole-system benchmarks: triage-api, the hub,
the MuJoCo world and searching robots, each on a free port, logs in the run's folder."""

import os
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

BIN = Path(sys.executable).parent


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])


def wait_http(url: str, timeout_s: float) -> None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        try:
            with urllib.request.urlopen(url, timeout=2):
                return
        except OSError:
            time.sleep(0.5)
    raise TimeoutError(url)


def start(work: Path, name: str, argv: list[str], env: dict[str, str]) -> subprocess.Popen[bytes]:
    log = (work / f"{name}.log").open("wb")
    return subprocess.Popen(
        [str(BIN / argv[0]), *argv[1:]], env={**os.environ, **env}, stdout=log, stderr=subprocess.STDOUT
    )


def site(
    work: Path,
    scene_path: Path,
    starts: list[tuple[str, float, float, float]],
    tokens: str,
    *,
    with_triage: bool = True,
) -> tuple[int, list[subprocess.Popen[bytes]]]:
    """Start triage-api (optionally), the hub, the world and one searching robot per start; (hub
    HTTP port, the processes, to stop in reverse order). ``tokens`` is the hub's ARTEMIS_TOKENS."""
    hub, triage, zenoh, world = free_port(), free_port(), free_port(), free_port()
    children = [start(work, "triage", ["artemis-triage", "--port", str(triage)], {})] if with_triage else []
    children.append(
        start(
            work,
            "hub",
            ["artemis-hub", "--port", str(hub)],
            {
                "DATABASE_URL": f"sqlite:///{work / 'hub.db'}",
                "ARTEMIS_TOKENS": tokens,
                "ARTEMIS_ZENOH__LISTEN": f'["tcp/127.0.0.1:{zenoh}"]',
                "ARTEMIS_TRIAGE_URL": f"http://127.0.0.1:{triage}",
            },
        )
    )
    if with_triage:
        wait_http(f"http://127.0.0.1:{triage}/readyz", 60)
    wait_http(f"http://127.0.0.1:{hub}/healthz", 60)
    robots = [a for rid, x, y, yaw in starts for a in ("--robot", f"{rid}:{x},{y},{yaw}")]
    children.append(
        start(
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
            start(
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


def stop(children: list[subprocess.Popen[bytes]], timeout_s: float = 20) -> None:
    """Stop the site in reverse order, each process gone before the next is asked: the robots before
    the world they read their sensors from (stopped together, a robot mid-approach timed out on a
    world already gone and logged a traceback that was only the teardown)."""
    for child in reversed(children):
        child.terminate()
        try:
            child.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            child.kill()
            child.wait(timeout=timeout_s)
