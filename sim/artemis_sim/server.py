"""The world process: physics in real time (or faster), every robot's sensors published on Zenoh.

One thread owns the ``World`` (MuJoCo rendering must stay on the thread that made the context);
Zenoh callbacks only queue commands and answer speech/mic queries under the same lock.
"""

import logging
import threading
import time
from typing import Any

import cv2

from artemis_sim.battery import DEFAULT_ENDURANCE_S, charge_pct
from artemis_sim.transport import dumps, loads, pack, sim_key
from artemis_sim.world import World

log = logging.getLogger("artemis_sim.server")


class WorldServer:
    def __init__(
        self,
        world: World,
        session: Any,
        *,
        camera_hz: float = 15.0,
        sensor_hz: float = 50.0,
        time_scale: float = 1.0,
        jpeg_quality: int = 90,
        battery_endurance_s: float = DEFAULT_ENDURANCE_S,
    ) -> None:
        self.world = world
        self._endurance_s = battery_endurance_s
        self._zenoh = session
        self._camera_period = 1.0 / camera_hz
        self._sensor_period = 1.0 / sensor_hz
        self._scale = time_scale
        self._quality = jpeg_quality
        self._lock = threading.Lock()
        self._declared: list[Any] = []
        self._publishers: dict[str, Any] = {}

    def _declare(self) -> None:
        for rid in self.world.robot_ids:
            for device in ("camera", "range", "imu"):
                self._publishers[f"{rid}/{device}"] = self._zenoh.declare_publisher(sim_key(rid, device))
            self._declared.append(self._zenoh.declare_subscriber(sim_key(rid, "cmd_vel"), self._on_cmd(rid)))
            self._declared.append(self._zenoh.declare_queryable(sim_key(rid, "speaker"), self._on_speak(rid)))
            self._declared.append(self._zenoh.declare_queryable(sim_key(rid, "mic"), self._on_mic(rid)))
            self._declared.append(self._zenoh.declare_queryable(sim_key(rid, "touch"), self._on_touch(rid)))

    def _on_cmd(self, rid: str) -> Any:
        def handle(sample: Any) -> None:
            try:
                cmd = loads(sample.payload.to_bytes())
                vx, vy, wz = float(cmd["vx"]), float(cmd["vy"]), float(cmd["yaw_rate"])
            except (ValueError, KeyError, TypeError) as exc:
                log.warning("ignored a malformed cmd_vel for %s: %s", rid, exc)
                return
            with self._lock:
                self.world.set_command(rid, vx, vy, wz)

        return handle

    def _on_speak(self, rid: str) -> Any:
        def handle(query: Any) -> None:
            text = str(loads(query.payload.to_bytes()).get("text", "")) if query.payload else ""
            with self._lock:
                duration = self.world.on_speech(rid, text)
            query.reply(query.key_expr, dumps({"duration_s": duration}))

        return handle

    def _on_mic(self, rid: str) -> Any:
        def handle(query: Any) -> None:
            seconds = float(loads(query.payload.to_bytes()).get("seconds", 1.0)) if query.payload else 1.0
            with self._lock:
                clip = self.world.listen(rid, seconds)
            body = clip.samples.astype("<i2").tobytes()
            query.reply(query.key_expr, pack({"sample_rate_hz": clip.sample_rate_hz}, body))

        return handle

    def _on_touch(self, rid: str) -> Any:
        """Whom the robot is really beside (its true pose): what a contact vitals sensor would touch."""

        def handle(query: Any) -> None:
            with self._lock:
                victim = self.world.victim_in_front(rid)
            query.reply(query.key_expr, dumps({"victim_id": victim.victim_id if victim else None}))

        return handle

    def _publish_sensors(self) -> None:
        for rid in self.world.robot_ids:
            imu = self.world.imu(rid)
            t = self.world.time_s
            self._publishers[f"{rid}/imu"].put(
                dumps(
                    {
                        "t": t,
                        "gyro": list(imu.gyro_rad_s),
                        "accel": list(imu.accel_m_s2),
                        "velocity": list(imu.body_velocity_m_s),
                        "battery_pct": charge_pct(
                            t, self._endurance_s
                        ),  # as a Go1's state carries its pack's
                    }
                )
            )
            self._publishers[f"{rid}/range"].put(
                dumps({"t": t, "range_m": self.world.range_m(rid), "max_range_m": 4.0})
            )

    def _publish_camera(self) -> None:
        for rid in self.world.robot_ids:
            rgb = self.world.render(rid)
            ok, jpeg = cv2.imencode(
                ".jpg", cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR), [cv2.IMWRITE_JPEG_QUALITY, self._quality]
            )
            if ok:
                header = {"t": self.world.time_s, "fov": self.world.camera_fov_rad()}
                self._publishers[f"{rid}/camera"].put(pack(header, bytes(jpeg.tobytes())))

    def run(self, stop: threading.Event, duration_s: float | None = None) -> None:
        """Step the world in time with the wall clock (times time_scale) until stop is set."""
        self._declare()
        start_wall, start_sim = time.monotonic(), self.world.time_s
        next_sensor, next_camera = start_sim, start_sim
        try:
            while not stop.is_set():
                target = start_sim + (time.monotonic() - start_wall) * self._scale
                if duration_s is not None and target - start_sim > duration_s:
                    break
                with self._lock:
                    if self.world.time_s < target:
                        self.world.step(min(self._sensor_period, target - self.world.time_s))
                    if self.world.time_s >= next_sensor:
                        self._publish_sensors()
                        next_sensor += self._sensor_period
                    camera_due = self.world.time_s >= next_camera
                    if camera_due:
                        self._publish_camera()
                        next_camera = max(next_camera + self._camera_period, self.world.time_s)
                if not camera_due and self.world.time_s >= target:
                    time.sleep(0.002)
        finally:
            for item in self._declared:
                item.undeclare()
            for publisher in self._publishers.values():
                publisher.undeclare()
