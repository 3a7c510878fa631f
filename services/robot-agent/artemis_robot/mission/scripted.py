"""The walking-skeleton mission: replay a path through a scene's victims and report each one.

It stands in for search, perception and interview (issues #6 and #7) while publishing the real
contract messages through the real outbox, so every seam downstream is exercised. Its detections
and vitals say ``scripted`` so no one can mistake them for sensed values. It obeys the command
post's standing orders as the search does (mission/orders.py): held, it stands; called back, it
walks straight back to its start and stands there; released, it goes on with the next victim.
It does not go back on its own when its replay is done. Stopped, it stands where it is and its last
status says so, as the search's does (mission/agent.py).
"""

import hashlib
import math
import threading
import time
from collections.abc import Callable
from typing import Any

from artemis_robot.mission.orders import StandingOrders
from artemis_robot.mission.route import leg, nearest_neighbour_order, standoff
from artemis_shared.messages import (
    InterviewStatus,
    Measurement,
    PersonDetection,
    Pose2D,
    PoseSample,
    RobotMessage,
    RobotMode,
    RobotStatus,
    SitePoint,
    TrackSample,
    VictimReport,
    VitalsReading,
)
from artemis_shared.timeutil import utc_now
from artemis_sim.scene import Scene, SceneVictim

STANDOFF_M = 1.0
IDENTIFIER_MAX_CHARS = 64  # an Identifier in the contract (artemis_shared.messages)
_DIGEST_CHARS = 16  # hex: 64 bits of the victim id's SHA-256
_VITALS = (
    "heart_rate_bpm",
    "resp_rate_per_min",
    "spo2_pct",
    "systolic_bp_mmhg",
    "diastolic_bp_mmhg",
    "temperature_c",
)


def encounter_id_for_victim(robot_id: str, victim_id: str) -> str:
    """The id of the replay's encounter with a scene victim: f"{robot_id}-{victim_id}" when that is a
    contract Identifier; else the head of the victim id and a digest of all of it, so it is still the
    same id after a restart and distinct per victim. A robot id of up to 47 characters leaves room
    (config.ROBOT_ID_MAX_CHARS allows 43)."""
    plain = f"{robot_id}-{victim_id}"
    if len(plain) <= IDENTIFIER_MAX_CHARS:
        return plain
    digest = hashlib.sha256(victim_id.encode()).hexdigest()[:_DIGEST_CHARS]
    head = victim_id[: IDENTIFIER_MAX_CHARS - len(robot_id) - len("-.") - _DIGEST_CHARS]
    return f"{robot_id}-{head}.{digest}" if head else f"{robot_id}-{digest}"


class ScriptedMission:
    def __init__(
        self,
        scene: Scene,
        incident_id: str,
        robot_id: str,
        next_seq: Callable[[], int],
        publish: Callable[[RobotMessage], None],
        *,
        speed_m_s: float,
        time_scale: float,
        status_period_s: float,
        start: tuple[float, float] = (1.0, 1.0),
        orders: StandingOrders | None = None,
    ) -> None:
        self._scene, self._publish, self._next_seq = scene, publish, next_seq
        self._ids = {"incident_id": incident_id, "robot_id": robot_id}
        self._speed, self._scale, self._status_period = speed_m_s, time_scale, status_period_s
        self._pose = Pose2D(x_m=start[0], y_m=start[1], yaw_rad=0.0)
        self._start, self._orders = start, orders
        self._track: list[PoseSample] = []
        self._mode = RobotMode.SEARCHING
        self._last_status = 0.0
        self._reported = 0
        self._last_error: str | None = None

    def _envelope(self) -> dict[str, Any]:
        return {**self._ids, "seq": self._next_seq()}

    def run(self, stop: threading.Event) -> None:
        here = (self._pose.x_m, self._pose.y_m)
        victims = self._scene.victims
        for index in nearest_neighbour_order(here, [(v.x_m, v.y_m) for v in victims]):
            if stop.is_set() or not self._visit(victims[index], stop):
                break
        if self._reported == len(victims):
            self._mode = RobotMode.DONE
        else:
            self._stopped(len(victims))
        self._flush_track()
        self._send_status()

    def _stopped(self, victims: int) -> None:
        """Stopped before the replay was done: it stands where it is, and says so (back at the
        start on a call back, it says only that, as the search does)."""
        here = (self._pose.x_m, self._pose.y_m)
        if self._orders is not None and self._orders.returning and math.dist(here, self._start) < 0.1:
            self._mode = RobotMode.RETURNED
            return
        self._mode = RobotMode.IDLE
        self._last_error = (
            f"mission stopped with {self._reported} of {victims} victims reported: standing where it is"
        )

    def _visit(self, victim: SceneVictim, stop: threading.Event) -> bool:
        """Walk up to the victim and report them; False when stopped first."""
        while not self._walk_to(victim, stop):  # stopped, or interrupted by an order: obey, walk on
            if stop.is_set():
                return False
            self._obey(stop)
        if stop.is_set():
            return False
        self._mode = RobotMode.INTERVIEWING
        self._flush_track()
        self._report(victim)
        self._reported += 1
        return True

    def _walk_to(self, victim: SceneVictim, stop: threading.Event) -> bool:
        """Walk up to the victim; False when stopped or an order came first."""
        self._mode = RobotMode.APPROACHING
        here = (self._pose.x_m, self._pose.y_m)
        goal = standoff(here, (victim.x_m, victim.y_m), STANDOFF_M)
        return self._walk(here, goal, stop, lambda: not self._ordered())

    def _walk(
        self,
        here: tuple[float, float],
        goal: tuple[float, float],
        stop: threading.Event,
        go_on: Callable[[], bool],
    ) -> bool:
        dt = 0.2
        for x, y, yaw in leg(here, goal, self._speed, dt):
            if stop.wait(dt / self._scale) or not go_on():
                return False
            self._move(x, y, yaw)
        return True

    def _ordered(self) -> bool:
        return self._orders is not None and (self._orders.held or self._orders.returning)

    def _obey(self, stop: threading.Event) -> None:
        """Held: stand. Called back: walk back to the start, then stand there. Until neither."""
        assert self._orders is not None
        orders = self._orders
        while self._ordered() and not stop.is_set():
            here = (self._pose.x_m, self._pose.y_m)
            if orders.held or math.dist(here, self._start) < 0.1:
                self._mode = RobotMode.HELD if orders.held else RobotMode.RETURNED
                self._send_status()
                stop.wait(self._status_period / self._scale)
                continue
            self._mode = RobotMode.RETURNING
            self._send_status()
            self._walk(here, self._start, stop, lambda: orders.returning and not orders.held)
            self._flush_track()

    def _move(self, x: float, y: float, yaw: float) -> None:
        self._pose = Pose2D(x_m=x, y_m=y, yaw_rad=math.remainder(yaw, math.tau))
        self._track.append(PoseSample(t=utc_now(), pose=self._pose, source="scripted"))
        if time.monotonic() - self._last_status >= self._status_period / self._scale:
            self._send_status()
            self._flush_track()

    def _send_status(self) -> None:
        self._last_status = time.monotonic()
        self._publish(
            RobotStatus(
                **self._envelope(),
                pose=self._pose,
                battery_pct=100.0,
                mode=self._mode,
                last_error=self._last_error,
            )
        )

    def _flush_track(self) -> None:
        if self._track:
            self._publish(TrackSample(**self._envelope(), samples=self._track))
            self._track = []

    def _report(self, victim: SceneVictim) -> None:
        encounter = encounter_id_for_victim(self._ids["robot_id"], victim.victim_id)
        range_m = math.dist((self._pose.x_m, self._pose.y_m), (victim.x_m, victim.y_m))
        bearing = math.remainder(
            math.atan2(victim.y_m - self._pose.y_m, victim.x_m - self._pose.x_m) - self._pose.yaw_rad,
            math.tau,
        )
        where = SitePoint(x_m=victim.x_m, y_m=victim.y_m)
        detection = PersonDetection(
            **self._envelope(),
            encounter_id=encounter,
            detector="scripted",
            bearing_rad=bearing,
            range_m=range_m,
            range_source="none",
            robot_pose=self._pose,
            position=where,
            confidence=1.0,
        )
        self._publish(detection)
        vitals = self._scripted_vitals(victim, encounter)
        for reading in vitals:
            self._publish(reading)
        self._publish(
            VictimReport(
                **self._envelope(),
                encounter_id=encounter,
                location=where,
                detection=detection,
                vitals=vitals,
                age_years=victim.record.age_years if victim.record else None,
                interview=InterviewStatus.NOT_HELD,  # the replay asks nothing
            )
        )

    def _scripted_vitals(self, victim: SceneVictim, encounter: str) -> list[VitalsReading]:
        if victim.record is None:
            return []
        values = {name: getattr(victim.record, name) for name in _VITALS}
        fields = {name: Measurement(value=v) for name, v in values.items() if v is not None}
        if not fields:
            return []
        return [
            VitalsReading(
                **self._envelope(), encounter_id=encounter, sensor="scripted-scene-record", **fields
            )
        ]
