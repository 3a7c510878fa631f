"""Walking skeleton: robot -> Zenoh -> hub -> triage-api, read back over REST and the web relay."""

from pathlib import Path

import pytest
from helpers.hub import ADMIN, RESPONDER, TOKENS
from helpers.processes import Processes, free_port, get_json, wait_until

from artemis_sim.scene import PatientRecord, Scene, SceneVictim

pytestmark = [pytest.mark.e2e, pytest.mark.timeout(120)]


def _scene(path: Path) -> Path:
    record = PatientRecord(
        source="test fixture", acuity=2, age_years=67, heart_rate_bpm=128, resp_rate_per_min=28, spo2_pct=91
    )
    Scene(
        name="two-victims",
        seed=0,
        width_m=10,
        height_m=10,
        rubble=[],
        victims=[
            SceneVictim(
                victim_id="v1", x_m=4, y_m=1, posture="lying", walks=False, responsive=True, record=record
            ),
            SceneVictim(victim_id="v2", x_m=8, y_m=6, posture="sitting", walks=False, responsive=False),
        ],
    ).save(path)
    return path


def test_a_robots_victims_arrive_through_zenoh_at_the_hub(processes: Processes, tmp_path: Path) -> None:
    hub, triage, web, zenoh = free_port(), free_port(), free_port(), free_port()
    endpoint = f'["tcp/127.0.0.1:{zenoh}"]'
    # No model here on purpose: the seam of issue #2 (triage-api 503, victim "unassessed") is what is tested.
    (tmp_path / "no-model").mkdir()
    processes.start(
        "triage", "artemis-triage", ["--port", str(triage), "--model-dir", str(tmp_path / "no-model")], {}
    )
    processes.start(
        "hub",
        "artemis-hub",
        ["--port", str(hub)],
        {
            "DATABASE_URL": f"sqlite:///{tmp_path / 'hub.db'}",
            "ARTEMIS_ZENOH__LISTEN": endpoint,
            "ARTEMIS_TRIAGE_URL": f"http://127.0.0.1:{triage}",
            "ARTEMIS_TRIAGE_RETRY_S": "0.5",
            "ARTEMIS_TOKENS": TOKENS,
        },
    )
    processes.start("web", "artemis-web", ["--port", str(web), "--hub-url", f"http://127.0.0.1:{hub}"], {})
    wait_until(lambda: get_json(f"http://127.0.0.1:{hub}/healthz"), 30, "the hub to start")
    # Up before the robot's first report: the hub's first triage pass must get triage-api's own 503
    # (asserted below), not "unreachable" from a process still importing on a slow host.
    wait_until(lambda: get_json(f"http://127.0.0.1:{triage}/healthz"), 30, "triage-api to start")
    robot = processes.start(
        "robot",
        "artemis-robot",
        [
            "--robot-id",
            "r1",
            "--scene",
            str(_scene(tmp_path / "scene.json")),
            "--state-dir",
            str(tmp_path),
            "--time-scale",
            "20",
            "--exit-when-done",
        ],
        {"ARTEMIS_ROBOT_ZENOH__CONNECT": endpoint},
    )

    def both_victims_judged() -> list[dict[str, object]] | None:
        victims: list[dict[str, object]] = get_json(
            f"http://127.0.0.1:{web}/api/v1/victims", token=RESPONDER
        )["items"]
        return victims if len(victims) == 2 and all(v["triage_error"] for v in victims) else None

    victims = wait_until(both_victims_judged, 60, "two victims with a triage outcome via the web relay")
    with_vitals, without = sorted(victims, key=lambda v: float(str(v["x_m"])))
    assert (with_vitals["x_m"], with_vitals["y_m"]) == (4, 1)
    assert with_vitals["state"] == "unassessed" and with_vitals["acuity"] is None
    assert "model not loaded" in str(with_vitals["triage_error"])  # the hub asked the real triage-api
    assert without["triage_error"] == "no triage inputs yet"
    assert robot.wait(timeout=30) == 0  # it exits only once the hub acknowledged every message
    (robot_row,) = get_json(f"http://127.0.0.1:{hub}/api/v1/robots", token=RESPONDER)
    assert robot_row["robot_id"] == "r1" and robot_row["mode"] == "done"
    stats = get_json(f"http://127.0.0.1:{hub}/api/v1/hub/stats", token=ADMIN)["ingest"]
    assert stats["rejected"] == 0 and stats["stored"] >= 8
