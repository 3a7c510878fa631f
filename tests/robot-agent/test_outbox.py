"""The outbox keeps every message until acknowledged, across restarts, within its bound."""

import threading
from collections.abc import Callable
from pathlib import Path

import pytest

from artemis_robot.reporting.connection import flush_pending
from artemis_robot.reporting.link import retry_delay
from artemis_robot.reporting.outbox import Outbox, OutboxFullError
from artemis_shared.keys import decode_message
from artemis_shared.messages import RobotStatus


def test_seqs_stay_monotonic_across_a_restart(tmp_path: Path) -> None:
    first = Outbox(tmp_path / "o.sqlite", 100)
    assert [first.next_seq() for _ in range(3)] == [0, 1, 2]
    first.close()
    again = Outbox(tmp_path / "o.sqlite", 100)
    assert again.next_seq() == 3
    again.close()


def test_messages_survive_a_restart_until_acknowledged(
    tmp_path: Path, status_factory: Callable[..., RobotStatus]
) -> None:
    outbox = Outbox(tmp_path / "o.sqlite", 100)
    messages = [status_factory(seq) for seq in range(4)]
    for message in messages:
        outbox.put(message)
    outbox.close()
    reopened = Outbox(tmp_path / "o.sqlite", 100)
    due = reopened.due(now=float("inf"))
    assert [decode_message(p.key, p.payload) for p in due] == messages
    reopened.acknowledge([0, 2])
    assert [p.seq for p in reopened.due(now=float("inf"))] == [1, 3]
    reopened.close()


def test_a_sent_message_is_not_due_again_before_its_retry_time(
    tmp_path: Path, status_factory: Callable[..., RobotStatus]
) -> None:
    outbox = Outbox(tmp_path / "o.sqlite", 100)
    outbox.put(status_factory(0))
    outbox.mark_sent([(0, 1000.0)])
    assert outbox.due(now=999.0) == []
    (again,) = outbox.due(now=1000.0)
    assert again.attempts == 1
    outbox.close()


def test_the_outbox_is_bounded(tmp_path: Path, status_factory: Callable[..., RobotStatus]) -> None:
    outbox = Outbox(tmp_path / "o.sqlite", 100)
    for seq in range(100):
        outbox.put(status_factory(seq))
    with pytest.raises(OutboxFullError):
        outbox.put(status_factory(100))
    outbox.acknowledge([0])
    outbox.put(status_factory(100))
    assert outbox.pending_count() == 100
    outbox.close()


def test_retry_delay_backs_off_exponentially_to_a_cap() -> None:
    assert [retry_delay(n, 2.0, 30.0) for n in range(6)] == [2.0, 4.0, 8.0, 16.0, 30.0, 30.0]


def test_a_stopping_robot_waits_for_the_hub_to_acknowledge_its_last_messages(
    tmp_path: Path, status_factory: Callable[..., RobotStatus]
) -> None:
    outbox = Outbox(tmp_path / "o.sqlite", 100)
    for seq in range(3):
        outbox.put(status_factory(seq))
    hub = threading.Timer(0.3, outbox.acknowledge, args=([0, 1, 2],))  # the acks arrive while stopping
    hub.start()
    flush_pending(outbox, within_s=30.0)
    assert outbox.pending_count() == 0  # checked before the timer is joined: flush_pending waited for it
    hub.join()
    outbox.close()


def test_a_stopping_robot_keeps_what_the_hub_never_acknowledged(
    tmp_path: Path, status_factory: Callable[..., RobotStatus]
) -> None:
    outbox = Outbox(tmp_path / "o.sqlite", 100)
    outbox.put(status_factory(0))
    flush_pending(outbox, within_s=0.2)  # no hub: gives up after its grace
    outbox.close()
    reopened = Outbox(tmp_path / "o.sqlite", 100)
    assert reopened.pending_count() == 1  # sent at the next start
    reopened.close()
