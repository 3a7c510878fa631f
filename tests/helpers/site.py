"""The site as real processes on 127.0.0.1 for end-to-end tests: the hub, optionally triage-api, the
MuJoCo world and searching robots, each on a free port."""

from pathlib import Path

from helpers.hub import TOKENS
from helpers.processes import Processes, free_port, get_json, wait_until

TWO_ROBOTS = {"r1": (1.0, 1.0, 0.785), "r2": (11.0, 11.0, -2.356)}


def start_site(
    processes: Processes,
    tmp_path: Path,
    scene: Path,
    starts: dict[str, tuple[float, float, float]] = TWO_ROBOTS,
    *,
    with_triage: bool = True,
    world_args: tuple[str, ...] = (),
) -> tuple[int, int | None]:
    """Start everything; (hub HTTP port, triage-api HTTP port or None)."""
    hub, zenoh, world = free_port(), free_port(), free_port()
    triage = free_port() if with_triage else None
    if triage is not None:
        processes.start("triage", "artemis-triage", ["--port", str(triage)], {})
    processes.start(
        "hub",
        "artemis-hub",
        ["--port", str(hub)],
        {
            "DATABASE_URL": f"sqlite:///{tmp_path / 'hub.db'}",
            "ARTEMIS_TOKENS": TOKENS,
            "ARTEMIS_ZENOH__LISTEN": f'["tcp/127.0.0.1:{zenoh}"]',
            "ARTEMIS_TRIAGE_URL": f"http://127.0.0.1:{triage or free_port()}",
            "ARTEMIS_TRIAGE_RETRY_S": "1",
        },
    )
    if triage is not None:
        wait_until(
            lambda: get_json(f"http://127.0.0.1:{triage}/readyz")["ready"], 60, "triage-api with its model"
        )
    wait_until(lambda: get_json(f"http://127.0.0.1:{hub}/healthz"), 60, "the hub")
    _start_world(processes, scene, world, starts, world_args)
    for robot_id, pose in starts.items():
        _start_robot(processes, tmp_path, scene, robot_id, pose, zenoh, world)
    return hub, triage


def _start_world(
    processes: Processes,
    scene: Path,
    port: int,
    starts: dict[str, tuple[float, float, float]],
    extra: tuple[str, ...],
) -> None:
    processes.start(
        "world",
        "artemis-sim",
        [
            "world",
            "--scene",
            str(scene),
            "--listen",
            f"tcp/127.0.0.1:{port}",
            *[a for rid, (x, y, yaw) in starts.items() for a in ("--robot", f"{rid}:{x},{y},{yaw}")],
            *extra,
        ],
        {"MUJOCO_GL": "egl"},
    )


def _start_robot(
    processes: Processes,
    tmp_path: Path,
    scene: Path,
    robot_id: str,
    pose: tuple[float, float, float],
    zenoh: int,
    world: int,
) -> None:
    x, y, yaw = pose
    processes.start(
        robot_id,
        "artemis-robot",
        [
            "--robot-id",
            robot_id,
            "--scene",
            str(scene),
            "--mission",
            "search",
            "--state-dir",
            str(tmp_path),
        ],
        {
            "ARTEMIS_ROBOT_ZENOH__CONNECT": f'["tcp/127.0.0.1:{zenoh}"]',
            "ARTEMIS_ROBOT_SIM_ENDPOINT": f"tcp/127.0.0.1:{world}",
            "ARTEMIS_ROBOT_START_X_M": str(x),
            "ARTEMIS_ROBOT_START_Y_M": str(y),
            "ARTEMIS_ROBOT_START_YAW_RAD": str(yaw),
        },
    )
