"""The ingest loop over real Zenoh on loopback: bad messages counted and skipped, acks after commit."""

import json
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest
from helpers.hub import detection, vitals
from helpers.processes import free_port
from sqlalchemy import func, select
from sqlalchemy.orm import Session, sessionmaker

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


def _meet(robot_side: Any, hub_side: Any) -> None:
    """Until each side knows of the other's subscriber: a put before that reaches nobody (no error)."""
    to_hub = robot_side.declare_publisher(robot_key("inc", "r1", "detection"))
    to_robot = hub_side.declare_publisher(hub_ack_key("inc", "r1"))
    try:

        def met() -> bool:
            return bool(to_hub.matching_status.matching and to_robot.matching_status.matching)

        _wait(met, timeout_s=30)
        assert met(), "the robot's and the hub's Zenoh sessions never met on loopback"
    finally:
        to_hub.undeclare()
        to_robot.undeclare()


@dataclass(frozen=True)
class Rig:
    factory: sessionmaker[Session]
    worker: IngestWorker
    robot_side: Any
    acks: list[dict[str, Any]]  # the hub's acks to robot r1, as received


@contextmanager
def hub_and_robot(tmp_path: Path) -> Iterator[Rig]:
    """A hub's ingest worker and a robot's Zenoh session, met on loopback; both closed after."""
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
    listener = robot_side.declare_subscriber(
        hub_ack_key("inc", "r1"), lambda sample: acks.append(json.loads(sample.payload.to_bytes()))
    )
    worker.start()
    try:
        _meet(robot_side, hub_side)
        yield Rig(factory, worker, robot_side, acks)
    finally:
        worker.stop()
        listener.undeclare()
        close_session(robot_side)
        close_session(hub_side)


def test_bad_messages_are_counted_and_never_stop_the_good_ones(tmp_path: Path) -> None:
    with hub_and_robot(tmp_path) as rig:
        good = [detection("r1", "a", 1, 3, 3), vitals("r1", "a", 2, heart_rate_bpm=88)]
        rig.robot_side.put(robot_key("inc", "r1", "vitals"), b"{not json")
        rig.robot_side.put(robot_key("inc", "r1", "vitals"), b'{"kind": "vitals", "spo2_pct": 140}')
        overflow = json.loads(encode_message(detection("r1", "z", 9, 3, 3)))
        overflow["created_at"] = "9999-12-31T23:59:59-01:00"  # past datetime.max once in UTC
        rig.robot_side.put(robot_key("inc", "r1", "detection"), json.dumps(overflow).encode())
        rig.robot_side.put(
            robot_key("inc", "r2", "detection"), encode_message(good[0])
        )  # wrong robot for the key
        for message in good:
            rig.robot_side.put(key_for(message), encode_message(message))
        stats = rig.worker.stats.snapshot
        _wait(lambda: stats()["stored"] == 2 and stats()["rejected"] == 4)
        _wait(lambda: sorted(seq for ack in rig.acks for seq in ack["seqs"]) == [1, 2], timeout_s=5)
    assert (stats()["stored"], stats()["rejected"]) == (2, 4)
    assert sorted(seq for ack in rig.acks for seq in ack["seqs"]) == [1, 2]
    with rig.factory() as session:
        assert session.scalar(select(func.count()).select_from(RobotMessageRecord)) == 2


def test_an_unforeseen_error_on_one_message_is_logged_and_the_writer_goes_on(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, caplog: pytest.LogCaptureFixture
) -> None:
    def decode(key: str, payload: bytes) -> RobotMessage:
        if b'"seq":1,' in payload:  # stands for any bug the contract may yet hide
            raise OverflowError("date value out of range")
        return decode_message(key, payload)

    monkeypatch.setattr("artemis_hub.ingest.worker.decode_message", decode)
    with hub_and_robot(tmp_path) as rig:
        bad, good = detection("r1", "a", 1, 3, 3), detection("r1", "b", 2, 30, 30)
        rig.robot_side.put(key_for(bad), encode_message(bad))
        _wait(lambda: rig.worker.stats.snapshot()["rejected"] == 1, timeout_s=5)
        rig.robot_side.put(key_for(good), encode_message(good))
        _wait(lambda: [seq for ack in rig.acks for seq in ack["seqs"]] == [2], timeout_s=5)
    # the message that failed is never acknowledged: its robot sends it again
    assert [seq for ack in rig.acks for seq in ack["seqs"]] == [2]
    assert rig.worker.stats.snapshot()["stored"] == 1
    assert any(r.exc_info and r.exc_info[0] is OverflowError for r in caplog.records)  # with its traceback
