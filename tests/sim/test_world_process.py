"""The world as its own process: the agent's Zenoh backend reads sensors, drives and speaks."""

import time
from pathlib import Path

import pytest
from helpers.processes import Processes, free_port

from artemis_robot.backend.base import VelocityCommand
from artemis_robot.backend.sim import ZenohSimBackend
from artemis_shared.zenoh_session import ZenohSettings, close_session, open_session
from artemis_sim.scene import generate_scene


@pytest.mark.e2e
@pytest.mark.timeout(90)
def test_world_process_serves_a_robots_hardware_over_zenoh(tmp_path: Path) -> None:
    scene_path = tmp_path / "scene.json"
    scene = generate_scene(2, 2, width_m=10, height_m=10, rubble=0)
    ahead = scene.victims[0].model_copy(update={"x_m": 2.5, "y_m": 1.0})  # in front of r1, 1.5 m off
    scene.model_copy(update={"victims": [ahead, scene.victims[1]]}).save(scene_path)
    endpoint = f"tcp/127.0.0.1:{free_port()}"
    procs = Processes(tmp_path)
    procs.start(
        "world",
        "artemis-sim",
        [
            "world",
            "--scene",
            str(scene_path),
            "--robot",
            "r1:1.0,1.0,0.0",
            "--listen",
            endpoint,
            "--battery-minutes",
            "0.5",
        ],
        {},
    )
    session = None
    try:
        session = open_session(ZenohSettings(connect=[endpoint]))
        backend = ZenohSimBackend(session, "r1", timeout_s=30.0)
        first = backend.camera()  # waits for the world to come up
        assert backend.victim_in_front() == ahead.victim_id  # whom a contact vitals sensor touches
        assert first.rgb.shape == (480, 640, 3)
        assert backend.imu().accel_m_s2[2] > 9.0
        backend.command(VelocityCommand(0.5, 0.0, 0.0))
        deadline = time.monotonic() + 10
        while backend.camera().t - first.t < 2.0 and time.monotonic() < deadline:
            pass
        backend.command(VelocityCommand(0.0, 0.0, 0.0))
        charge = backend.battery_pct()  # a 30 s pack, 2 s or more into the world's time
        assert charge is not None and charge < 95.0
        assert backend.speak("Can you hear me?") > 0
        answer = backend.listen(0.5).samples
        assert len(answer) > 0 and int(abs(answer.astype(int)).max()) > 0  # the victim in front answers
        backend.close()
    finally:
        if session is not None:
            close_session(session)
        for child in procs.children.values():
            child.terminate()
            child.wait(timeout=10)
