import math
from collections.abc import Iterator

import numpy as np
import pytest

from artemis_sim.mjcf import RobotStart, build_mjcf
from artemis_sim.scene import Box, Scene, SceneVictim
from artemis_sim.transport import pack, sim_key, unpack
from artemis_sim.world import MicAudio, World


def small_scene() -> Scene:
    return Scene(
        name="unit",
        seed=1,
        width_m=10,
        height_m=10,
        rubble=[Box(x_min_m=6, y_min_m=0.5, x_max_m=7, y_max_m=1.5)],
        victims=[
            SceneVictim(victim_id="v1", x_m=4, y_m=5, posture="standing", walks=True, responsive=True),
            SceneVictim(victim_id="v2", x_m=8, y_m=8, posture="lying", walks=False, responsive=False),
        ],
    )


@pytest.fixture(scope="module")
def world() -> Iterator[World]:
    w = World(small_scene(), [RobotStart("r1", 1.0, 5.0, 0.0), RobotStart("r2", 1.0, 1.0, 0.0)], seed=3)
    yield w
    w.close()


def test_velocity_commands_move_the_planar_base(world: World) -> None:
    x0, y0, _ = world.pose("r2")
    world.set_command("r2", 0.5, 0.0, 0.0)
    world.step(2.0)
    world.set_command("r2", 0.0, 0.0, 0.0)
    x1, y1, yaw = world.pose("r2")
    assert 0.8 < x1 - x0 < 1.05 and abs(y1 - y0) < 0.05 and abs(yaw) < 0.05


def test_rubble_stops_the_robot_and_its_legs_know(world: World) -> None:
    world.set_command("r2", 0.8, 0.0, 0.0)
    world.step(1.0)
    walking = np.mean([world.imu("r2").body_velocity_m_s[0] for _ in range(20)])
    world.step(7.0)
    pressed = np.mean([world.imu("r2").body_velocity_m_s[0] for _ in range(20)])
    world.set_command("r2", 0.0, 0.0, 0.0)
    x, _, _ = world.pose("r2")
    assert x < 6.0 - 0.3  # the box starts at x = 6, the body's half length is 0.32
    assert abs(walking - 0.8) < 0.1 and abs(pressed) < 0.05  # leg odometry: moving, then not


def test_rangefinder_sees_the_person_ahead_and_the_camera_renders(world: World) -> None:
    reading = world.range_m("r1")
    assert reading is not None and 2.3 < reading < 2.8  # v1's body is ~2.6 m ahead of the ranger
    frame = world.render("r1")
    assert frame.shape == (480, 640, 3) and frame.std() > 10


def test_imu_reads_gravity_and_a_biased_noisy_gyro(world: World) -> None:
    samples = [world.imu("r1") for _ in range(50)]
    accel_z = np.mean([s.accel_m_s2[2] for s in samples])
    assert accel_z == pytest.approx(9.81, abs=0.3)
    gyro_z = [s.gyro_rad_s[2] for s in samples]
    assert np.std(gyro_z) > 0  # noise: MuJoCo alone would read exactly 0 at rest


def test_speech_hook_queues_the_responders_audio_for_that_robots_mic(world: World) -> None:
    heard: list[tuple[str, str, str | None]] = []

    def responder(w: World, robot_id: str, text: str) -> MicAudio:
        victim = w.victim_in_front(robot_id)
        heard.append((robot_id, text, victim.victim_id if victim else None))
        return MicAudio(16_000, np.full(1600, 7, dtype=np.int16))

    world.speech_responder = responder
    assert world.on_speech("r1", "Can you hear me?") > 0
    assert heard == [("r1", "Can you hear me?", "v1")]
    assert world.listen("r1", 5.0).samples.tolist() == [7] * 1600
    silence = world.listen("r1", 0.5)
    assert len(silence.samples) == 8000 and not silence.samples.any()
    world.speech_responder = None


def test_an_answer_the_robot_did_not_record_is_gone_when_it_speaks_again(world: World) -> None:
    answers = iter([1, 2])
    world.speech_responder = lambda _w, _r, _t: MicAudio(16_000, np.full(160, next(answers), dtype=np.int16))
    world.on_speech("r1", "Thank you. Help is on the way.")  # the reply is never listened to
    world.on_speech("r1", "Can you hear me?")
    assert world.listen("r1", 1.0).samples.tolist() == [2] * 160  # the answer to this question
    assert not world.listen("r1", 0.5).samples.any()
    world.speech_responder = None


def test_raising_the_arm_moves_it_up(world: World) -> None:
    before = float(world.model.geom("victim_v1_arm").pos[2])
    world.set_arm_raised("v1", True)
    assert float(world.model.geom("victim_v1_arm").pos[2]) > before + 0.3
    world.set_arm_raised("v1", False)
    with pytest.raises(KeyError, match="victim_id"):
        world.set_arm_raised("nobody", True)


def test_bad_robot_lists_are_rejected_naming_the_field() -> None:
    with pytest.raises(ValueError, match="robots"):
        build_mjcf(small_scene(), [])
    with pytest.raises(ValueError, match="robots"):
        build_mjcf(small_scene(), [RobotStart("a", 1, 1), RobotStart("a", 2, 2)])


def test_transport_frames_round_trip_and_keys_follow_the_architecture() -> None:
    assert sim_key("robot-1", "cmd_vel") == "artemis/sim/robot/robot-1/cmd_vel"
    header, body = unpack(pack({"t": 1.5}, b"\xff\xd8jpeg"))
    assert header == {"t": 1.5} and body == b"\xff\xd8jpeg"
    with pytest.raises(ValueError, match="header"):
        unpack(b"\x00\x00\x00\x09{}")


def test_victim_in_front_ignores_people_behind(world: World) -> None:
    x, y, yaw = world.pose("r1")
    assert world.victim_in_front("r1", max_range_m=4.0) is not None
    assert abs(yaw) < 0.1 and x < 4 and not math.isnan(y)


def _upper_body_width_px(turn_rad: float) -> int:
    """Widest row of the top third of a standing figure 3 m ahead, against the empty site."""
    frames = []
    for victims in (
        [],
        [
            SceneVictim(
                victim_id="v",
                x_m=4.3,
                y_m=5,
                posture="standing",
                walks=False,
                responsive=True,
                facing_rad=math.remainder(math.pi + turn_rad, math.tau),
            )
        ],
    ):
        scene = Scene(name="side", seed=0, width_m=10, height_m=10, rubble=[], victims=victims)
        w = World(scene, [RobotStart("r1", 1.0, 5.0, 0.0)])
        frames.append(w.render("r1").astype(int))
        w.close()
    figure = np.abs(frames[1] - frames[0]).sum(axis=2) > 30
    rows = np.flatnonzero(figure.any(axis=1))
    top = figure[rows[0] : rows[0] + (rows[-1] - rows[0]) // 3]
    return int(top.sum(axis=1).max())


def test_a_figure_seen_side_on_still_shows_a_torso() -> None:
    # A person does not vanish edge-on: seen from the side the torso is ~0.24 m of a 0.56 m front.
    front, side = _upper_body_width_px(0.0), _upper_body_width_px(math.pi / 2)
    assert side >= 0.3 * front, (side, front)
