"""The whole system on a small incident: the MuJoCo world, two searching robots (BlazePose, interview
with Whisper, sim vitals), the hub and triage-api as real processes on 127.0.0.1; the scorer then finds
at least one victim found, triaged by the model and visible through the API."""

from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import pytest
from helpers.hub import RESPONDER
from helpers.processes import Processes, get_json, wait_until
from helpers.site import start_site

from artemis_sim.records import bind_records
from artemis_sim.scene import generate_scene
from artemis_sim.score_cli import score_from_hub

pytestmark = [pytest.mark.e2e, pytest.mark.timeout(420)]


def test_a_small_incident_end_to_end_is_scored(processes: Processes, tmp_path: Path) -> None:
    # Four people, not two: on a slow CI host (2026-12-20) both robots passed the only two without
    # a detection. The test is about the chain from camera to API; search rates are benchmarks'.
    scene = bind_records(generate_scene(seed=5, victims=4, width_m=12, height_m=12, rubble=1), "nhamcs2020")
    scene.save(tmp_path / "scene.json")
    started = datetime.now(UTC)
    hub, _triage = start_site(processes, tmp_path, tmp_path / "scene.json")
    url = f"http://127.0.0.1:{hub}"

    def triaged() -> Any:
        run = score_from_hub(scene, url, RESPONDER, started)
        judged = [v for v in run.per_victim if v.reported_id is not None and v.reported_acuity is not None]
        return run if judged else None

    run = wait_until(triaged, 360, "a victim found, interviewed and triaged by the model")
    assert run.found >= 1 and run.location_error_median_m is not None
    victim = next(v for v in run.per_victim if v.reported_acuity is not None)
    detail = get_json(f"{url}/api/v1/victims/{victim.reported_id}", token=RESPONDER)
    assert detail["state"] == "triaged" and detail["acuity_source"] == "model"
    (assessment, *_) = detail["assessments"]
    assert assessment["model_name"] and assessment["probabilities"]
    assert detail["vitals"] and detail["transcripts"]  # sensed at the victim's side, then triaged
