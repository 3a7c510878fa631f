"""Robot settings: Zenoh settings from the environment keep the robot's other defaults; a search area
is given whole or not at all."""

from pathlib import Path

import pytest

from artemis_robot.config import HAND_PLACED_SD_M, HAND_POINTED_SD_RAD, ROBOT_ID_MAX_CHARS, RobotSettings
from artemis_robot.mission.encounter import encounter_id_for
from artemis_shared.messages import PersonDetection, Pose2D


def test_setting_connect_alone_keeps_the_listen_endpoint(monkeypatch: pytest.MonkeyPatch) -> None:
    # The demo and the scenario benchmark set only CONNECT; a robot that then listened nowhere never
    # heard its peers (no shared coverage, no peers' arrivals).
    monkeypatch.setenv("ARTEMIS_ROBOT_ZENOH__CONNECT", '["tcp/127.0.0.1:9999"]')
    zenoh = RobotSettings(robot_id="robot-1").zenoh
    assert zenoh.connect == ["tcp/127.0.0.1:9999"]
    assert zenoh.listen == ["tcp/127.0.0.1:0"]
    assert zenoh.mode == "peer"


def test_listen_can_still_be_switched_off(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("ARTEMIS_ROBOT_ZENOH__LISTEN", "[]")  # docker-compose: clients of a router
    zenoh = RobotSettings(robot_id="robot-1").zenoh
    assert zenoh.listen == []
    assert zenoh.connect == ["tcp/127.0.0.1:7447"]


@pytest.mark.parametrize("given", [{"site_width_m": 30.0}, {"site_height_m": 20.0}])
def test_half_a_search_area_is_refused_naming_both_fields(given: dict[str, float]) -> None:
    # The sim search used to crash on an assertion when only the width was set.
    with pytest.raises(ValueError, match="site_width_m and site_height_m go together"):
        RobotSettings.model_validate({"robot_id": "robot-1", **given})


def test_a_whole_search_area_is_taken() -> None:
    settings = RobotSettings(robot_id="robot-1", site_width_m=30.0, site_height_m=20.0)
    assert (settings.site_width_m, settings.site_height_m) == (30.0, 20.0)


def test_a_start_set_down_by_hand_is_uncertain_unless_told_otherwise_and_the_simulators_is_exact() -> None:
    assert RobotSettings().start_sd() == (0.0, 0.0)
    go1 = RobotSettings(backend="go1", mission="search")
    assert go1.start_sd() == (HAND_PLACED_SD_M, HAND_POINTED_SD_RAD)
    surveyed = RobotSettings(
        backend="go1", mission="search", start_uncertainty_m=0.05, start_heading_uncertainty_rad=0
    )
    assert surveyed.start_sd() == (0.05, 0.0)
    with pytest.raises(ValueError, match="start_uncertainty_m"):
        RobotSettings.model_validate({"start_uncertainty_m": -1})


def test_each_incident_has_its_own_outbox(tmp_path: Path) -> None:
    """The last incident's unacknowledged messages must not be resent to, or hold up, the next one."""
    first = RobotSettings(robot_id="robot-1", incident_id="flood-0612", state_dir=tmp_path)
    second = first.model_copy(update={"incident_id": "fire-0613"})
    assert first.outbox_path() != second.outbox_path()
    assert first.outbox_path().name == second.outbox_path().name == "robot-1.outbox.sqlite"


def test_the_longest_robot_id_taken_still_names_the_persons_it_finds_within_the_contract() -> None:
    """A 62-character robot id was taken, and the first person found failed the encounter id's
    validation (64 characters at most), which ended the mission at the first victim."""
    longest = "r" * ROBOT_ID_MAX_CHARS
    settings = RobotSettings(robot_id=longest)
    encounter_id = encounter_id_for(settings.robot_id, 2**63 - 1)  # the most digits a seq has
    detection = PersonDetection(
        incident_id="demo", robot_id=longest, seq=2**63 - 1, encounter_id=encounter_id,
        detector="blazepose", bearing_rad=0.0, robot_pose=Pose2D(x_m=0.0, y_m=0.0, yaw_rad=0.0),
        confidence=0.9,
    )  # fmt: skip
    assert detection.encounter_id == encounter_id
    for too_long in ("r" * 62, longest + "1"):
        with pytest.raises(ValueError, match="robot_id"):
            RobotSettings(robot_id=too_long)
