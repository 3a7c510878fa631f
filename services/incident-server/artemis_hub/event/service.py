"""Write and read the change stream, and the audit log.

Events are written inside the transaction that made the change, so a change and its event commit
together or not at all. On PostgreSQL a transaction-scoped advisory lock makes event ids commit in
order, so a client that has seen id N has seen every event before it (several hubs, one database).
A transaction that changes victims or robots takes that lock before its first such change
(``lock_event_order``): taken only at its first event, the ingest writer and the triage worker
each held rows the other needed while waiting for the lock, and PostgreSQL aborted one of them
as a deadlock (seen in bench_hub runs).
"""

from collections.abc import Sequence
from typing import Any, cast

from sqlalchemy import Table, func, insert, select, text
from sqlalchemy.orm import Session

from artemis_hub.event.models import AuditEntry, Event, EventKind
from artemis_shared.timeutil import utc_now

_EVENT_ORDER_LOCK = 7_447_001  # any constant: the key of the advisory lock that orders event ids


def lock_event_order(session: Session) -> None:
    """Take this transaction's event-order lock: PostgreSQL's advisory lock, SQLite's write lock.

    SQLite has one writer, but Python's sqlite3 opens a transaction only at the first write, so rows
    read before it could change under the reader; BEGIN IMMEDIATE takes the write lock here instead,
    so what a transaction reads after this call is what it writes over."""
    # Sessions here live for one transaction, so the flag in session.info means "this transaction".
    if session.info.get("event_lock"):
        return
    dialect = session.get_bind().dialect.name
    if dialect == "postgresql":
        session.execute(text("SELECT pg_advisory_xact_lock(:key)"), {"key": _EVENT_ORDER_LOCK})
    elif dialect == "sqlite":
        driver = session.connection().connection.driver_connection
        if driver is not None and not driver.in_transaction:  # after a write it holds the lock
            driver.execute("BEGIN IMMEDIATE")
    session.info["event_lock"] = True


def emit(session: Session, incident_id: str, kind: EventKind, payload: dict[str, Any]) -> None:
    lock_event_order(session)
    session.add(Event(incident_id=incident_id, at=utc_now(), kind=kind, payload=payload))


def emit_many(session: Session, incident_id: str, events: Sequence[tuple[EventKind, Any]]) -> None:
    """Several events in one statement, ids in the order given (the ingest's per-batch events).

    A payload may be a dict or JSON text already encoded (``EncodedJson``). Pending ORM changes
    are flushed first, so events emitted earlier with ``emit`` keep the lower ids."""
    if not events:
        return
    lock_event_order(session)
    session.flush()
    at = utc_now()
    rows = [{"incident_id": incident_id, "at": at, "kind": kind, "payload": p} for kind, p in events]
    session.execute(insert(cast(Table, Event.__table__)), rows)


def events_after(session: Session, incident_id: str, after_id: int, limit: int = 500) -> list[Event]:
    query = (
        select(Event)
        .where(Event.incident_id == incident_id, Event.id > after_id)
        .order_by(Event.id)
        .limit(limit)
    )
    return list(session.scalars(query))


def last_event_id(session: Session, incident_id: str) -> int:
    return int(session.scalar(select(func.max(Event.id)).where(Event.incident_id == incident_id)) or 0)


def log_id(session: Session, incident_id: str) -> str | None:
    """Names this database's event log by its first event, so a tablet resuming after the hub's
    database was replaced finds out, even when the new log is the longer one. None: no event yet."""
    query = select(Event.id, Event.at).where(Event.incident_id == incident_id).order_by(Event.id).limit(1)
    first = session.execute(query).first()
    return None if first is None else f"{first.id}@{first.at.isoformat()}"


def audit(
    session: Session,
    *,
    actor: str,
    role: str,
    action: str,
    method: str,
    path: str,
    status_code: int,
    victim_id: int | None = None,
) -> None:
    session.add(
        AuditEntry(
            at=utc_now(),
            actor=actor,
            role=role,
            action=action,
            method=method,
            path=path.replace("\x00", "\\x00")[:500],  # a %00 in a URL: PostgreSQL text holds no NUL
            status_code=status_code,
            victim_id=victim_id,
        )
    )
