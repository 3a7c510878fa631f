"""One whole scripted scenario, scored: 3 searching robots, ~10 victims with real NHAMCS 2020 records,
the MuJoCo world, hub and triage-api as real processes on 127.0.0.1, for a bounded time
(ARTEMIS_BENCH_SCENARIO_S, default 600 s); then the scorer's figures (found, time to each and to the
level-1/2 victims, location error, HR/RR within tolerance, acuity exact/under/over, complaints)."""

import json
import os
import secrets
import shutil
import time
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from fleet_site import site, stop

from artemis_sim.demo import robot_starts
from artemis_sim.records import bind_records
from artemis_sim.scene import generate_scene
from artemis_sim.score_cli import score_from_hub, write

RESULTS = Path(__file__).resolve().parent.parent / "bench-results" / "scenario"


def run() -> dict[str, Any]:
    duration = float(os.environ.get("ARTEMIS_BENCH_SCENARIO_S", "600"))
    scene = bind_records(generate_scene(seed=7, victims=10, width_m=30, height_m=30, rubble=30), "nhamcs2020")
    token = secrets.token_urlsafe(24)
    # The run's logs, database and scene stay beside the score, so a poor figure can be explained.
    work = RESULTS / "run"
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir(parents=True)
    scene.save(work / "scene.json")
    started = datetime.now(UTC)
    hub, children = site(work, work / "scene.json", robot_starts(scene, 3), f"admin:bench:{token}")
    try:
        time.sleep(duration)
        scored = datetime.now(UTC)
        score = score_from_hub(scene, f"http://127.0.0.1:{hub}", token, started)
        # For bench/rescore_scenario.py: which reports this scoring could see, and the clock it used.
        times = {"started_at": started.isoformat(), "scored_at": scored.isoformat(), "duration_s": duration}
        (work / "run.json").write_text(json.dumps(times))
    finally:
        stop(children)
    write(score, RESULTS, f"ARTEMIS scenario: 3 robots, {len(scene.victims)} victims, {duration:.0f} s")
    figures = score.model_dump(exclude={"per_victim"})
    return figures | {"duration_s": duration, "markdown": str(RESULTS / "score.md")}
