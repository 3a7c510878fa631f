"""Zenoh -> database: the hub's ingest loop.

The Zenoh callback only enqueues; one writer thread decodes, stores a batch per commit, and then
publishes a HubAck per robot naming every seq that is now durably stored (new or a replay). A
message dropped because the queue is full, or lost with a failed commit, is simply never acked:
the robot's outbox sends it again. That is the whole delivery guarantee: acked => committed.
"""

import logging
import queue
import threading
import time
from collections import defaultdict
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from pydantic import ValidationError
from sqlalchemy.orm import Session, sessionmaker

from artemis_hub.database.core import transaction
from artemis_hub.ingest.service import MergePolicy, store_batch
from artemis_hub.robot.orders import OrderSender
from artemis_hub.robot.service import ordered_robots
from artemis_shared.keys import all_robots, decode_message, hub_ack_key
from artemis_shared.messages import HubAck, RobotMessage

log = logging.getLogger(__name__)


@dataclass
class IngestStats:
    received: int = 0
    stored: int = 0
    duplicates: int = 0
    rejected: int = 0
    dropped: int = 0
    failed_commits: int = 0
    failed_batches: int = 0
    batches: int = 0
    last_rejection: str | None = None
    lock: threading.Lock = field(default_factory=threading.Lock, repr=False)

    def snapshot(self) -> dict[str, Any]:
        with self.lock:
            return {k: v for k, v in vars(self).items() if k != "lock"}


class IngestWorker:
    def __init__(
        self,
        session: Any,
        factory: sessionmaker[Session],
        incident_id: str,
        hub_id: str,
        *,
        batch_max: int,
        batch_wait_s: float,
        policy: MergePolicy,
        on_stored: Callable[[Sequence[RobotMessage]], None] | None = None,
        queue_max: int = 50_000,
    ) -> None:
        self._zenoh = session
        self.orders = OrderSender(session)
        self._factory = factory
        self._incident_id = incident_id
        self._hub_id = hub_id
        self._batch_max = batch_max
        self._batch_wait_s = batch_wait_s
        self._on_stored = on_stored
        self._policy = policy
        self._queue: queue.Queue[tuple[str, bytes]] = queue.Queue(maxsize=queue_max)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="ingest-writer", daemon=True)
        self._subscriber: Any = None
        self.stats = IngestStats()

    def start(self) -> None:
        self._thread.start()
        self._subscriber = self._zenoh.declare_subscriber(all_robots(self._incident_id), self._enqueue)

    def stop(self) -> None:
        if self._subscriber is not None:
            self._subscriber.undeclare()
        self._stop.set()
        self._thread.join(timeout=10)

    def _enqueue(self, sample: Any) -> None:
        try:
            self._queue.put_nowait((str(sample.key_expr), sample.payload.to_bytes()))
        except queue.Full:
            with self.stats.lock:
                self.stats.dropped += 1  # never acked, so the robot resends it

    def _run(self) -> None:
        while not self._stop.is_set():
            raw = self._gather()
            if raw:
                self._process_guarded(raw)

    def _process_guarded(self, raw: Sequence[tuple[str, bytes]]) -> None:
        """One batch's unforeseen error must not end the only writer thread: ingest would stop for good."""
        try:
            self._process(raw)
        except Exception:
            # whatever was not committed was not acked either, so its robots send it again
            log.exception("ingest batch of %d messages failed; the writer goes on", len(raw))
            with self.stats.lock:
                self.stats.failed_batches += 1

    def _gather(self) -> list[tuple[str, bytes]]:
        try:
            batch = [self._queue.get(timeout=0.2)]
        except queue.Empty:
            return []
        deadline = time.monotonic() + self._batch_wait_s
        while len(batch) < self._batch_max:
            remaining = deadline - time.monotonic()
            try:
                batch.append(
                    self._queue.get(timeout=max(remaining, 0)) if remaining > 0 else self._queue.get_nowait()
                )
            except queue.Empty:
                break
        return batch

    def _process(self, raw: Sequence[tuple[str, bytes]]) -> None:
        messages: list[RobotMessage] = []
        sent: dict[str, str] = {}  # message_id -> the JSON text, logged as it arrived
        for key, payload in raw:
            if (decoded := self._decode(key, payload)) is not None:
                messages.append(decoded[0])
                sent.setdefault(decoded[0].message_id, decoded[1])
        with self.stats.lock:
            self.stats.received += len(raw)
        if not messages:
            return
        try:
            self._commit(messages, sent)
        except Exception:
            log.exception("batch commit failed; storing its %d messages one by one", len(messages))
            for message in messages:
                self._commit_alone(message, sent)

    def _decode(self, key: str, payload: bytes) -> tuple[RobotMessage, str] | None:
        try:
            return decode_message(key, payload), payload.decode()
        except (ValidationError, ValueError) as exc:
            log.warning("rejected message on %s: %s", key, exc)
            self._count_rejection(key, exc)
            return None
        except Exception as exc:  # a contract bug: refuse this message alone, not its whole batch
            log.exception("unexpected error decoding a message on %s", key)
            self._count_rejection(key, exc)
            return None

    def _count_rejection(self, key: str, exc: Exception) -> None:
        with self.stats.lock:
            self.stats.rejected += 1
            self.stats.last_rejection = f"{key}: {str(exc)[:300]}"

    def _commit(self, messages: Sequence[RobotMessage], sent: Mapping[str, str]) -> None:
        with transaction(self._factory) as session:
            fresh = store_batch(session, self._incident_id, messages, self._policy, sent)
        with self.stats.lock:
            self.stats.batches += 1
            self.stats.stored += len(fresh)
            self.stats.duplicates += len(messages) - len(fresh)
        ours = [m for m in messages if m.incident_id == self._incident_id]
        self._ack(ours)
        self._resend_orders(ours)
        if fresh and self._on_stored is not None:
            self._on_stored(fresh)

    def _commit_alone(self, message: RobotMessage, sent: Mapping[str, str]) -> None:
        try:
            self._commit([message], sent)
        except Exception:
            log.exception("could not store %s; it stays unacknowledged", message.message_id)
            with self.stats.lock:
                self.stats.failed_commits += 1

    def _resend_orders(self, messages: Sequence[RobotMessage]) -> None:
        """A robot that sends a status hears its standing order again (see robot/orders.py)."""
        reporting = {m.robot_id for m in messages if m.kind == "status"}
        if not reporting:
            return
        try:
            with self._factory() as session:
                standing = ordered_robots(session, self._incident_id, reporting)
        except Exception:  # the batch is stored and acked: the next status tries again
            log.exception("could not read the standing orders of %s", sorted(reporting))
            return
        for order in standing:
            self.orders.send(order)

    def _ack(self, messages: Sequence[RobotMessage]) -> None:
        by_robot: dict[str, list[int]] = defaultdict(list)
        for message in messages:
            by_robot[message.robot_id].append(message.seq)
        for robot_id, seqs in by_robot.items():
            ack = HubAck(robot_id=robot_id, seqs=sorted(set(seqs)), hub_id=self._hub_id)
            self._zenoh.put(hub_ack_key(self._incident_id, robot_id), ack.model_dump_json())
