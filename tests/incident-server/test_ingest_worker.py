"""The ingest loop over real Zenoh on loopback: bad messages counted and skipped, acks after commit."""

import json
import threading
import time
from pathlib import Path
from typing import Any

from helpers.hub import detection, vitals
from helpers.processes import free_port
from sqlalchemy import func, select

from artemis_hub.database.core import make_engine, make_session_factory
from artemis_hub.database.migrate import upgrade
from artemis_hub.ingest.service import MergePolicy
from artemis_hub.ingest.worker import IngestWorker
from artemis_hub.robot.models import RobotMessageRecord
from artemis_shared.keys import encode_message, hub_ack_key, key_for, robot_key
from artemis_shared.zenoh_session import ZenohSettings, close_session, open_session


def _wait(check: Any, timeout_s: float = 10.0) -> None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline and not check():
        time.sleep(0.05)


def test_bad_messages_are_counted_and_never_stop_the_good_ones(tmp_path: Path) -> None:
    engine = make_engine(f"sqlite:///{tmp_path / 'hub.db'}")
    upgrade(engine)
    factory = make_session_factory(engine)
    port = free_port()
    hub_side = open_session(ZenohSettings(listen=[f"tcp/127.0.0.1:{port}"]))
    robot_side = open_session(ZenohSettings(connect=[f"tcp/127.0.0.1:{port}"]))
    worker = IngestWorker(
        hub_side, factory, "inc", "hub-t", batch_max=100, batch_wait_s=0.01, policy=MergePolicy()
    )
    acks: list[dict[str, Any]] = []
    got_ack = threading.Event()

    def on_ack(sample: Any) -> None:
        acks.append(json.loads(sample.payload.to_bytes()))
        got_ack.set()

    listener = robot_side.declare_subscriber(hub_ack_key("inc", "r1"), on_ack)
    worker.start()
    try:
        time.sleep(0.5)  # the sessions meet
        good = [detection("r1", "a", 1, 3, 3), vitals("r1", "a", 2, heart_rate_bpm=88)]
        robot_side.put(robot_key("inc", "r1", "vitals"), b"{not json")
        robot_side.put(robot_key("inc", "r1", "vitals"), b'{"kind": "vitals", "spo2_pct": 140}')
        robot_side.put(
            robot_key("inc", "r2", "detection"), encode_message(good[0])
        )  # wrong robot for the key
        for message in good:
            robot_side.put(key_for(message), encode_message(message))
        _wait(lambda: worker.stats.snapshot()["stored"] == 2 and worker.stats.snapshot()["rejected"] == 3)
        got_ack.wait(5)
    finally:
        worker.stop()
        listener.undeclare()
        close_session(robot_side)
        close_session(hub_side)
    stats = worker.stats.snapshot()
    assert (stats["stored"], stats["rejected"]) == (2, 3)
    assert sorted(seq for ack in acks for seq in ack["seqs"]) == [1, 2]
    with factory() as session:
        assert session.scalar(select(func.count()).select_from(RobotMessageRecord)) == 2
