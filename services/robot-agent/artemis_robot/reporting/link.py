"""The robot's link to the hub: send what is due from the outbox, drop what the hub acknowledges."""

import logging
import threading
import time
from typing import Any

import zenoh
from pydantic import ValidationError

from artemis_robot.reporting.outbox import Outbox, Pending
from artemis_shared.keys import hub_ack_key
from artemis_shared.messages import HubAck, RobotMessage

log = logging.getLogger(__name__)


CLOCK_STEP_S = 1.0  # the wall clock moving back against the monotonic one by more than this is a step


def retry_delay(attempts: int, first_s: float, cap_s: float) -> float:
    """Exponential back-off: first_s, 2*first_s, 4*first_s ... capped at cap_s."""
    return float(min(first_s * 2 ** min(attempts, 30), cap_s))


class HubLink:
    def __init__(
        self,
        session: Any,
        outbox: Outbox,
        incident_id: str,
        robot_id: str,
        *,
        first_retry_s: float,
        max_retry_s: float,
    ) -> None:
        self._zenoh = session
        self._outbox = outbox
        self._incident_id = incident_id
        self._robot_id = robot_id
        self._first_retry_s = first_retry_s
        self._max_retry_s = max_retry_s
        self._wake = threading.Event()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="hub-link", daemon=True)
        self._subscriber: Any = None
        self._last_ack = time.monotonic()
        self.acked = 0
        self.transmissions = 0  # puts on the wire, resends included

    def start(self) -> None:
        self._subscriber = self._zenoh.declare_subscriber(
            hub_ack_key(self._incident_id, self._robot_id), self._on_ack
        )
        self._thread.start()

    def publish(self, message: RobotMessage) -> None:
        """Durably queue the message (it is on disk when this returns) and send it soon."""
        self._outbox.put(message)
        self._wake.set()

    def stop(self) -> None:
        self._stop.set()
        self._wake.set()
        self._thread.join(timeout=5)
        if self._subscriber is not None:
            self._subscriber.undeclare()

    def _on_ack(self, sample: Any) -> None:
        try:
            ack = HubAck.model_validate_json(sample.payload.to_bytes())
        except ValidationError as exc:
            log.warning("ignored a malformed hub ack: %s", exc)
            return
        if ack.robot_id != self._robot_id:
            return
        self._outbox.acknowledge(ack.seqs)
        self.acked += len(ack.seqs)
        now = time.monotonic()
        # The hub answers again after a silence: the link is back. Send the backlog now instead of
        # waiting out each message's back-off (up to max_retry_s).
        link_was_silent = now - self._last_ack > 2 * self._first_retry_s
        if link_was_silent and self._outbox.resend_all(time.time()):
            self._wake.set()
        self._last_ack = now

    def _run(self) -> None:
        wall_ahead = time.time() - time.monotonic()
        while not self._stop.is_set():
            wall_ahead = self._after_a_clock_step(wall_ahead)
            due = self._outbox.due(time.time())
            if due:
                self._send(due)
            self._wake.wait(timeout=0.2)
            self._wake.clear()

    def _after_a_clock_step(self, wall_ahead_before: float) -> float:
        """Retries are dated by the wall clock, since the outbox keeps them across restarts; a clock
        stepped back (NTP on a Go1, which keeps no time while off) held every retry back by the step."""
        wall_ahead = time.time() - time.monotonic()
        if wall_ahead < wall_ahead_before - CLOCK_STEP_S:
            log.warning(
                "the wall clock stepped back %.0f s: resending the backlog now",
                wall_ahead_before - wall_ahead,
            )
            if self._outbox.resend_all(time.time()):
                self._wake.set()
        return wall_ahead

    def _send(self, due: list[Pending]) -> None:
        now = time.time()
        for item in due:
            self._zenoh.put(item.key, item.payload, congestion_control=zenoh.CongestionControl.BLOCK)
        self.transmissions += len(due)
        self._outbox.mark_sent(
            [(p.seq, now + retry_delay(p.attempts, self._first_retry_s, self._max_retry_s)) for p in due]
        )
