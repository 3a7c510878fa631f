"""Two hubs, one PostgreSQL, one Zenoh network: each robot message is stored exactly once whichever
hub got it, and each hub's websocket clients see every change (the events live in the shared database)."""

import json
import sqlite3
import threading
import uuid
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import psycopg
import pytest
from helpers.hub import ADMIN, RESPONDER, TOKENS
from helpers.processes import Processes, free_port, get_json, wait_until
from websockets.sync.client import connect

from artemis_sim.scene import generate_scene

pytestmark = [pytest.mark.e2e, pytest.mark.postgres, pytest.mark.timeout(120)]
PG_ADMIN = "postgresql://postgres@127.0.0.1:5432/postgres"


@pytest.fixture
def shared_database() -> Iterator[str]:
    name = f"artemis_two_hubs_{uuid.uuid4().hex[:8]}"
    with psycopg.connect(PG_ADMIN, autocommit=True) as admin:
        admin.execute(f'CREATE DATABASE "{name}"')
    yield f"postgresql+psycopg://postgres@127.0.0.1:5432/{name}"
    with psycopg.connect(PG_ADMIN, autocommit=True) as admin:
        admin.execute(f'DROP DATABASE IF EXISTS "{name}" WITH (FORCE)')


def _collect(port: int, seen: list[dict[str, Any]], stop: threading.Event) -> None:
    with connect(f"ws://127.0.0.1:{port}/api/v1/stream?after=0&token={RESPONDER}") as ws:
        while not stop.is_set():
            try:
                seen.append(json.loads(ws.recv(timeout=0.5)))
            except TimeoutError:
                continue


def test_two_hubs_store_once_and_both_stream_everything(
    processes: Processes, tmp_path: Path, shared_database: str
) -> None:
    ports, zenoh = [free_port(), free_port()], [free_port(), free_port()]
    for index in (0, 1):
        processes.start(
            f"hub-{index}",
            "artemis-hub",
            ["--port", str(ports[index])],
            {
                "DATABASE_URL": shared_database,
                "ARTEMIS_TOKENS": TOKENS,
                "ARTEMIS_HUB_ID": f"hub-{index}",
                "ARTEMIS_ZENOH__LISTEN": f'["tcp/127.0.0.1:{zenoh[index]}"]',
                "ARTEMIS_ZENOH__CONNECT": f'["tcp/127.0.0.1:{zenoh[0]}"]' if index else "[]",
                "ARTEMIS_TRIAGE_URL": f"http://127.0.0.1:{free_port()}",
            },
        )
        wait_until(lambda i=index: get_json(f"http://127.0.0.1:{ports[i]}/healthz"), 40, f"hub {index}")
    seen: list[list[dict[str, Any]]] = [[], []]
    stop = threading.Event()
    listeners = [threading.Thread(target=_collect, args=(ports[i], seen[i], stop)) for i in (0, 1)]
    for listener in listeners:
        listener.start()
    generate_scene(seed=2, victims=3, width_m=15, height_m=15, rubble=0).save(tmp_path / "scene.json")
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
            "20",
            "--exit-when-done",
        ],
        {"ARTEMIS_ROBOT_ZENOH__CONNECT": json.dumps([f"tcp/127.0.0.1:{p}" for p in zenoh])},
    )
    try:
        assert robot.wait(timeout=60) == 0
        wait_until(
            lambda: all(sum(e.get("kind") == "victim" for e in s) >= 3 for s in seen),
            20,
            "both hubs' streams to show the victims",
        )
    finally:
        stop.set()
        for listener in listeners:
            listener.join()
    stored = [get_json(f"http://127.0.0.1:{p}/api/v1/hub/stats", token=ADMIN)["ingest"] for p in ports]
    with psycopg.connect(shared_database.replace("+psycopg", "")) as db:
        rows, distinct = db.execute(
            "SELECT count(*), count(DISTINCT message_id) FROM robot_message"
        ).fetchone()
    with sqlite3.connect(tmp_path / "demo" / "r1.outbox.sqlite") as outbox:
        (sent,) = outbox.execute("SELECT next_seq FROM counter").fetchone()
    assert rows == distinct == sent  # every message the robot sent, once
    assert stored[0]["stored"] + stored[1]["stored"] == sent  # stored by one hub or the other, never both
    assert stored[0]["received"] > 0 and stored[1]["received"] > 0  # both hubs got the traffic
    victim_ids = [{e["payload"]["id"] for e in s if e.get("kind") == "victim"} for s in seen]
    assert victim_ids[0] == victim_ids[1] and len(victim_ids[0]) == 3
