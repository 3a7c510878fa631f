"""A simulated victim's spoken complaint reaches the hub as the right complaint category.

The whole path is real: the MuJoCo world with the victim's voice on its speech hook, the lock-step
sim backend, the robot's Whisper recogniser on the world's microphone audio, the Assessment
handler, the SQLite outbox and Zenoh link, and a real ``artemis-hub`` process that stores the
report and serves it over REST. No text passes from the victim to the robot except as audio.
"""

import math
from pathlib import Path
from typing import Any

import pytest
from helpers.hub import RESPONDER, TOKENS
from helpers.processes import Processes, free_port, get_json, wait_until

from artemis_robot.backend.sim import LockstepSimBackend
from artemis_robot.interview.runner import world_pacing
from artemis_robot.mission.assessment import Assessment
from artemis_robot.mission.encounter import Encounter
from artemis_robot.reporting.link import HubLink
from artemis_robot.reporting.outbox import Outbox
from artemis_robot.vitals.sensor import SimVitalsSensor, nearest_record
from artemis_shared.messages import PersonDetection, Pose2D, SitePoint
from artemis_shared.zenoh_session import ZenohSettings, close_session, open_session
from artemis_sim.mjcf import RobotStart
from artemis_sim.scene import PatientRecord, Scene, SceneVictim
from artemis_sim.voice import VictimResponder
from artemis_sim.world import World

pytestmark = [pytest.mark.e2e, pytest.mark.timeout(180)]

RECORD = PatientRecord(
    source="test", acuity=2, age_years=54, heart_rate_bpm=118, resp_rate_per_min=26, spo2_pct=93,
    complaint="chest pain",
)  # fmt: skip


def _encounter(world: World, victim: SceneVictim, seq: int) -> Encounter:
    x, y, yaw = world.pose("r1")
    pose = Pose2D(x_m=x, y_m=y, yaw_rad=yaw)
    detection = PersonDetection(
        incident_id="demo", robot_id="r1", seq=seq, encounter_id="r1-e1", detector="blazepose",
        bearing_rad=0.0, range_m=math.dist((x, y), (victim.x_m, victim.y_m)), range_source="rangefinder",
        robot_pose=pose, position=SitePoint(x_m=victim.x_m, y_m=victim.y_m), confidence=0.9,
    )  # fmt: skip
    return Encounter("r1-e1", detection, pose, SitePoint(x_m=victim.x_m, y_m=victim.y_m), 0.5)


def test_a_sim_victims_spoken_complaint_reaches_the_hub(
    processes: Processes, tmp_path: Path, whisper: Any
) -> None:
    http, zenoh = free_port(), free_port()
    endpoint = f"tcp/127.0.0.1:{zenoh}"
    hub_env = {"DATABASE_URL": f"sqlite:///{tmp_path / 'hub.db'}", "ARTEMIS_ZENOH__LISTEN": f'["{endpoint}"]'}
    hub_env |= {"ARTEMIS_TOKENS": TOKENS, "ARTEMIS_TRIAGE_URL": f"http://127.0.0.1:{free_port()}"}
    processes.start("hub", "artemis-hub", ["--port", str(http)], hub_env)
    wait_until(lambda: get_json(f"http://127.0.0.1:{http}/healthz"), 30, "the hub to start")

    victim = SceneVictim(
        victim_id="v1", x_m=3.0, y_m=2.0, posture="sitting", walks=False, responsive=True, record=RECORD
    )
    scene = Scene(name="one", seed=0, width_m=8, height_m=4, rubble=[], victims=[victim])
    world = World(scene, [RobotStart("r1", 1.6, 2.0, 0.0)])
    world.speech_responder = VictimResponder()
    session = open_session(ZenohSettings(connect=[endpoint]))
    outbox = Outbox(tmp_path / "r1.outbox.sqlite", 1000)
    link = HubLink(session, outbox, "demo", "r1", first_retry_s=0.5, max_retry_s=2.0)
    link.start()
    try:
        backend = LockstepSimBackend(world, "r1")
        encounter = _encounter(world, victim, outbox.next_seq())
        link.publish(encounter.detection)  # as the agent does on arrival
        handler = Assessment(
            "demo", whisper, SimVitalsSensor(nearest_record(scene)),
            pacing=world_pacing(lambda: world.time_s, world.step),
        )  # fmt: skip
        handler.handle(backend, encounter, link.publish, outbox.next_seq)
        assert handler.last is not None
        wait_until(lambda: outbox.pending_count() == 0, 30, "the hub to acknowledge every message")
    finally:
        link.stop()
        close_session(session)
        outbox.close()
        world.close()

    said = [text for _t, _rid, text in world.spoken]
    assert any("Where does it hurt" in text for text in said)  # the world heard the robot
    (row,) = get_json(f"http://127.0.0.1:{http}/api/v1/victims", token=RESPONDER)["items"]
    assert row["complaint_category"] == "chest_pain", row
    assert "chest" in str(row["complaint"]).lower()
    assert row["interview"] == "completed", row
    assert handler.last.report.age_years == 54
