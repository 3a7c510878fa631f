"""The simulated MCI site: MuJoCo physics, every robot's sensors, and the hooks for speech.

One ``World`` holds the scene and all robots. It is not thread-safe: the world server calls it
from one thread (or under a lock). Hooks for the interview (issue #7):

* ``World.speech_responder`` — set it to a callable ``(world, robot_id, text) -> MicAudio | None``.
  When a robot speaks, ``World.on_speech`` calls it; whatever audio it returns is queued for that
  robot's microphone, and ``World.listen`` hands it out (silence when nothing is queued). Sound is
  live: what the robot did not record before it spoke again is gone, so a reply to the closing
  words ("Thank you, help is on the way") cannot turn up as the next victim's first answer. Use
  ``World.victim_in_front(robot_id)`` to learn which victim the robot is talking to.
* ``World.set_arm_raised(victim_id, raised)`` — moves the victim's arm box in the rendered image.
  BlazePose does not take that box for an arm: it reads the person off the photo, whose wrists are
  out of frame or held still, so the robot's arm check comes out "cannot tell". Session 26 tried
  photo variants with the photo's own arm warped up, a wider canvas and a pasted limb, rendered at
  1-3 m standing, sitting and lying: 3 of 45 cases read as a raised arm, none held at the next
  distance, and at the 1 m interview distance a standing figure's shoulders are above the view.
"""

import math
import os
import random
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass

os.environ.setdefault("MUJOCO_GL", "egl")  # headless CPU rendering (stack-notes); before mujoco loads

import mujoco
import numpy as np
import numpy.typing as npt

from artemis_sim.figures import arm_centre
from artemis_sim.mjcf import (
    CAMERA_HEIGHT,
    CAMERA_WIDTH,
    RANGE_MAX_M,
    RobotStart,
    build_mjcf,
    horizontal_fov_rad,
)
from artemis_sim.noise import (
    ImuErrorState,
    ImuNoiseModel,
    OdometryErrorState,
    OdometryNoiseModel,
    RangeNoiseModel,
    noisy_range,
)
from artemis_sim.scene import Scene, SceneVictim

MIC_RATE_HZ = 16_000
WORDS_PER_S = 2.5  # a slow, clear robot voice


@dataclass(frozen=True)
class MicAudio:
    sample_rate_hz: int
    samples: npt.NDArray[np.int16]


@dataclass(frozen=True)
class ImuSample:
    t: float
    gyro_rad_s: tuple[float, float, float]
    accel_m_s2: tuple[float, float, float]
    body_velocity_m_s: tuple[float, float] = (0.0, 0.0)  # leg odometry: forward, left


SpeechResponder = Callable[["World", str, str], MicAudio | None]


def speech_duration_s(text: str) -> float:
    return 0.3 + len(text.split()) / WORDS_PER_S


class World:
    def __init__(
        self,
        scene: Scene,
        robots: list[RobotStart],
        *,
        seed: int = 0,
        imu_noise: ImuNoiseModel | None = None,
        range_noise: RangeNoiseModel | None = None,
        odometry_noise: OdometryNoiseModel | None = None,
    ) -> None:
        xml, assets = build_mjcf(scene, robots)
        self.scene = scene
        self.robot_ids = [r.robot_id for r in robots]
        self.model = mujoco.MjModel.from_xml_string(xml, assets)
        self.data = mujoco.MjData(self.model)
        self._rng = random.Random(seed)
        self._range_noise = range_noise or RangeNoiseModel()
        noise = imu_noise or ImuNoiseModel()
        self._imu = {rid: ImuErrorState(noise, random.Random(f"{seed}:{rid}")) for rid in self.robot_ids}
        legs = odometry_noise or OdometryNoiseModel()
        self._legs = {
            rid: OdometryErrorState(legs, random.Random(f"{seed}:{rid}:legs")) for rid in self.robot_ids
        }
        self._commands = {rid: (0.0, 0.0, 0.0) for rid in self.robot_ids}
        self._mic: dict[str, deque[MicAudio]] = {rid: deque() for rid in self.robot_ids}
        self._victims = {v.victim_id: v for v in scene.victims}
        self.speech_responder: SpeechResponder | None = None
        self.spoken: list[tuple[float, str, str]] = []  # (t, robot_id, text), for tests and logs
        self._renderer: mujoco.Renderer | None = None
        self._view = mujoco.MjvOption()
        self._view.sitegroup[:] = 0  # sensor sites are not part of the picture
        for start in robots:  # the start heading is the yaw joint's value, so slides stay site-aligned
            self.data.joint(f"{start.robot_id}_yaw").qpos = start.yaw_rad
        mujoco.mj_forward(self.model, self.data)

    # --- physics ------------------------------------------------------------------------------

    @property
    def time_s(self) -> float:
        return float(self.data.time)

    def _check(self, robot_id: str) -> None:
        if robot_id not in self._commands:
            raise KeyError(f"robot_id: no robot {robot_id!r} in this world")

    def set_command(self, robot_id: str, vx_m_s: float, vy_m_s: float, yaw_rate_rad_s: float) -> None:
        """Body-frame velocity command, held until the next one (as the Go1's HighCmd)."""
        self._check(robot_id)
        self._commands[robot_id] = (vx_m_s, vy_m_s, yaw_rate_rad_s)

    def step(self, seconds: float) -> None:
        for _ in range(max(1, round(seconds / self.model.opt.timestep))):
            for rid, (vx, vy, wz) in self._commands.items():
                yaw = self.pose(rid)[2]
                c, s = math.cos(yaw), math.sin(yaw)
                self.data.actuator(f"{rid}_vx").ctrl = c * vx - s * vy
                self.data.actuator(f"{rid}_vy").ctrl = s * vx + c * vy
                self.data.actuator(f"{rid}_wz").ctrl = wz
            mujoco.mj_step(self.model, self.data)

    def pose(self, robot_id: str) -> tuple[float, float, float]:
        """Ground truth (x, y, yaw) of a robot in the site frame."""
        self._check(robot_id)
        body = self.model.body(robot_id)  # the slide joints are offsets from the start position
        j = self.data.joint
        x = float(body.pos[0] + j(f"{robot_id}_x").qpos[0])
        y = float(body.pos[1] + j(f"{robot_id}_y").qpos[0])
        return x, y, math.remainder(float(j(f"{robot_id}_yaw").qpos[0]), math.tau)

    # --- sensors ------------------------------------------------------------------------------

    def render(self, robot_id: str) -> npt.NDArray[np.uint8]:
        """The robot's forward camera, 640x480 RGB."""
        self._check(robot_id)
        if self._renderer is None:
            self._renderer = mujoco.Renderer(self.model, CAMERA_HEIGHT, CAMERA_WIDTH)
        self._renderer.update_scene(self.data, camera=f"{robot_id}_camera", scene_option=self._view)
        return np.asarray(self._renderer.render(), dtype=np.uint8)

    @staticmethod
    def camera_fov_rad() -> float:
        return horizontal_fov_rad()

    def range_m(self, robot_id: str) -> float | None:
        """The nearest echo in the ranger's narrow cone, with noise; None when nothing is in reach."""
        self._check(robot_id)
        hits = [float(self.data.sensor(f"{robot_id}_range{k}").data[0]) for k in range(3)]
        hits = [h for h in hits if 0 <= h < RANGE_MAX_M]
        if not hits:
            return None
        return min(RANGE_MAX_M, noisy_range(min(hits), self._range_noise, self._rng))

    def true_range_m(self, robot_id: str) -> float | None:
        hits = [float(self.data.sensor(f"{robot_id}_range{k}").data[0]) for k in range(3)]
        hits = [h for h in hits if 0 <= h < RANGE_MAX_M]
        return min(hits) if hits else None

    def imu(self, robot_id: str) -> ImuSample:
        """Gyro (rad/s), accelerometer (m/s^2, gravity included) and leg-odometry velocity (m/s), in
        the body frame, with errors."""
        self._check(robot_id)
        g = self.data.sensor(f"{robot_id}_gyro").data
        a = self.data.sensor(f"{robot_id}_accel").data
        gyro, accel = self._imu[robot_id].corrupt(
            self.time_s, (float(g[0]), float(g[1]), float(g[2])), (float(a[0]), float(a[1]), float(a[2]))
        )
        return ImuSample(
            t=self.time_s, gyro_rad_s=gyro, accel_m_s2=accel, body_velocity_m_s=self._legs_say(robot_id)
        )

    def _legs_say(self, robot_id: str) -> tuple[float, float]:
        j = self.data.joint
        vx, vy = float(j(f"{robot_id}_x").qvel[0]), float(j(f"{robot_id}_y").qvel[0])
        yaw = self.pose(robot_id)[2]
        c, s = math.cos(yaw), math.sin(yaw)  # site frame -> body frame
        return self._legs[robot_id].corrupt((c * vx + s * vy, -s * vx + c * vy))

    # --- speech and victims -------------------------------------------------------------------

    def on_speech(self, robot_id: str, text: str) -> float:
        """The robot said ``text``; ask the responder for an answer to queue. Returns the speech time."""
        self._check(robot_id)
        self.spoken.append((self.time_s, robot_id, text))
        self._mic[robot_id].clear()
        if self.speech_responder is not None:
            answer = self.speech_responder(self, robot_id, text)
            if answer is not None:
                self._mic[robot_id].append(answer)
        return speech_duration_s(text)

    def queue_audio(self, robot_id: str, audio: MicAudio) -> None:
        self._check(robot_id)
        self._mic[robot_id].append(audio)

    def listen(self, robot_id: str, seconds: float) -> MicAudio:
        """The next queued audio for this robot's microphone (cut to ``seconds``), else silence."""
        self._check(robot_id)
        limit = max(1, int(seconds * MIC_RATE_HZ))
        if self._mic[robot_id]:
            clip = self._mic[robot_id].popleft()
            cut = int(seconds * clip.sample_rate_hz)
            return MicAudio(clip.sample_rate_hz, clip.samples[:cut])
        return MicAudio(MIC_RATE_HZ, np.zeros(limit, dtype=np.int16))

    def victim(self, victim_id: str) -> SceneVictim:
        if victim_id not in self._victims:
            raise KeyError(f"victim_id: no victim {victim_id!r} in this scene")
        return self._victims[victim_id]

    def victim_in_front(
        self, robot_id: str, max_range_m: float = 3.0, max_angle_rad: float = math.radians(60)
    ) -> SceneVictim | None:
        """The nearest victim within reach and in front of the robot (whom it is talking to)."""
        x, y, yaw = self.pose(robot_id)
        best: tuple[float, SceneVictim] | None = None
        for v in self.scene.victims:
            d = math.hypot(v.x_m - x, v.y_m - y)
            bearing = math.remainder(math.atan2(v.y_m - y, v.x_m - x) - yaw, math.tau)
            if d <= max_range_m and abs(bearing) <= max_angle_rad and (best is None or d < best[0]):
                best = (d, v)
        return best[1] if best else None

    def set_arm_raised(self, victim_id: str, raised: bool) -> None:
        """Move the victim's arm up (or back down) in the rendered world."""
        victim = self.victim(victim_id)
        self.model.geom(f"victim_{victim_id}_arm").pos = arm_centre(victim, raised)
        mujoco.mj_forward(self.model, self.data)

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
