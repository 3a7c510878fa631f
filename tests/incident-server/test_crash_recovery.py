"""kill -9 of the hub in the middle of ingest loses no message it had acknowledged.

The ack is sent only after the SQLite commit (WAL, synchronous=FULL), and the robot deletes a
message from its outbox only on that ack. So if the hub ever lost an acknowledged message, the robot
would never resend it and its seq would be missing at the end. The test checks every seq the robot
ever used is stored exactly once after a crash and a restart.
"""

import os
import signal
import sqlite3
import time
from pathlib import Path

import pytest
from helpers.hub import ADMIN, TOKENS
from helpers.processes import Processes, free_port, get_json, wait_until

from artemis_sim.scene import generate_scene

pytestmark = [pytest.mark.e2e, pytest.mark.timeout(150)]


def _stored_seqs(db: Path) -> list[int]:
    with sqlite3.connect(db) as connection:
        return [
            row[0]
            for row in connection.execute("SELECT seq FROM robot_message WHERE robot_id='r1' ORDER BY seq")
        ]


def _used_seqs(outbox: Path) -> int:
    with sqlite3.connect(outbox) as connection:
        return int(connection.execute("SELECT next_seq FROM counter").fetchone()[0])


def test_kill_9_of_the_hub_mid_ingest_loses_nothing_acknowledged(
    processes: Processes, tmp_path: Path
) -> None:
    hub_port, zenoh = free_port(), free_port()
    db, endpoint = tmp_path / "hub.db", f'["tcp/127.0.0.1:{zenoh}"]'
    hub_env = {
        "DATABASE_URL": f"sqlite:///{db}",
        "ARTEMIS_ZENOH__LISTEN": endpoint,
        "ARTEMIS_TOKENS": TOKENS,
        "ARTEMIS_TRIAGE_URL": f"http://127.0.0.1:{free_port()}",
    }
    hub = processes.start("hub", "artemis-hub", ["--port", str(hub_port)], hub_env)
    stats_url = f"http://127.0.0.1:{hub_port}/api/v1/hub/stats"
    wait_until(lambda: get_json(f"http://127.0.0.1:{hub_port}/healthz"), 30, "the hub to start")
    generate_scene(seed=4, victims=25, rubble=0).save(tmp_path / "scene.json")
    robot = processes.start(
        "robot",
        "artemis-robot",
        [
            "--robot-id",
            "r1",
            "--scene",
            str(tmp_path / "scene.json"),
            "--state-dir",
            str(tmp_path),
            "--time-scale",
            "40",
            "--exit-when-done",
        ],
        {
            "ARTEMIS_ROBOT_ZENOH__CONNECT": endpoint,
            "ARTEMIS_ROBOT_RESEND_AFTER_S": "0.5",
            "ARTEMIS_ROBOT_RESEND_MAX_S": "1.0",
            "ARTEMIS_ROBOT_STATUS_PERIOD_S": "0.2",
        },
    )
    wait_until(
        lambda: get_json(stats_url, token=ADMIN)["ingest"]["stored"] >= 30, 30, "ingest to be under way"
    )
    os.kill(hub.pid, signal.SIGKILL)
    hub.wait(timeout=10)
    stored_at_crash = len(_stored_seqs(db))
    time.sleep(1.0)  # the robot keeps working and queueing while the hub is down
    processes.start("hub-restarted", "artemis-hub", ["--port", str(hub_port)], hub_env)
    assert robot.wait(timeout=90) == 0, "the robot exits only when every message is acknowledged"
    seqs = _stored_seqs(db)
    assert stored_at_crash > 0 and len(seqs) > stored_at_crash
    assert seqs == list(
        range(_used_seqs(tmp_path / "demo" / "r1.outbox.sqlite"))
    )  # all of them, each exactly once
