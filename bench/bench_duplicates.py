"""How long the hub takes to find the reports that may be one person, on large incidents.

Each tablet asks for the incident's possible duplicates (and the board's count) at most every 3 s
while victims change, and every victim detail asks for its own. Victims are stored through the
hub's own ingest (SQLite, a temporary file), one report each from 5 robots, spread over a square
site at the stated density, each with a stated 1-sigma of 0.3-2.5 m. Figures: the median of 5 calls
of `possible_pairs`, `casualty_count` and one victim's `possible_duplicates`, and how many pairs.
"""

import random
import statistics
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from artemis_hub.database.core import make_engine, make_session_factory, transaction
from artemis_hub.database.migrate import upgrade
from artemis_hub.incident.service import casualty_count
from artemis_hub.ingest.service import store_batch
from artemis_hub.victim.duplicates import possible_duplicates, possible_pairs
from artemis_hub.victim.models import Victim
from artemis_shared.messages import SitePoint, VictimReport
from artemis_shared.timeutil import utc_now

INCIDENT = "bench"
HINT_RADIUS_M = 3.0
SIZES = (100, 500, 2000)
PEOPLE_PER_100_M2 = 1.0  # a crowded collapse: one person every 10x10 m


def _reports(count: int, rng: random.Random) -> list[VictimReport]:
    side = (count / PEOPLE_PER_100_M2 * 100) ** 0.5
    return [
        VictimReport(
            incident_id=INCIDENT,
            robot_id=f"robot-{i % 5}",
            encounter_id=f"robot-{i % 5}-p{i}",
            seq=i + 1,
            created_at=utc_now(),
            location=SitePoint(x_m=rng.uniform(0, side), y_m=rng.uniform(0, side)),
            location_uncertainty_m=rng.uniform(0.3, 2.5),
            age_years=rng.choice([None, 25.0, 50.0, 75.0]),
        )
        for i in range(count)
    ]


def _median_ms(call: Callable[[], Any]) -> float:
    times = []
    for _ in range(5):
        started = time.perf_counter()
        call()
        times.append(time.perf_counter() - started)
    return round(statistics.median(times) * 1000, 1)


def _one_size(count: int, folder: Path) -> dict[str, Any]:
    engine = make_engine(f"sqlite:///{folder / f'hub-{count}.db'}")
    upgrade(engine)
    factory = make_session_factory(engine)
    with transaction(factory) as session:
        store_batch(session, INCIDENT, list(_reports(count, random.Random(count))))
    with factory() as session:
        victim = session.get_one(Victim, 1)
        figures = {
            "live_victims": session.query(Victim).filter(Victim.merged_into_id.is_(None)).count(),
            "pairs": len(possible_pairs(session, INCIDENT, HINT_RADIUS_M)),
            "possible_pairs_ms": _median_ms(lambda: possible_pairs(session, INCIDENT, HINT_RADIUS_M)),
            "casualty_count_ms": _median_ms(lambda: casualty_count(session, INCIDENT, HINT_RADIUS_M)),
            "one_victims_hints_ms": _median_ms(lambda: possible_duplicates(session, victim, HINT_RADIUS_M)),
        }
    engine.dispose()
    return figures


def run() -> dict[str, Any]:
    with tempfile.TemporaryDirectory() as folder:
        return {f"victims_{n}": _one_size(n, Path(folder)) for n in SIZES}
