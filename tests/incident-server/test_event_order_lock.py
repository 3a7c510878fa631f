"""``lock_event_order`` makes the rest of a transaction its own on both databases: a victim read
after it cannot be changed by another writer before this transaction commits. Without that, the
triage worker read a victim, a responder's override committed, and the worker then wrote the model's
acuity and a stale event over it (seen on SQLite as a tablet stuck on the old acuity)."""

import threading
import time

from sqlalchemy import update
from sqlalchemy.orm import Session, sessionmaker

from artemis_hub.database.core import transaction
from artemis_hub.event.service import lock_event_order
from artemis_hub.victim.models import Victim
from artemis_shared.timeutil import utc_now


def _victim(factory: sessionmaker[Session]) -> int:
    with transaction(factory) as session:
        victim = Victim(incident_id="inc", found_at=utc_now(), updated_at=utc_now())
        session.add(victim)
        session.flush()
        return victim.id


def test_a_writer_waits_for_a_transaction_that_took_the_lock(session_factory: sessionmaker[Session]) -> None:
    victim_id = _victim(session_factory)
    order: list[str] = []
    locked = threading.Event()

    def other_writer() -> None:
        locked.wait(5)
        with transaction(session_factory) as session:
            lock_event_order(session)
            session.execute(update(Victim).where(Victim.id == victim_id).values(acuity=1))
        order.append("override committed")

    thread = threading.Thread(target=other_writer)
    thread.start()
    with transaction(session_factory) as session:
        lock_event_order(session)
        locked.set()
        acuity = session.get_one(Victim, victim_id).acuity  # read under the lock ...
        time.sleep(0.5)  # ... the other writer tries meanwhile
        order.append(f"worker read {acuity}")
    thread.join(10)
    assert order == ["worker read None", "override committed"]
