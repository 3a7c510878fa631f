"""Nothing lost: the robot's outbox across a kill -9 of the robot and an outage of the hub.

Real processes on 127.0.0.1: ``artemis-hub`` on a fresh SQLite database and ``artemis-robot`` on
the scripted mission. What the hub holds is read from its message log (``robot_message``, one row
per message_id, unique), what the robot sent from its own outbox file.
"""

import sqlite3
import subprocess
import time
from pathlib import Path

import pytest
from helpers.hub import TOKENS
from helpers.processes import Processes, free_port, get_json, wait_until

from artemis_sim.scene import PatientRecord, Scene, generate_scene

pytestmark = [pytest.mark.e2e, pytest.mark.timeout(150)]


class Site:
    """One hub and its robot, on free loopback ports, restartable on the same files."""

    def __init__(self, processes: Processes, tmp_path: Path) -> None:
        self.processes, self.tmp = processes, tmp_path
        self.http, zenoh = free_port(), free_port()
        self.endpoint = f'["tcp/127.0.0.1:{zenoh}"]'
        self.db = tmp_path / "hub.db"
        self.scene = _scene(tmp_path / "scene.json")
        self.state = tmp_path / "robot-state"

    def start_hub(self, name: str = "hub") -> subprocess.Popen[bytes]:
        env = {
            "DATABASE_URL": f"sqlite:///{self.db}",
            "ARTEMIS_ZENOH__LISTEN": self.endpoint,
            "ARTEMIS_TRIAGE_URL": f"http://127.0.0.1:{free_port()}",  # none: reports stay unassessed
            "ARTEMIS_TOKENS": TOKENS,
        }
        hub = self.processes.start(name, "artemis-hub", ["--port", str(self.http)], env)
        wait_until(lambda: get_json(f"http://127.0.0.1:{self.http}/healthz"), 30, f"{name} to start")
        return hub

    def start_robot(self, name: str, *, exit_when_done: bool) -> subprocess.Popen[bytes]:
        args = ["--robot-id", "r1", "--scene", str(self.scene), "--state-dir", str(self.state)]
        args += ["--time-scale", "8", *(["--exit-when-done"] if exit_when_done else [])]
        env = {"ARTEMIS_ROBOT_ZENOH__CONNECT": self.endpoint, "ARTEMIS_ROBOT_RESEND_MAX_S": "2"}
        return self.processes.start(name, "artemis-robot", args, env)

    def hub_seqs(self) -> list[int]:
        """Every seq of r1 in the hub's message log, duplicates kept (there must be none)."""
        if not self.db.exists():
            return []
        with sqlite3.connect(f"file:{self.db}?mode=ro", uri=True, timeout=5) as db:
            try:
                rows = db.execute("SELECT seq FROM robot_message WHERE robot_id = 'r1'").fetchall()
            except sqlite3.OperationalError:  # the hub has not created its tables yet
                return []
        return sorted(int(seq) for (seq,) in rows)

    def robot_outbox(self) -> tuple[set[int], int]:
        """(seqs still unacknowledged, next seq) from the robot's outbox file."""
        with sqlite3.connect(self.state / "demo" / "r1.outbox.sqlite", timeout=5) as db:
            pending = {int(s) for (s,) in db.execute("SELECT seq FROM outbox")}
            (next_seq,) = db.execute("SELECT next_seq FROM counter").fetchone()
        return pending, int(next_seq)


def _scene(path: Path) -> Path:
    scene = generate_scene(seed=11, victims=5, width_m=24, height_m=24, rubble=0)
    record = PatientRecord(source="test", acuity=3, age_years=40, heart_rate_bpm=90, resp_rate_per_min=18)
    Scene.model_validate(
        {**scene.model_dump(), "victims": [v.model_copy(update={"record": record}) for v in scene.victims]}
    ).save(path)
    return path


def test_a_robot_killed_mid_run_loses_and_duplicates_nothing(processes: Processes, tmp_path: Path) -> None:
    site = Site(processes, tmp_path)
    site.start_hub()
    first = site.start_robot("robot-1", exit_when_done=False)
    wait_until(lambda: len(site.hub_seqs()) >= 15, 60, "the hub to store 15 messages of the first run")
    first.kill()  # SIGKILL: no clean-up of any kind
    first.wait(timeout=10)
    pending_at_kill, first_run_seqs = site.robot_outbox()

    second = site.start_robot("robot-2", exit_when_done=True)
    assert second.wait(timeout=90) == 0  # it exits only once the hub acknowledged every message
    stored = site.hub_seqs()
    pending_after, total_seqs = site.robot_outbox()

    assert len(stored) == len(set(stored)), "a message was stored twice"
    assert pending_at_kill <= set(stored), "messages waiting in the outbox at the kill were lost"
    assert set(range(first_run_seqs, total_seqs)) <= set(stored), "messages of the restarted run were lost"
    # Only the seq being written at the instant of the kill may never have become a message.
    assert set(range(first_run_seqs)) - set(stored) <= {first_run_seqs - 1}
    assert set(stored) <= set(range(total_seqs)) and not pending_after


def test_a_hub_outage_loses_nothing(processes: Processes, tmp_path: Path) -> None:
    site = Site(processes, tmp_path)
    hub = site.start_hub("hub-1")
    robot = site.start_robot("robot", exit_when_done=True)
    wait_until(lambda: len(site.hub_seqs()) >= 10, 60, "the hub to store 10 messages")
    hub.kill()  # the hub dies mid-ingest; it acknowledges only what it had committed
    hub.wait(timeout=10)
    stored_before = len(site.hub_seqs())
    wait_until(
        lambda: len(site.robot_outbox()[0]) >= 10, 30, "the robot to queue 10 messages during the outage"
    )
    time.sleep(3)  # a longer outage: the robot's resends back off meanwhile
    assert robot.poll() is None, "the robot must not finish while its messages are unacknowledged"

    site.start_hub("hub-2")  # same database, same Zenoh endpoint
    assert robot.wait(timeout=90) == 0
    stored = site.hub_seqs()
    _, total_seqs = site.robot_outbox()
    assert stored == list(range(total_seqs)), "every message exactly once, none missing"
    assert len(stored) > stored_before
