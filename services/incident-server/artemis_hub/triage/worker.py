"""Background loop that triages victims as reports arrive, and retries those left waiting."""

import logging
import threading
from collections.abc import Callable

from sqlalchemy.orm import Session, sessionmaker

from artemis_hub.triage.client import TriageClient
from artemis_hub.triage.leader import TriageLeadership
from artemis_hub.triage.service import triage_pending

log = logging.getLogger(__name__)


class TriageWorker:
    def __init__(
        self,
        factory: sessionmaker[Session],
        client: TriageClient,
        incident_id: str,
        retry_s: float,
        on_change: Callable[[], None] | None = None,
        leadership: TriageLeadership | None = None,
    ) -> None:
        self._leadership = leadership
        self._on_change = on_change
        self._factory = factory
        self._client = client
        self._incident_id = incident_id
        self._retry_s = retry_s
        self._wake = threading.Event()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="triage-worker", daemon=True)

    def start(self) -> None:
        self._thread.start()

    def poke(self) -> None:
        """New reports were stored: run a pass now instead of at the next retry tick."""
        self._wake.set()

    def stop(self) -> None:
        self._stop.set()
        self._wake.set()
        self._thread.join(timeout=10)
        self._client.close()
        if self._leadership is not None:
            self._leadership.release()

    def _run(self) -> None:
        while not self._stop.is_set():
            down = False
            try:
                if self._leadership is None or self._leadership.held():
                    result = triage_pending(self._factory, self._client, self._incident_id)
                    down = result.down or result.refused
                if self._on_change is not None:
                    self._on_change()
            except Exception:
                log.exception("triage pass failed; retrying in %.1f s", self._retry_s)
            self._pause(down)

    def _pause(self, triage_down: bool) -> None:
        """Until the next pass: a poke (new inputs) or the retry period. While triage-api is down,
        or refused every request of the last pass, only the retry period: a pass then marks every
        changed victim "awaiting triage" anyway, and a fleet's pokes would otherwise retry it at the
        ingest's batch rate."""
        if triage_down:
            self._stop.wait(timeout=self._retry_s)
        else:
            self._wake.wait(timeout=self._retry_s)
        self._wake.clear()
