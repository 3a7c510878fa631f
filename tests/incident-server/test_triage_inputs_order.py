"""Triage inputs follow each robot's own order (its seq), not its wall clock, which may step back."""

from datetime import UTC, datetime, timedelta

from helpers.hub import report, vitals
from sqlalchemy import select
from sqlalchemy.orm import Session, sessionmaker

from artemis_hub.database.core import transaction
from artemis_hub.ingest.service import store_batch
from artemis_hub.victim.merge import merge
from artemis_hub.victim.models import Victim
from artemis_hub.victim.service import triage_request
from artemis_shared.messages import RobotMessage
from artemis_shared.triage import TriageRequest

T0 = datetime(2026, 1, 1, 12, tzinfo=UTC)


def _ingest(factory: sessionmaker[Session], *messages: RobotMessage) -> None:
    with transaction(factory) as session:
        store_batch(session, "inc", list(messages))


def _request(factory: sessionmaker[Session]) -> TriageRequest | None:
    with factory() as session:
        return triage_request(session, session.scalars(select(Victim)).one())


def test_a_robots_newer_reading_counts_even_after_its_clock_stepped_back(
    session_factory: sessionmaker[Session],
) -> None:
    before_step = vitals("r1", "e1", 1, heart_rate_bpm=90, systolic_bp_mmhg=120, diastolic_bp_mmhg=80)
    after_step = vitals("r1", "e1", 2, heart_rate_bpm=40, systolic_bp_mmhg=70)  # the wall clock went back
    _ingest(session_factory, before_step.model_copy(update={"created_at": T0}))
    _ingest(session_factory, after_step.model_copy(update={"created_at": T0 - timedelta(hours=1)}))
    assert _request(session_factory) == TriageRequest(heart_rate_bpm=40, systolic_bp_mmhg=70)


def test_an_older_reading_resent_late_does_not_replace_the_newer(
    session_factory: sessionmaker[Session],
) -> None:
    newer = vitals("r1", "e1", 2, heart_rate_bpm=40).model_copy(update={"created_at": T0})
    older = vitals("r1", "e1", 1, heart_rate_bpm=90).model_copy(
        update={"created_at": T0 - timedelta(minutes=1)}
    )
    _ingest(session_factory, newer)
    _ingest(session_factory, older)  # lost once, sent again after the newer one was stored
    assert _request(session_factory) == TriageRequest(heart_rate_bpm=40)


def test_across_robots_the_later_reading_counts(session_factory: sessionmaker[Session]) -> None:
    """Two robots at one person (merged): only their clocks compare their readings."""
    _ingest(
        session_factory,
        report("r1", "a", 1, 0, 0),
        vitals("r1", "a", 2, heart_rate_bpm=90, spo2_pct=97).model_copy(update={"created_at": T0}),
        report("r2", "a", 1, 50, 50),
        vitals("r2", "a", 2, heart_rate_bpm=120).model_copy(update={"created_at": T0 + timedelta(minutes=1)}),
        vitals("r2", "a", 3, spo2_pct=88).model_copy(update={"created_at": T0 - timedelta(minutes=1)}),
    )
    with transaction(session_factory) as session:
        first, second = session.scalars(select(Victim).order_by(Victim.id)).all()
        merge(session, first, second, reason="test", actor="medic")
    with session_factory() as session:
        survivor = session.scalars(select(Victim).where(Victim.merged_into_id.is_(None))).one()
        assert triage_request(session, survivor) == TriageRequest(heart_rate_bpm=120, spo2_pct=97)
