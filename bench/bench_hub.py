"""Hub ingest: sustained messages/s into SQLite and PostgreSQL from N robots over Zenoh (loopback),
versus the naive one-commit-per-message path in the same run; and robot-publish -> websocket
delivery latency with 20 robots reporting.

Each case starts a real `artemis-hub` process, publishes a bounded number of real contract messages
from N Zenoh sessions (one per robot), and times until the hub has stored them all.
"""

import json
import os
import statistics
import subprocess
import sys
import tempfile
import threading
import time
import urllib.request
import uuid
from pathlib import Path
from typing import Any

import psycopg
import zenoh
from websockets.sync.client import connect

from artemis_shared.keys import encode_message, key_for
from artemis_shared.messages import (
    Measurement,
    Pose2D,
    PoseSample,
    RobotMessage,
    RobotStatus,
    TrackSample,
    VitalsReading,
)
from artemis_shared.timeutil import utc_now
from artemis_shared.zenoh_session import ZenohSettings, close_session, open_session

BIN = Path(sys.executable).parent
ADMIN = "bench-admin-token-0123456789"
PG_ADMIN = os.environ.get("ARTEMIS_TEST_PG_ADMIN", "postgresql://postgres@127.0.0.1:5432/postgres")


def _free_port() -> int:
    import socket

    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])


def _get(url: str) -> Any:
    request = urllib.request.Request(url, headers={"Authorization": f"Bearer {ADMIN}"})
    with urllib.request.urlopen(request, timeout=5) as response:
        return json.load(response)


class Hub:
    def __init__(self, database_url: str, batch_max: int, log: Path) -> None:
        self.port, self.zenoh_port = _free_port(), _free_port()
        env = {
            **os.environ,
            "DATABASE_URL": database_url,
            "ARTEMIS_TOKENS": f"admin:bench:{ADMIN}",
            "ARTEMIS_ZENOH__LISTEN": f'["tcp/127.0.0.1:{self.zenoh_port}"]',
            "ARTEMIS_INCIDENT_ID": "bench",
            "ARTEMIS_INGEST_BATCH_MAX": str(batch_max),
            "ARTEMIS_TRIAGE_URL": f"http://127.0.0.1:{_free_port()}",
        }
        self.process = subprocess.Popen(
            [str(BIN / "artemis-hub"), "--port", str(self.port)],
            env=env,
            stdout=log.open("wb"),
            stderr=subprocess.STDOUT,
        )
        self._wait(lambda: _get(self.url("/healthz")), 30)

    def url(self, path: str) -> str:
        return f"http://127.0.0.1:{self.port}{path}"

    def stored(self) -> int:
        return int(_get(self.url("/api/v1/hub/stats"))["ingest"]["stored"])

    def _wait(self, check: Any, timeout_s: float) -> None:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            try:
                if check():
                    return
            except OSError:
                pass
            time.sleep(0.1)
        raise TimeoutError("hub did not get there in time")

    def stop(self) -> None:
        self.process.terminate()
        self.process.wait(timeout=15)


def _message(robot: str, seq: int) -> RobotMessage:
    ids = {"incident_id": "bench", "robot_id": robot, "seq": seq}
    pose = Pose2D(x_m=seq % 40, y_m=(seq // 40) % 40, yaw_rad=0.0)
    if seq % 5 == 3:
        return TrackSample(**ids, samples=[PoseSample(t=utc_now(), pose=pose)] * 10)
    if seq % 5 == 4:
        return VitalsReading(
            **ids,
            encounter_id=f"{robot}-e{seq // 50}",
            sensor="bench",
            heart_rate_bpm=Measurement(value=60 + seq % 60),
            spo2_pct=Measurement(value=95),
        )
    return RobotStatus(**ids, pose=pose, battery_pct=90, mode="searching")


def _publish(zenoh_port: int, robot: str, count: int) -> None:
    session = open_session(ZenohSettings(connect=[f"tcp/127.0.0.1:{zenoh_port}"]))
    try:
        time.sleep(0.5)  # let the session meet the hub
        for seq in range(count):
            message = _message(robot, seq)
            session.put(
                key_for(message), encode_message(message), congestion_control=zenoh.CongestionControl.BLOCK
            )
    finally:
        close_session(session)


def ingest_rate(database_url: str, robots: int, per_robot: int, batch_max: int, log: Path) -> dict[str, Any]:
    hub = Hub(database_url, batch_max, log)
    try:
        total = robots * per_robot
        threads = [
            threading.Thread(target=_publish, args=(hub.zenoh_port, f"r{i}", per_robot))
            for i in range(robots)
        ]
        started = time.perf_counter()
        for thread in threads:
            thread.start()
        hub._wait(lambda: hub.stored() >= total, timeout_s=240)
        elapsed = time.perf_counter() - started - 0.5  # less the publishers' connection pause
        return {
            "messages": total,
            "robots": robots,
            "seconds": round(elapsed, 2),
            "msgs_per_s": round(total / elapsed),
        }
    finally:
        hub.stop()


def ws_latency(database_url: str, robots: int, rate_hz: float, seconds: float, log: Path) -> dict[str, Any]:
    """Status messages at rate_hz per robot; latency from created_at to arrival on the websocket."""
    hub = Hub(database_url, 500, log)
    latencies: list[float] = []
    stop = threading.Event()

    def listen() -> None:
        with connect(f"ws://127.0.0.1:{hub.port}/api/v1/stream?token={ADMIN}") as ws:
            while not stop.is_set():
                try:
                    event = json.loads(ws.recv(timeout=1))
                except TimeoutError:
                    continue
                if event.get("kind") == "robot":
                    sent = event["payload"]["last_seen_at"]
                    latencies.append(time.time() - _epoch(sent))

    listener = threading.Thread(target=listen)
    listener.start()
    time.sleep(1.0)
    sessions = [
        open_session(ZenohSettings(connect=[f"tcp/127.0.0.1:{hub.zenoh_port}"])) for _ in range(robots)
    ]
    time.sleep(0.5)
    try:
        seq, deadline = 0, time.monotonic() + seconds
        while time.monotonic() < deadline:
            for index, session in enumerate(sessions):
                status = RobotStatus(
                    incident_id="bench",
                    robot_id=f"r{index}",
                    seq=seq,
                    pose=Pose2D(x_m=1, y_m=1, yaw_rad=0),
                    battery_pct=80,
                    mode="searching",
                )
                session.put(key_for(status), encode_message(status))
            seq += 1
            time.sleep(1 / rate_hz)
        time.sleep(1.0)
    finally:
        stop.set()
        listener.join()
        for session in sessions:
            close_session(session)
        hub.stop()
    ordered = sorted(latencies)
    return {
        "robots": robots,
        "rate_hz_per_robot": rate_hz,
        "events": len(ordered),
        "p50_ms": round(statistics.median(ordered) * 1000, 1),
        "p99_ms": round(ordered[int(0.99 * (len(ordered) - 1))] * 1000, 1),
    }


def _epoch(iso: str) -> float:
    from datetime import datetime

    return datetime.fromisoformat(iso.replace("Z", "+00:00")).timestamp()


def _postgres_database() -> tuple[str, str]:
    name = f"artemis_bench_{uuid.uuid4().hex[:8]}"
    with psycopg.connect(PG_ADMIN, autocommit=True) as admin:
        admin.execute(f'CREATE DATABASE "{name}"')
    return name, PG_ADMIN.rsplit("/", 1)[0].replace("postgresql://", "postgresql+psycopg://") + f"/{name}"


def _drop(name: str) -> None:
    with psycopg.connect(PG_ADMIN, autocommit=True) as admin:
        admin.execute(f'DROP DATABASE IF EXISTS "{name}" WITH (FORCE)')


def run() -> dict[str, Any]:
    figures: dict[str, Any] = {}
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        for label, batch_max, per_robot in (("batched", 500, 1000), ("naive_commit_per_message", 1, 150)):
            figures[f"sqlite_{label}"] = ingest_rate(
                f"sqlite:///{work / f'{label}.db'}", 20, per_robot, batch_max, work / f"{label}.log"
            )
            name, url = _postgres_database()
            try:
                figures[f"postgres_{label}"] = ingest_rate(
                    url, 20, per_robot, batch_max, work / f"pg-{label}.log"
                )
            finally:
                _drop(name)
        figures["websocket_latency_sqlite"] = ws_latency(
            f"sqlite:///{work / 'ws.db'}", 20, 5.0, 10.0, work / "ws.log"
        )
    figures["sqlite_batched_vs_naive"] = round(
        figures["sqlite_batched"]["msgs_per_s"] / figures["sqlite_naive_commit_per_message"]["msgs_per_s"], 1
    )
    figures["postgres_batched_vs_naive"] = round(
        figures["postgres_batched"]["msgs_per_s"]
        / figures["postgres_naive_commit_per_message"]["msgs_per_s"],
        1,
    )
    return figures
