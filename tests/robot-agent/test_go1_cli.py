"""`artemis-robot --backend go1`: the Go1 body behind the agent's command, settings and start check.

The robot is the fake Go1 controller of test_go1_backend.py on 127.0.0.1 (loaded from that file, so
there is one fake), the camera a short video file that OpenCV reads as it would a device. The agent
reports over Zenoh to a session of ours standing in for the hub.
"""

import importlib.util
import os
import signal
import socket
import subprocess
import threading
from collections.abc import Iterator
from pathlib import Path
from types import ModuleType
from typing import Any

import cv2
import numpy as np
import pytest
from helpers.processes import BIN, Processes, free_port, wait_until
from pydantic import ValidationError

from artemis_robot.cli import Go1StartError, _parse, open_go1
from artemis_robot.config import RobotSettings
from artemis_shared.keys import decode_message, robot_key
from artemis_shared.messages import RobotMode, RobotStatus
from artemis_shared.zenoh_session import ZenohSettings, close_session, open_session

pytest.importorskip("unitree_legged_sdk.robot_interface")


def _fake_go1_module() -> ModuleType:
    """test_go1_backend.py as a module of its own (its tests are collected there, not here)."""
    spec = importlib.util.spec_from_file_location(
        "go1_fake_controller", Path(__file__).with_name("test_go1_backend.py")
    )
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    module.__dict__["LIFETIME_S"] = 120.0  # outlives the agent's start (imports, models, calibration)
    return module


FAKE = _fake_go1_module()


@pytest.fixture
def fake() -> Iterator[Any]:
    robot = FAKE.FakeGo1()
    yield robot
    robot.close()


def go1(**values: Any) -> RobotSettings:
    return RobotSettings(**{"backend": "go1", "mission": "search", **values})


# --- settings ------------------------------------------------------------------------------------


def test_the_default_body_is_still_the_simulator() -> None:
    settings = RobotSettings()
    assert settings.backend == "sim" and settings.mission == "scripted"
    assert settings.sim_endpoint == "tcp/127.0.0.1:7450"


def test_go1_settings_default_to_the_sdks_addresses() -> None:
    settings = go1()
    assert (settings.go1_ip, settings.go1_port, settings.go1_local_port) == ("192.168.123.161", 8082, 8080)
    assert settings.go1_camera == 0
    assert settings.go1_state_timeout_s == 0.5


def test_go1_settings_come_from_the_environment(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("ARTEMIS_ROBOT_BACKEND", "go1")
    monkeypatch.setenv("ARTEMIS_ROBOT_MISSION", "search")
    monkeypatch.setenv("ARTEMIS_ROBOT_GO1_IP", "192.168.12.1")
    monkeypatch.setenv("ARTEMIS_ROBOT_GO1_PORT", "8090")
    monkeypatch.setenv("ARTEMIS_ROBOT_GO1_LOCAL_PORT", "0")
    monkeypatch.setenv("ARTEMIS_ROBOT_GO1_CAMERA", "2")
    settings = RobotSettings()
    assert settings.backend == "go1"
    assert (settings.go1_ip, settings.go1_port, settings.go1_local_port) == ("192.168.12.1", 8090, 0)
    assert settings.go1_camera == 2  # an index, as OpenCV needs it, not the string "2"


@pytest.mark.parametrize("camera", ["/dev/video2", "rtsp://192.168.123.13:8554/front", "v4l2src ! appsink"])
def test_a_camera_that_is_not_an_index_is_kept_as_given(camera: str) -> None:
    assert go1(go1_camera=camera).go1_camera == camera


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("backend", "mujoco"),
        ("go1_ip", "go1.local"),
        ("go1_ip", "192.168.123"),
        ("go1_ip", "192.168.123.300"),
        ("go1_port", 0),
        ("go1_port", 70000),
        ("go1_local_port", -1),
        ("go1_camera", " "),
        ("go1_start_timeout_s", 0),
        ("go1_state_timeout_s", -1),
    ],
)
def test_bad_go1_settings_are_refused_naming_the_field(field: str, value: object) -> None:
    with pytest.raises(ValidationError) as refused:
        go1(**{field: value})
    assert [error["loc"] for error in refused.value.errors()] == [(field,)]


def test_a_go1_is_refused_for_the_scripted_mission() -> None:
    with pytest.raises(ValidationError, match="backend 'go1' needs mission 'search'"):
        RobotSettings(backend="go1", mission="scripted")


def test_the_command_refuses_bad_settings_naming_the_variable(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setenv("ARTEMIS_ROBOT_GO1_PORT", "eighty")
    with pytest.raises(SystemExit) as exited:
        _parse(["--backend", "go1", "--mission", "search", "--go1-ip", "10.0.0.300"])
    assert exited.value.code == 2
    error = capsys.readouterr().err.splitlines()[-1]
    assert "ARTEMIS_ROBOT_GO1_IP: '10.0.0.300' is not an IPv4 address" in error
    assert "ARTEMIS_ROBOT_GO1_PORT:" in error
    assert "Traceback" not in error


def test_the_command_needs_the_search_area_for_a_go1_not_a_scene(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        _parse(["--backend", "go1", "--mission", "search"])
    assert "ARTEMIS_ROBOT_SITE_WIDTH_M and ARTEMIS_ROBOT_SITE_HEIGHT_M" in capsys.readouterr().err


def test_the_command_takes_the_go1_flags(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("ARTEMIS_ROBOT_SITE_WIDTH_M", "20")
    monkeypatch.setenv("ARTEMIS_ROBOT_SITE_HEIGHT_M", "12")
    argv = ["--backend", "go1", "--mission", "search", "--go1-ip", "10.0.0.7", "--go1-port", "9000"]
    argv += ["--go1-local-port", "0", "--go1-camera", "/dev/video4", "--go1-start-timeout-s", "2"]
    settings, _ = _parse(argv)
    assert (settings.backend, settings.go1_ip, settings.go1_port, settings.go1_local_port) == (
        "go1",
        "10.0.0.7",
        9000,
        0,
    )
    assert (settings.go1_camera, settings.go1_start_timeout_s) == ("/dev/video4", 2.0)


# --- the start check -----------------------------------------------------------------------------


def test_a_go1_with_a_taken_local_port_is_refused_naming_the_setting() -> None:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as taken:
        taken.bind(("", 0))
        settings = go1(go1_ip="127.0.0.1", go1_local_port=taken.getsockname()[1], go1_start_timeout_s=0.5)
        with pytest.raises(Go1StartError, match="ARTEMIS_ROBOT_GO1_LOCAL_PORT"):
            open_go1(settings, threading.Event())


def test_a_go1_whose_camera_gives_no_frame_is_refused_naming_the_setting(fake: Any, tmp_path: Path) -> None:
    settings = go1(
        go1_ip="127.0.0.1",
        go1_port=fake.port,
        go1_local_port=0,
        go1_camera=str(tmp_path / "no-such-camera.avi"),
        # The fake's state must come first, within the same deadline, on a loaded host too: it is the
        # camera's wait (the whole deadline) that the test then sits out.
        go1_start_timeout_s=2.0,
    )
    with pytest.raises(Go1StartError, match=r"no frame from camera .* check ARTEMIS_ROBOT_GO1_CAMERA"):
        open_go1(settings, threading.Event())
    assert fake.commands[-1].crc_ok and (fake.commands[-1].vx, fake.commands[-1].yaw) == (0.0, 0.0)


@pytest.mark.timeout(90)
def test_an_unreachable_go1_ends_the_command_with_one_line_naming_the_setting(tmp_path: Path) -> None:
    silent = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)  # a port where nothing answers
    silent.bind(("127.0.0.1", 0))
    port = silent.getsockname()[1]
    command = [str(BIN / "artemis-robot"), "--backend", "go1", "--mission", "search"]
    command += ["--go1-ip", "127.0.0.1", "--go1-port", str(port), "--go1-local-port", "0"]
    command += ["--go1-start-timeout-s", "1", "--state-dir", str(tmp_path / "state")]
    try:
        done = subprocess.run(
            command,
            env={**_env(), "ARTEMIS_ROBOT_SITE_WIDTH_M": "10", "ARTEMIS_ROBOT_SITE_HEIGHT_M": "10"},
            cwd=tmp_path,
            capture_output=True,
            text=True,
            timeout=60,
        )
    finally:
        silent.close()
    assert done.returncode == 1, done.stdout + done.stderr
    assert "Traceback" not in done.stderr, done.stderr
    lines = done.stderr.strip().splitlines()
    assert lines[-1].startswith(f"artemis-robot: no state from the Go1 at 127.0.0.1:{port} within 1 s")
    assert "check ARTEMIS_ROBOT_GO1_IP / ARTEMIS_ROBOT_GO1_PORT" in lines[-1]


# --- the agent on the fake Go1 -------------------------------------------------------------------


def _env() -> dict[str, str]:
    return {k: v for k, v in os.environ.items() if not k.startswith("ARTEMIS_")}


def _camera_video(path: Path, frames: int = 1500) -> Path:
    """A grey, empty scene at 320x240: no one to find, frames for a minute or more of searching."""
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter.fourcc(*"MJPG"), 15.0, (320, 240))
    rng = np.random.default_rng(3)
    base = rng.integers(90, 140, (240, 320, 3), dtype=np.uint8)
    for _ in range(frames):
        writer.write(base)
    writer.release()
    return path


@pytest.mark.e2e
@pytest.mark.timeout(180)
def test_the_agent_searches_on_a_go1_reports_status_and_stops_on_sigterm(
    fake: Any, processes: Processes, tmp_path: Path
) -> None:
    hub_port = free_port()
    hub = open_session(ZenohSettings(listen=[f"tcp/127.0.0.1:{hub_port}"]))
    statuses: list[RobotStatus] = []

    def on_status(sample: Any) -> None:
        message = decode_message(str(sample.key_expr), sample.payload.to_bytes())
        assert isinstance(message, RobotStatus)
        statuses.append(message)

    listener = hub.declare_subscriber(robot_key("demo", "go1-cli", "status"), on_status)
    try:
        args = ["--robot-id", "go1-cli", "--backend", "go1", "--mission", "search"]
        args += ["--go1-ip", "127.0.0.1", "--go1-port", str(fake.port), "--go1-local-port", "0"]
        args += ["--go1-camera", str(_camera_video(tmp_path / "camera.avi"))]
        args += ["--state-dir", str(tmp_path / "state")]
        env = {
            "ARTEMIS_ROBOT_ZENOH__CONNECT": f'["tcp/127.0.0.1:{hub_port}"]',
            "ARTEMIS_ROBOT_SITE_WIDTH_M": "10",
            "ARTEMIS_ROBOT_SITE_HEIGHT_M": "10",
            "ARTEMIS_ROBOT_START_X_M": "5",
            "ARTEMIS_ROBOT_START_Y_M": "5",
        }
        agent = processes.start("go1-agent", "artemis-robot", args, env)
        wait_until(
            lambda: any(s.mode == RobotMode.SEARCHING for s in statuses),
            120,
            "a searching status from the Go1",
        )
        wait_until(
            lambda: any(c.crc_ok and c.mode == FAKE.WALK_MODE and c.vx > 0 for c in fake.commands),
            60,
            "the agent to walk the Go1",
        )
        assert agent.poll() is None
        agent.send_signal(signal.SIGTERM)
        assert agent.wait(timeout=30) == 0, processes.logs()
    finally:
        listener.undeclare()
        close_session(hub)
    status = next(s for s in statuses if s.mode == RobotMode.SEARCHING)
    assert (status.incident_id, status.robot_id) == ("demo", "go1-cli")
    assert status.battery_pct == 77  # the fake's state of charge, through the SDK's HighState
    last = fake.commands[-1]
    assert last.crc_ok and (last.vx, last.vy, last.yaw) == (0.0, 0.0, 0.0)  # it stopped the robot


def test_sigterm_while_waiting_for_the_go1_returns_without_error() -> None:
    stop = threading.Event()
    stop.set()
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as silent:
        silent.bind(("127.0.0.1", 0))
        settings = go1(go1_ip="127.0.0.1", go1_port=silent.getsockname()[1], go1_local_port=0)
        assert open_go1(settings, stop) is None
