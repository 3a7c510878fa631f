"""Hub ingest: sustained messages/s into SQLite and PostgreSQL from N robots over Zenoh (loopback),
versus the naive one-commit-per-message path in the same run; and robot-publish -> websocket
delivery latency with 20 robots reporting.

Each case starts a real `artemis-hub` process, publishes a bounded number of real contract messages
from N Zenoh sessions (one per robot), and times from the first publish until the hub has
acknowledged them all: a HubAck goes out only after the commit that stored a message, so the last
ack is the moment the last message was durably stored, seen from the robots' side as a real robot
sees it. The messages are built and encoded before the clock starts (a robot encodes its own on
its own CPU; here the robots share the hub's cores), and the sessions have met the hub by then.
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

from artemis_shared.keys import encode_message, hub_ack_key, key_for
from artemis_shared.messages import (
    HubAck,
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
    def __init__(self, database_url: str, batch_max: int | None, log: Path) -> None:
        """batch_max None: the hub's default."""
        self.port, self.zenoh_port = _free_port(), _free_port()
        env = {
            **os.environ,
            "DATABASE_URL": database_url,
            "ARTEMIS_TOKENS": f"admin:bench:{ADMIN}",
            "ARTEMIS_ZENOH__LISTEN": f'["tcp/127.0.0.1:{self.zenoh_port}"]',
            "ARTEMIS_INCIDENT_ID": "bench",
            "ARTEMIS_TRIAGE_URL": f"http://127.0.0.1:{_free_port()}",
        }
        if batch_max is not None:
            env["ARTEMIS_INGEST_BATCH_MAX"] = str(batch_max)
        self.process = subprocess.Popen(
            [str(BIN / "artemis-hub"), "--port", str(self.port)],
            env=env,
            stdout=log.open("wb"),
            stderr=subprocess.STDOUT,
        )
        self._wait(lambda: _get(self.url("/healthz")), 30)

    def url(self, path: str) -> str:
        return f"http://127.0.0.1:{self.port}{path}"

    def stats(self) -> dict[str, Any]:
        return dict(_get(self.url("/api/v1/hub/stats"))["ingest"])

    def stored(self) -> int:
        return int(self.stats()["stored"])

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


class Robot:
    """One robot's Zenoh session, its messages (encoded up front) and the seqs the hub has acked."""

    def __init__(self, zenoh_port: int, robot_id: str, count: int) -> None:
        self.payloads = [
            (key_for(m), encode_message(m)) for m in (_message(robot_id, s) for s in range(count))
        ]
        self.acked: set[int] = set()
        self.done = threading.Event()
        self.done_at = 0.0
        self._lock = threading.Lock()
        self.session = open_session(ZenohSettings(connect=[f"tcp/127.0.0.1:{zenoh_port}"]))
        self._acks: Any = self.session.declare_subscriber(hub_ack_key("bench", robot_id), self._on_ack)

    def wait_until_heard(self, timeout_s: float = 30) -> None:
        """Until the hub's subscriber is known to this session for every key this robot uses, so
        no message is put while there is nowhere to route it (Zenoh would drop it unseen)."""
        publishers: list[Any] = [self.session.declare_publisher(k) for k in {k for k, _p in self.payloads}]
        deadline = time.monotonic() + timeout_s
        try:
            while not all(p.matching_status for p in publishers):
                if time.monotonic() > deadline:
                    raise TimeoutError("the hub's subscriber never reached a robot session")
                time.sleep(0.01)
        finally:
            for publisher in publishers:
                publisher.undeclare()

    def _on_ack(self, sample: Any) -> None:
        seqs = HubAck.model_validate_json(sample.payload.to_bytes()).seqs
        with self._lock:
            self.acked.update(seqs)
            if len(self.acked) == len(self.payloads) and not self.done.is_set():
                self.done_at = time.perf_counter()
                self.done.set()

    def publish(self, go: threading.Event) -> None:
        go.wait()
        for key, payload in self.payloads:
            self.session.put(key, payload, congestion_control=zenoh.CongestionControl.BLOCK)

    def close(self) -> None:
        self._acks.undeclare()
        close_session(self.session)


def _wait_for_acks(hub: Hub, robots: list[Robot], total: int, timeout_s: float) -> None:
    """Until every message is acked; fails loudly (never a made-up figure) if the hub stored them
    all but some acks never came (acks are sent without blocking, so Zenoh may drop one)."""
    deadline, all_stored_at = time.monotonic() + timeout_s, None
    while not all(r.done.wait(timeout=1.0) for r in robots):
        if time.monotonic() > deadline:
            raise TimeoutError(f"hub stored {hub.stored()} of {total} in {timeout_s} s: {hub.stats()}")
        if all_stored_at is None and hub.stored() >= total:
            all_stored_at = time.monotonic()
        if all_stored_at is not None and time.monotonic() - all_stored_at > 5:
            missing = total - sum(len(r.acked) for r in robots)
            raise RuntimeError(f"all {total} stored but {missing} acks never arrived: {hub.stats()}")


def ingest_rate(
    database_url: str, robots: int, per_robot: int, batch_max: int | None, log: Path
) -> dict[str, Any]:
    hub = Hub(database_url, batch_max, log)
    fleet: list[Robot] = []
    try:
        total = robots * per_robot
        fleet = [Robot(hub.zenoh_port, f"r{i}", per_robot) for i in range(robots)]
        for robot in fleet:
            robot.wait_until_heard()
        time.sleep(0.5)  # and the hub learns the robots' ack subscribers
        go = threading.Event()
        threads = [threading.Thread(target=robot.publish, args=(go,)) for robot in fleet]
        for thread in threads:
            thread.start()
        started = time.perf_counter()
        go.set()
        _wait_for_acks(hub, fleet, total, timeout_s=240)
        elapsed = max(robot.done_at for robot in fleet) - started
        if hub.stored() != total:
            raise RuntimeError(f"hub reports {hub.stored()} stored, {total} sent")
        for thread in threads:
            thread.join()
        return {
            "messages": total,
            "robots": robots,
            "seconds": round(elapsed, 2),
            "msgs_per_s": round(total / elapsed),
        }
    finally:
        for robot in fleet:
            robot.close()
        hub.stop()


def ws_latency(database_url: str, robots: int, rate_hz: float, seconds: float, log: Path) -> dict[str, Any]:
    """Status messages at rate_hz per robot; latency from created_at to arrival on the websocket."""
    hub = Hub(database_url, None, log)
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
        for label, batch_max, per_robot in (("batched", None, 1000), ("naive_commit_per_message", 1, 150)):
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
