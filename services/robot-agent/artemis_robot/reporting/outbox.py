"""The robot's on-disk outbox: a message is deleted only when the hub has acknowledged it.

SQLite gives atomic writes and survives a process kill; the seq counter lives in the same file
so seqs stay monotonic across restarts (a restarted robot never reuses a seq the hub has seen).
Where each person this robot reported was found is kept there too, and kept once the hub has acked:
a restarted robot has no other way to know them (the hub sends nothing back but acks and orders,
and peers do not repeat its detections), and it walked up to them again under new encounter ids.
"""

import sqlite3
import threading
import time
from dataclasses import dataclass
from pathlib import Path

from artemis_shared.keys import encode_message, key_for
from artemis_shared.messages import PersonDetection, RobotMessage

_SCHEMA = """
CREATE TABLE IF NOT EXISTS outbox (
    seq INTEGER PRIMARY KEY, key TEXT NOT NULL, payload BLOB NOT NULL, kind TEXT NOT NULL,
    attempts INTEGER NOT NULL DEFAULT 0, next_attempt REAL NOT NULL
);
CREATE TABLE IF NOT EXISTS counter (id INTEGER PRIMARY KEY CHECK (id = 1), next_seq INTEGER NOT NULL);
INSERT OR IGNORE INTO counter (id, next_seq) VALUES (1, 0);
CREATE TABLE IF NOT EXISTS finds (encounter_id TEXT PRIMARY KEY, x_m REAL NOT NULL, y_m REAL NOT NULL);
"""


class OutboxFullError(Exception):
    pass


@dataclass(frozen=True)
class Pending:
    seq: int
    key: str
    payload: bytes
    attempts: int


DEFAULT_MAX_BYTES = 1 << 30  # 1 GiB: room for ~2000 full-size snapshots while the link is down


class Outbox:
    def __init__(self, path: Path, max_messages: int, max_bytes: int = DEFAULT_MAX_BYTES) -> None:
        path.parent.mkdir(parents=True, exist_ok=True)
        self._db = sqlite3.connect(path, check_same_thread=False, isolation_level=None)
        self._db.execute("PRAGMA journal_mode=WAL")
        self._db.execute("PRAGMA synchronous=FULL")
        self._db.executescript(_SCHEMA)
        self._lock = threading.Lock()
        self._max = max_messages
        self._max_bytes = max_bytes

    def next_seq(self) -> int:
        with self._lock:
            (seq,) = self._db.execute(
                "UPDATE counter SET next_seq = next_seq + 1 WHERE id = 1 RETURNING next_seq - 1"
            ).fetchone()
            return int(seq)

    def put(self, message: RobotMessage) -> None:
        with self._lock:
            if self._count() >= self._max:
                raise OutboxFullError(f"outbox holds {self._max} unacknowledged messages")
            payload = encode_message(message)
            if self._used_bytes() + len(payload) > self._max_bytes:
                raise OutboxFullError(f"outbox would exceed {self._max_bytes} bytes on disk")
            self._db.execute("BEGIN")
            with self._db:  # the find is known exactly when its detection is queued
                self._db.execute(
                    "INSERT INTO outbox (seq, key, payload, kind, next_attempt) VALUES (?, ?, ?, ?, ?)",
                    (message.seq, key_for(message), payload, message.kind, time.time()),
                )
                self._remember_find(message)

    def _remember_find(self, message: RobotMessage) -> None:
        if isinstance(message, PersonDetection) and message.position is not None:
            where = (message.position.x_m, message.position.y_m)
            self._db.execute("INSERT OR REPLACE INTO finds VALUES (?, ?, ?)", (message.encounter_id, *where))

    def finds(self) -> dict[str, tuple[float, float]]:
        """Where (site frame, metres) each person this robot reported was, by encounter id."""
        with self._lock:
            rows = self._db.execute("SELECT encounter_id, x_m, y_m FROM finds").fetchall()
        return {str(e): (float(x), float(y)) for e, x, y in rows}

    def due(self, now: float, limit: int = 200) -> list[Pending]:
        with self._lock:
            rows = self._db.execute(
                "SELECT seq, key, payload, attempts FROM outbox WHERE next_attempt <= ? ORDER BY seq LIMIT ?",
                (now, limit),
            ).fetchall()
        return [Pending(int(s), str(k), bytes(p), int(a)) for s, k, p, a in rows]

    def mark_sent(self, retries: list[tuple[int, float]]) -> None:
        """Record a send of each (seq, time of its next retry)."""
        with self._lock:
            self._db.executemany(
                "UPDATE outbox SET attempts = attempts + 1, next_attempt = ? WHERE seq = ?",
                [(retry_at, seq) for seq, retry_at in retries],
            )

    def resend_all(self, now: float) -> int:
        """Make every waiting message due now (the link is back: no need to sit out the back-off)."""
        with self._lock:
            cursor = self._db.execute("UPDATE outbox SET next_attempt = ? WHERE next_attempt > ?", (now, now))
            return int(cursor.rowcount)

    def acknowledge(self, seqs: list[int]) -> None:
        with self._lock:
            self._db.executemany("DELETE FROM outbox WHERE seq = ?", [(s,) for s in seqs])

    def pending_count(self) -> int:
        with self._lock:
            return self._count()

    def _used_bytes(self) -> int:
        """Pages in use (free pages of deleted rows are reused), so the check costs no table scan."""
        (pages,) = self._db.execute("PRAGMA page_count").fetchone()
        (free,) = self._db.execute("PRAGMA freelist_count").fetchone()
        (size,) = self._db.execute("PRAGMA page_size").fetchone()
        return (int(pages) - int(free)) * int(size)

    def _count(self) -> int:
        return int(self._db.execute("SELECT COUNT(*) FROM outbox").fetchone()[0])

    def close(self) -> None:
        with self._lock:
            self._db.close()
