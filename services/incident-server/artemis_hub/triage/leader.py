"""With several hubs on one PostgreSQL, one of them at a time asks triage-api (no duplicate answers).

The leader holds a session-level advisory lock on a connection of its own; if that hub dies, its
connection closes, the lock is released and another hub's worker takes over at its next pass. On
SQLite there is only ever one hub, which always leads.
"""

import hashlib
import logging

from sqlalchemy import Connection, Engine, text

log = logging.getLogger(__name__)


def _lock_key(incident_id: str) -> int:
    digest = hashlib.sha256(f"artemis-triage:{incident_id}".encode()).digest()
    return int.from_bytes(digest[:8], "big", signed=True)


class TriageLeadership:
    def __init__(self, engine: Engine, incident_id: str) -> None:
        self._engine = engine
        self._key = _lock_key(incident_id)
        self._connection: Connection | None = None

    def held(self) -> bool:
        """True if this hub leads now (acquiring the lock if it is free)."""
        if self._engine.dialect.name != "postgresql":
            return True
        if self._connection is not None and self._still_alive():
            return True
        return self._try_acquire()

    def _still_alive(self) -> bool:
        assert self._connection is not None
        try:
            self._connection.execute(text("SELECT 1"))
            return True
        except Exception:
            log.warning("lost the triage leadership connection")
            self._connection = None
            return False

    def _try_acquire(self) -> bool:
        connection = self._engine.connect()
        got = bool(connection.execute(text("SELECT pg_try_advisory_lock(:key)"), {"key": self._key}).scalar())
        connection.commit()
        if got:
            self._connection = connection
            log.info("this hub now asks triage-api for the incident")
        else:
            connection.close()
        return got

    def release(self) -> None:
        if self._connection is not None:
            self._connection.close()  # closing the session releases its advisory locks
            self._connection = None
