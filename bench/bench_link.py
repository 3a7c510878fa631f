"""Nothing lost over a bad radio link: a 60 s link cut in the middle of a 3-robot run.

Real processes on 127.0.0.1: one ``artemis-hub`` and three ``artemis-robot`` (scripted mission),
the robots reaching the hub's Zenoh port only through a TCP relay in this process, which the
benchmark cuts for 60 s (every connection dropped, new ones refused) and then restores. Figures:
messages the robots created (their seq counters), transmissions the hub received (replays
included), stored (unique rows in its message log), replays it deduplicated, rows stored twice,
messages lost (created but never stored), and how long the outboxes took to drain afterwards.
"""

import contextlib
import json
import os
import socket
import sqlite3
import subprocess
import sys
import tempfile
import threading
import time
import urllib.request
from pathlib import Path
from typing import Any

from artemis_sim.scene import PatientRecord, Scene, generate_scene

BIN = Path(sys.executable).parent
ROBOTS = ("r1", "r2", "r3")
CUT_AT_S, CUT_FOR_S = 15.0, 60.0
ADMIN = "bench-admin-token-0123456789ab"
TOKENS = f"responder:bench:bench-responder-token-0123456789,admin:bench:{ADMIN}"


def _free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])


class LinkRelay:
    """A TCP relay standing for the radio link; ``cut()`` drops it, ``restore()`` brings it back."""

    def __init__(self, listen_port: int, target_port: int) -> None:
        self._target = target_port
        self._server = socket.create_server(("127.0.0.1", listen_port))
        self._up = threading.Event()
        self._up.set()
        self._open: set[socket.socket] = set()
        self._lock = threading.Lock()
        threading.Thread(target=self._accept, daemon=True).start()

    def _accept(self) -> None:
        while True:
            try:
                client, _ = self._server.accept()
            except OSError:
                return
            if not self._up.is_set():
                client.close()
                continue
            try:
                upstream = socket.create_connection(("127.0.0.1", self._target), timeout=2)
            except OSError:
                client.close()
                continue
            with self._lock:
                self._open |= {client, upstream}
            for a, b in ((client, upstream), (upstream, client)):
                threading.Thread(target=self._pump, args=(a, b), daemon=True).start()

    def _pump(self, source: socket.socket, sink: socket.socket) -> None:
        try:
            while chunk := source.recv(65536):
                sink.sendall(chunk)
        except OSError:
            pass
        finally:
            self._drop(source)
            self._drop(sink)

    def _drop(self, sock: socket.socket) -> None:
        with self._lock:
            self._open.discard(sock)
        with contextlib.suppress(OSError):
            sock.shutdown(socket.SHUT_RDWR)
        sock.close()

    def cut(self) -> None:
        self._up.clear()
        with self._lock:
            doomed = list(self._open)
        for sock in doomed:
            self._drop(sock)

    def restore(self) -> None:
        self._up.set()

    def close(self) -> None:
        self.cut()
        self._server.close()


def _get(port: int, path: str, token: str | None = None) -> dict[str, Any]:
    headers = {"Authorization": f"Bearer {token}"} if token else {}
    request = urllib.request.Request(f"http://127.0.0.1:{port}{path}", headers=headers)
    with urllib.request.urlopen(request, timeout=2) as response:
        data: dict[str, Any] = json.load(response)
        return data


def _wait(check: Any, timeout_s: float, what: str) -> None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        try:
            if check():
                return
        except OSError:
            pass
        time.sleep(0.25)
    raise TimeoutError(f"timed out waiting for {what}")


def _stored(db: Path) -> tuple[int, int]:
    """(rows, distinct (robot, seq)) in the hub's message log."""
    with sqlite3.connect(f"file:{db}?mode=ro", uri=True, timeout=5) as conn:
        rows, distinct = conn.execute(
            "SELECT COUNT(*), COUNT(DISTINCT robot_id || ':' || seq) FROM robot_message"
        ).fetchone()
    return int(rows), int(distinct)


def _created(state: Path, robot_id: str) -> tuple[int, int]:
    """(messages created = next seq, still unacknowledged) from a robot's outbox."""
    with sqlite3.connect(state / "demo" / f"{robot_id}.outbox.sqlite", timeout=5) as conn:
        (next_seq,) = conn.execute("SELECT next_seq FROM counter").fetchone()
        (pending,) = conn.execute("SELECT COUNT(*) FROM outbox").fetchone()
    return int(next_seq), int(pending)


def _scene(path: Path) -> Path:
    scene = generate_scene(seed=5, victims=6, width_m=30, height_m=30, rubble=0)
    record = PatientRecord(source="bench", acuity=3, age_years=50, heart_rate_bpm=95, resp_rate_per_min=20)
    victims = [v.model_copy(update={"record": record}) for v in scene.victims]
    Scene.model_validate({**scene.model_dump(), "victims": victims}).save(path)
    return path


def _start(
    name: str, command: str, args: list[str], env: dict[str, str], logs: Path
) -> subprocess.Popen[bytes]:
    log = (logs / f"{name}.log").open("wb")
    return subprocess.Popen(
        [str(BIN / command), *args], env={**os.environ, **env}, stdout=log, stderr=subprocess.STDOUT, cwd=logs
    )


def _robot_args(robot_id: str, scene: Path, state: Path) -> list[str]:
    args = ["--robot-id", robot_id, "--scene", str(scene), "--state-dir", str(state)]
    return [*args, "--time-scale", "1.5", "--exit-when-done"]


def run() -> dict[str, Any]:
    with tempfile.TemporaryDirectory(prefix="bench-link-") as tmp:
        return _run(Path(tmp))


def _run(tmp: Path) -> dict[str, Any]:
    http, hub_zenoh, relay_port = _free_port(), _free_port(), _free_port()
    db, state, scene = tmp / "hub.db", tmp / "robots", _scene(tmp / "scene.json")
    hub_env = {"DATABASE_URL": f"sqlite:///{db}", "ARTEMIS_ZENOH__LISTEN": f'["tcp/127.0.0.1:{hub_zenoh}"]'}
    hub_env |= {"ARTEMIS_TOKENS": TOKENS, "ARTEMIS_TRIAGE_URL": f"http://127.0.0.1:{_free_port()}"}
    children = [_start("hub", "artemis-hub", ["--port", str(http)], hub_env, tmp)]
    relay = LinkRelay(relay_port, hub_zenoh)
    try:
        _wait(lambda: _get(http, "/healthz"), 30, "the hub")
        robot_env = {"ARTEMIS_ROBOT_ZENOH__CONNECT": f'["tcp/127.0.0.1:{relay_port}"]'}
        # Robots that listen would meet the hub's own endpoint by gossip and go round the cut relay.
        robot_env |= {"ARTEMIS_ROBOT_ZENOH__LISTEN": "[]"}
        robot_env |= {"ARTEMIS_ROBOT_RESEND_MAX_S": "30"}  # the default back-off cap
        robots = [
            _start(rid, "artemis-robot", _robot_args(rid, scene, state), robot_env, tmp) for rid in ROBOTS
        ]
        children += robots
        started = time.monotonic()
        time.sleep(CUT_AT_S)
        relay.cut()
        stored_at_cut = _stored(db)[1]
        time.sleep(CUT_FOR_S)
        stored_at_restore = _stored(db)[1]
        queued_at_restore = sum(_created(state, rid)[1] for rid in ROBOTS)
        relay.restore()
        restored = time.monotonic()
        codes = [robot.wait(timeout=300) for robot in robots]
        drained_s = time.monotonic() - restored
        rows, distinct = _stored(db)
        ingest = _get(http, "/api/v1/hub/stats", ADMIN).get("ingest") or {}
        created = [_created(state, rid) for rid in ROBOTS]
        return {
            "robots": len(ROBOTS),
            "cut_at_s": CUT_AT_S,
            "cut_for_s": CUT_FOR_S,
            "run_s": round(time.monotonic() - started, 1),
            "robot_exit_codes": codes,
            "messages_created": sum(n for n, _ in created),
            "acknowledged": sum(n - pending for n, pending in created),
            "still_unacknowledged": sum(pending for _, pending in created),
            "hub_transmissions_received": ingest.get("received"),
            "hub_replays_deduplicated": ingest.get("duplicates"),
            "stored_at_hub": distinct,
            "stored_twice": rows - distinct,
            "lost": sum(n for n, _ in created) - distinct,
            "stored_during_cut": stored_at_restore - stored_at_cut,
            "queued_in_outboxes_at_restore": queued_at_restore,
            "drain_after_restore_s": round(drained_s, 1),
        }
    finally:
        relay.close()
        for child in children:
            if child.poll() is None:
                child.terminate()
        for child in children:
            try:
                child.wait(timeout=10)
            except subprocess.TimeoutExpired:
                child.kill()
