"""Score a finished scenario run again, from its hub database, with the scorer as it is now.

``python bench/rescore_scenario.py [RUN_DIR]`` (default ``bench-results/scenario``) reads
``run/hub.db``, ``run/scene.json`` and ``run/run.json`` (when the run started and was scored), builds
each victim as the hub's REST API would (``GET /api/v1/victims/{id}``), keeps the reports the run's
own scoring could have seen, and prints and writes ``rescore.json`` and ``rescore.md`` beside the
run's own score. The database is copied first, so the run's files are left as they were. For a
scorer change, so that runs kept from before it can be compared with runs after it.
"""

import json
import shutil
import sys
import tempfile
from datetime import datetime
from pathlib import Path
from typing import Any

from sqlalchemy import select

from artemis_hub.database.core import make_engine, make_session_factory
from artemis_hub.victim.duplicates import possible_duplicates
from artemis_hub.victim.models import Victim
from artemis_hub.victim.service import detail
from artemis_sim.scene import Scene
from artemis_sim.scorer import ReportedVictim, RunScore, markdown, reports_from_hub, score_run

DEFAULT_RUN = Path(__file__).resolve().parent.parent / "bench-results" / "scenario"
HINT_RADIUS_M = 3.0  # HubSettings.duplicate_hint_radius_m, which the bench's hub runs with


def hub_reports(database: Path, scored_at: datetime) -> tuple[list[ReportedVictim], int]:
    """The live victims with a position that the hub held when the run was scored, and how many
    it held with none."""
    with tempfile.TemporaryDirectory() as scratch:
        for suffix in ("", "-wal", "-shm"):
            if Path(f"{database}{suffix}").exists():
                shutil.copy(f"{database}{suffix}", f"{scratch}/hub.db{suffix}")
        engine = make_engine(f"sqlite:///{scratch}/hub.db")
        with make_session_factory(engine)() as session:
            live = session.scalars(select(Victim).where(Victim.merged_into_id.is_(None))).all()
            details = [
                json.loads(
                    detail(
                        session, v, possible_duplicates=possible_duplicates(session, v, HINT_RADIUS_M)
                    ).model_dump_json()
                )
                for v in live
            ]
        engine.dispose()
    return reports_from_hub([d for d in details if _found_at(d) <= scored_at])


def _found_at(detail_json: dict[str, Any]) -> datetime:
    return datetime.fromisoformat(detail_json["found_at"].replace("Z", "+00:00"))


def rescore(run_dir: Path) -> RunScore:
    times = json.loads((run_dir / "run" / "run.json").read_text())
    started, scored = (datetime.fromisoformat(times[k]) for k in ("started_at", "scored_at"))
    reports, unplaced = hub_reports(run_dir / "run" / "hub.db", scored)
    return score_run(Scene.load(run_dir / "run" / "scene.json"), reports, started, unplaced=unplaced)


def main(argv: list[str]) -> int:
    run_dir = Path(argv[0]) if argv else DEFAULT_RUN
    score = rescore(run_dir)
    text = markdown(score, f"ARTEMIS scenario {run_dir.name}, scored again")
    (run_dir / "rescore.json").write_text(score.model_dump_json(indent=2))
    (run_dir / "rescore.md").write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
