"""The robot's reporting side as one unit: outbox on disk, Zenoh session, link to the hub."""

import logging
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

from artemis_robot.config import RobotSettings
from artemis_robot.reporting.link import HubLink
from artemis_robot.reporting.outbox import Outbox
from artemis_shared.messages import RobotMessage
from artemis_shared.zenoh_session import close_session, open_session

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class Reporting:
    outbox: Outbox
    session: Any  # the Zenoh session the link (and shared coverage) use
    link: HubLink

    def publish(self, message: RobotMessage) -> None:
        self.link.publish(message)

    def next_seq(self) -> int:
        return self.outbox.next_seq()

    def wait_for_acks(self, stop: threading.Event, exit_when_done: bool) -> None:
        """Keep sending until stopped, or (exit_when_done) until the hub has acknowledged everything."""
        while not stop.is_set() and not (exit_when_done and self.outbox.pending_count() == 0):
            stop.wait(0.5)


@contextmanager
def open_reporting(settings: RobotSettings) -> Iterator[Reporting]:
    outbox = Outbox(settings.outbox_path(), settings.outbox_max_messages)
    session = open_session(settings.zenoh)
    link = HubLink(
        session,
        outbox,
        settings.incident_id,
        settings.robot_id,
        first_retry_s=settings.resend_after_s,
        max_retry_s=settings.resend_max_s,
    )
    link.start()
    try:
        yield Reporting(outbox, session, link)
    finally:
        flush_pending(outbox, settings.stop_flush_s)
        log.info(
            "robot %s stopping; %d messages still unacknowledged", settings.robot_id, outbox.pending_count()
        )
        link.stop()
        close_session(session)
        outbox.close()


def flush_pending(outbox: Outbox, within_s: float) -> None:
    """Give the link a moment to deliver the last report (a robot stopped just after an interview):
    what stays unacknowledged is kept in the outbox and sent at the next start."""
    deadline = time.monotonic() + within_s
    while outbox.pending_count() > 0 and time.monotonic() < deadline:
        time.sleep(0.1)
