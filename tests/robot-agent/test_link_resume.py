"""Link and outbox details: the backlog goes out as soon as the hub answers again; the disk bound."""

import sqlite3
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from helpers.processes import wait_until

from artemis_robot.reporting import link as link_module
from artemis_robot.reporting.link import HubLink
from artemis_robot.reporting.outbox import Outbox, OutboxFullError
from artemis_shared.messages import HubAck, RobotStatus


class Sample:
    def __init__(self, data: bytes) -> None:
        self.payload = self
        self._data = data

    def to_bytes(self) -> bytes:
        return self._data


class FakeZenoh:
    """Records puts; lets the test deliver a hub ack. (The real link is covered by test_outbox_e2e.)"""

    def __init__(self) -> None:
        self.puts: list[tuple[str, float]] = []
        self.on_ack: Callable[[Any], None] | None = None

    def declare_subscriber(self, _key: str, callback: Callable[[Any], None]) -> "FakeZenoh":
        self.on_ack = callback
        return self

    def undeclare(self) -> None:
        pass

    def put(self, key: str, _payload: bytes, **_options: Any) -> None:
        self.puts.append((key, time.time()))

    def ack(self, seqs: list[int]) -> None:
        assert self.on_ack is not None
        self.on_ack(Sample(HubAck(robot_id="r1", seqs=seqs, hub_id="hub-1").model_dump_json().encode()))


def test_resend_all_makes_waiting_messages_due(
    tmp_path: Path, status_factory: Callable[..., RobotStatus]
) -> None:
    outbox = Outbox(tmp_path / "o.sqlite", 100)
    for seq in range(3):
        outbox.put(status_factory(seq))
    outbox.mark_sent([(0, 5000.0), (1, 5000.0), (2, 10.0)])
    assert [p.seq for p in outbox.due(now=100.0)] == [2]
    assert outbox.resend_all(now=100.0) == 2
    assert [p.seq for p in outbox.due(now=100.0)] == [0, 1, 2]
    outbox.close()


def test_an_ack_after_a_silence_sends_the_backlog_before_its_back_off(
    tmp_path: Path, status_factory: Callable[..., RobotStatus]
) -> None:
    zenoh = FakeZenoh()
    outbox = Outbox(tmp_path / "o.sqlite", 100)
    link = HubLink(zenoh, outbox, "inc", "r1", first_retry_s=0.2, max_retry_s=60.0)
    link.start()
    try:
        for seq in range(3):
            link.publish(status_factory(seq))
        wait_until(lambda: len(zenoh.puts) >= 9, 10, "three sends of each message (back-off growing)")
        with sqlite3.connect(tmp_path / "o.sqlite") as db:
            (scheduled,) = db.execute("SELECT next_attempt FROM outbox WHERE seq = 1").fetchone()
        sent_before = len(zenoh.puts)
        zenoh.ack([0])  # the first ack in a while: the link is back
        wait_until(lambda: len(zenoh.puts) >= sent_before + 2, 10, "the backlog to be sent again")
        assert zenoh.puts[sent_before][1] < scheduled, "the backlog waited out its back-off"
        assert outbox.pending_count() == 2 and link.acked == 1
    finally:
        link.stop()
        outbox.close()


def test_a_wall_clock_stepped_back_does_not_hold_the_backlog_back(
    tmp_path: Path, status_factory: Callable[..., RobotStatus], monkeypatch: pytest.MonkeyPatch
) -> None:
    class SteppedClock:
        step_s = 0.0
        monotonic = staticmethod(time.monotonic)

        def time(self) -> float:
            return time.time() - self.step_s

    clock = SteppedClock()
    monkeypatch.setattr(link_module, "time", clock)
    zenoh, outbox = FakeZenoh(), Outbox(tmp_path / "o.sqlite", 100)
    link = HubLink(zenoh, outbox, "inc", "r1", first_retry_s=30.0, max_retry_s=60.0)
    link.start()
    try:
        link.publish(status_factory(0))
        wait_until(lambda: len(zenoh.puts) == 1, 10, "the first send")
        clock.step_s = 3600.0  # NTP steps the clock back an hour: the retry is now 3630 s away
        wait_until(lambda: len(zenoh.puts) >= 2, 10, "the message to be sent again")
    finally:
        link.stop()
        outbox.close()


def test_the_outbox_is_bounded_in_bytes_too(
    tmp_path: Path, status_factory: Callable[..., RobotStatus]
) -> None:
    outbox = Outbox(tmp_path / "o.sqlite", 100_000, max_bytes=64 * 1024)
    with pytest.raises(OutboxFullError, match="bytes"):
        for seq in range(10_000):
            outbox.put(status_factory(seq, last_error="x" * 400))
    kept = outbox.pending_count()
    assert 0 < kept < 10_000 and (tmp_path / "o.sqlite").stat().st_size < 256 * 1024
    outbox.acknowledge(list(range(kept)))
    outbox.put(status_factory(kept, last_error="x" * 400))  # acknowledged rows make room again
    outbox.close()
