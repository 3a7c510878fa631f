"""The ingest loop over real Zenoh on loopback: bad messages counted and skipped, acks after commit."""

import json
import threading
import time
from pathlib import Path
from typing import Any

import pytest
from helpers.hub import detection, vitals
from helpers.processes import free_port
from sqlalchemy import func, select

from artemis_hub.database.core import make_engine, make_session_factory
from artemis_hub.database.migrate import upgrade
from artemis_hub.ingest.service import MergePolicy
from artemis_hub.ingest.worker import IngestWorker
from artemis_hub.robot.models import RobotMessageRecord
from artemis_shared.keys import decode_message, encode_message, hub_ack_key, key_for, robot_key
from artemis_shared.messages import RobotMessage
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
        overflow = json.loads(encode_message(detection("r1", "z", 9, 3, 3)))
        overflow["created_at"] = "9999-12-31T23:59:59-01:00"  # past datetime.max once in UTC
        robot_side.put(robot_key("inc", "r1", "detection"), json.dumps(overflow).encode())
        robot_side.put(
            robot_key("inc", "r2", "detection"), encode_message(good[0])
        )  # wrong robot for the key
        for message in good:
            robot_side.put(key_for(message), encode_message(message))
        _wait(lambda: worker.stats.snapshot()["stored"] == 2 and worker.stats.snapshot()["rejected"] == 4)
        got_ack.wait(5)
    finally:
        worker.stop()
        listener.undeclare()
        close_session(robot_side)
        close_session(hub_side)
    stats = worker.stats.snapshot()
    assert (stats["stored"], stats["rejected"]) == (2, 4)
    assert sorted(seq for ack in acks for seq in ack["seqs"]) == [1, 2]
    with factory() as session:
        assert session.scalar(select(func.count()).select_from(RobotMessageRecord)) == 2


def test_an_unforeseen_error_on_one_message_is_logged_and_the_writer_goes_on(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, caplog: pytest.LogCaptureFixture
) -> None:
    def decode(key: str, payload: bytes) -> RobotMessage:
        if b'"seq":1,' in payload:  # stands for any bug the contract may yet hide
            raise OverflowError("date value out of range")
        return decode_message(key, payload)

    monkeypatch.setattr("artemis_hub.ingest.worker.decode_message", decode)
    engine = make_engine(f"sqlite:///{tmp_path / 'hub.db'}")
    upgrade(engine)
    factory = make_session_factory(engine)
    port = free_port()
    hub_side = open_session(ZenohSettings(listen=[f"tcp/127.0.0.1:{port}"]))
    robot_side = open_session(ZenohSettings(connect=[f"tcp/127.0.0.1:{port}"]))
    worker = IngestWorker(
        hub_side, factory, "inc", "hub-t", batch_max=100, batch_wait_s=0.01, policy=MergePolicy()
    )
    acks: list[int] = []
    listener = robot_side.declare_subscriber(
        hub_ack_key("inc", "r1"), lambda sample: acks.extend(json.loads(sample.payload.to_bytes())["seqs"])
    )
    worker.start()
    try:
        time.sleep(0.5)  # the sessions meet
        bad, good = detection("r1", "a", 1, 3, 3), detection("r1", "b", 2, 30, 30)
        robot_side.put(key_for(bad), encode_message(bad))
        _wait(lambda: worker.stats.snapshot()["rejected"] == 1, timeout_s=5)
        robot_side.put(key_for(good), encode_message(good))
        _wait(lambda: acks == [2], timeout_s=5)
    finally:
        worker.stop()
        listener.undeclare()
        close_session(robot_side)
        close_session(hub_side)
    assert acks == [2]  # the message that failed is never acknowledged: its robot sends it again
    assert worker.stats.snapshot()["stored"] == 1
    assert any(r.exc_info and r.exc_info[0] is OverflowError for r in caplog.records)  # with its traceback
