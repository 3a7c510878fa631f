"""`make demo`: the whole system as local processes on this machine.

triage-api, the incident server (SQLite), the web app and N robots, joined by Zenoh in peer mode
on loopback. Ctrl-C (or SIGTERM) stops every process it started.
"""

import argparse
import ctypes
import json
import os
import secrets
import signal
import subprocess
import sys
import time
import urllib.request
from collections.abc import Callable
from pathlib import Path
from types import FrameType

from artemis_sim.scene import Scene, generate_scene

_BIN = Path(sys.executable).parent
_PR_SET_PDEATHSIG = 1  # linux/prctl.h
# Loaded here, not in the forked child, where a dlopen could deadlock on a lock held by another thread.
_LIBC = ctypes.CDLL(None, use_errno=True) if sys.platform == "linux" else None


def _terminate_with_supervisor(supervisor_pid: int) -> Callable[[], None]:
    """A preexec hook: the child gets SIGTERM when the supervisor dies, even by SIGKILL, so no
    robot or hub outlives it (Linux; elsewhere only the supervisor's own stop reaches them)."""

    def arm() -> None:
        if _LIBC is None:
            return
        _LIBC.prctl(_PR_SET_PDEATHSIG, signal.SIGTERM)
        if os.getppid() != supervisor_pid:  # it died before the hook was armed
            os._exit(1)

    return arm


def _wait_http(url: str, timeout_s: float) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        try:
            with urllib.request.urlopen(url, timeout=1):
                return True
        except OSError:
            time.sleep(0.2)
    return False


class Fleet:
    """Child processes started in order and stopped in reverse, a group at a time: the robots end
    their interviews and hand the hub their last reports while the world and the hub still run.

    Each child has a session of its own, so a Ctrl-C at the terminal reaches only this supervisor,
    which then stops the children in that order (a terminal's SIGINT would hit them all at once).
    Should the supervisor itself be killed, every child is sent SIGTERM at once instead.
    """

    def __init__(self, log_dir: Path, stop_timeout_s: float = 30.0) -> None:
        self._log_dir = log_dir
        self._stop_timeout_s = stop_timeout_s
        self._children: list[tuple[str, str, subprocess.Popen[bytes]]] = []  # group, name, process

    def start(self, name: str, argv: list[str], env: dict[str, str], group: str | None = None) -> None:
        log = (self._log_dir / f"{name}.log").open("ab")
        child = subprocess.Popen(
            argv,
            env={**os.environ, **env},
            stdout=log,
            stderr=subprocess.STDOUT,
            start_new_session=True,
            preexec_fn=_terminate_with_supervisor(os.getpid()),
        )
        self._children.append((group or name, name, child))

    def process(self, name: str) -> subprocess.Popen[bytes]:
        return next(child for _group, n, child in self._children if n == name)

    def dead(self) -> list[str]:
        return [name for _group, name, child in self._children if child.poll() is not None]

    def stop(self) -> None:
        for group in reversed(dict.fromkeys(group for group, _name, _child in self._children)):
            self._stop_group([child for g, _name, child in self._children if g == group])

    def _stop_group(self, children: list[subprocess.Popen[bytes]]) -> None:
        for child in children:
            if child.poll() is None:
                child.terminate()
        deadline = time.monotonic() + self._stop_timeout_s
        for child in children:
            try:
                child.wait(timeout=max(0.0, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                child.kill()
                child.wait()


def _parse(argv: list[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="artemis-sim demo", description=__doc__)
    parser.add_argument("--robots", type=int, default=3)
    parser.add_argument("--scene", type=Path, help="scene JSON; default: a seeded scene is generated")
    parser.add_argument("--seed", type=int, default=7)
    parser.add_argument("--victims", type=int, default=10)
    parser.add_argument(
        "--size", type=float, default=30.0, help="site width and height (m) of a generated scene"
    )
    parser.add_argument(
        "--mission",
        choices=["search", "scripted"],
        default="search",
        help="search: the MuJoCo world, BlazePose and the search loop; scripted: a replayed path (light)",
    )
    parser.add_argument("--var-dir", type=Path, default=Path("var/demo"), help="databases, outboxes and logs")
    parser.add_argument("--zenoh-port", type=int, default=7447)
    parser.add_argument("--world-port", type=int, default=7450)
    return parser.parse_args(argv)


def robot_starts(scene: Scene, robots: int) -> list[tuple[str, float, float, float]]:
    """Robots start at the site's corners and edges, each facing into the site."""
    w, h = scene.width_m, scene.height_m
    spots = [
        (1.0, 1.0, 0.785),
        (w - 1, 1.0, 2.356),
        (1.0, h - 1, -0.785),
        (w - 1, h - 1, -2.356),
        (w / 2, 1.0, 1.571),
        (w / 2, h - 1, -1.571),
        (1.0, h / 2, 0.0),
        (w - 1, h / 2, 3.1416),
    ]
    return [(f"robot-{i + 1}", *spots[i % len(spots)]) for i in range(robots)]


def _generate(args: argparse.Namespace, path: Path) -> None:
    """A seeded scene whose victims carry real held-out NHAMCS 2020 records (their ground truth)."""
    from artemis_sim.records import RecordsUnavailableError, bind_records

    scene = generate_scene(args.seed, args.victims, args.size, args.size, rubble=int(args.size))
    try:
        scene = bind_records(scene, "nhamcs2020")
    except RecordsUnavailableError as exc:
        print(f"demo: victims carry no patient records ({exc})", file=sys.stderr)
    scene.save(path)


def demo_tokens() -> dict[str, str]:
    """Fresh random tokens for this run only: the hub has no default token to fall back on."""
    return {role: secrets.token_urlsafe(24) for role in ("responder", "ems-read", "admin")}


def _start_services(fleet: Fleet, var: Path, zenoh_port: int, tokens: dict[str, str]) -> None:
    spec = ",".join(f"{role}:demo-{role}:{token}" for role, token in tokens.items())
    fleet.start("triage-api", [str(_BIN / "artemis-triage")], {})
    hub_env = {
        "DATABASE_URL": f"sqlite:///{var / 'hub.db'}",
        "ARTEMIS_ZENOH__LISTEN": f'["tcp/127.0.0.1:{zenoh_port}"]',
        "ARTEMIS_TOKENS": spec,
    }
    fleet.start("incident-server", [str(_BIN / "artemis-hub")], hub_env)
    fleet.start("web-ui", [str(_BIN / "artemis-web")], {})


def _start_world(fleet: Fleet, scene: Path, starts: list[tuple[str, float, float, float]], port: int) -> None:
    robots = [arg for rid, x, y, yaw in starts for arg in ("--robot", f"{rid}:{x},{y},{yaw}")]
    fleet.start(
        "sim-world",
        [
            str(_BIN / "artemis-sim"),
            "world",
            "--scene",
            str(scene),
            "--listen",
            f"tcp/127.0.0.1:{port}",
            *robots,
        ],
        {"MUJOCO_GL": "egl"},
    )


def _start_robots(
    fleet: Fleet,
    var: Path,
    scene: Path,
    starts: list[tuple[str, float, float, float]],
    args: argparse.Namespace,
) -> None:
    for robot_id, x, y, yaw in starts:
        fleet.start(
            robot_id,
            [str(_BIN / "artemis-robot")],
            {
                "ARTEMIS_ROBOT_ROBOT_ID": robot_id,
                "ARTEMIS_ROBOT_SCENE": str(scene),
                "ARTEMIS_ROBOT_STATE_DIR": str(var / "robots"),
                "ARTEMIS_ROBOT_MISSION": args.mission,
                "ARTEMIS_ROBOT_ZENOH__CONNECT": f'["tcp/127.0.0.1:{args.zenoh_port}"]',
                "ARTEMIS_ROBOT_SIM_ENDPOINT": f"tcp/127.0.0.1:{args.world_port}",
                "ARTEMIS_ROBOT_START_X_M": str(x),
                "ARTEMIS_ROBOT_START_Y_M": str(y),
                "ARTEMIS_ROBOT_START_YAW_RAD": str(yaw),
            },
            group="robots",
        )


def _publish_site(scene: Scene, admin_token: str) -> None:
    """Give the hub the site's extent and rubble, as a survey (or a drone) would at a real incident."""
    site = {
        "width_m": scene.width_m,
        "height_m": scene.height_m,
        "obstacles": [box.model_dump() for box in scene.rubble],
    }
    request = urllib.request.Request(
        "http://127.0.0.1:8000/api/v1/incidents/demo/site",
        data=json.dumps(site).encode(),
        method="PUT",
        headers={"Authorization": f"Bearer {admin_token}", "Content-Type": "application/json"},
    )
    with urllib.request.urlopen(request, timeout=5):
        pass


def main(argv: list[str] | None = None) -> int:
    args = _parse(argv)
    var: Path = args.var_dir.resolve()
    var.mkdir(parents=True, exist_ok=True)
    for stale in [*var.glob("hub.db*"), *var.glob("robots/*")]:
        stale.unlink()  # each demo starts a fresh incident
    scene_path = args.scene or var / "scene.json"
    if args.scene is None:
        _generate(args, scene_path)
    scene = Scene.load(scene_path)
    starts = robot_starts(scene, args.robots)
    fleet = Fleet(var)
    stopping = False

    def on_signal(_signum: int, _frame: FrameType | None) -> None:
        nonlocal stopping
        stopping = True

    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)
    tokens = demo_tokens()
    (var / "tokens.txt").write_text("".join(f"{role} {token}\n" for role, token in tokens.items()))
    try:
        _start_services(fleet, var, args.zenoh_port, tokens)
        if not _wait_http("http://127.0.0.1:8000/healthz", 30):
            print(f"incident server did not start; see {var}/incident-server.log", file=sys.stderr)
            return 1
        _publish_site(scene, tokens["admin"])
        if args.mission == "search":
            _start_world(fleet, scene_path, starts, args.world_port)
        _start_robots(fleet, var, scene_path, starts, args)
        print(
            f"ARTEMIS demo running: open http://127.0.0.1:8080/#token={tokens['responder']}\n"
            f"  (the responder token; all tokens in {var}/tokens.txt; API docs http://127.0.0.1:8000/docs;"
            f" logs in {var}). Ctrl-C stops everything.",
            flush=True,
        )
        while not stopping:
            if dead := [d for d in fleet.dead() if not d.startswith("robot-")]:
                print(f"stopped unexpectedly: {', '.join(dead)}; see {var}", file=sys.stderr)
                return 1
            time.sleep(0.5)
        return 0
    finally:
        fleet.stop()
        print("ARTEMIS demo stopped.", flush=True)
