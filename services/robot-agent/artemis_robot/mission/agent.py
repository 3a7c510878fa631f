"""The search mission: search -> approach -> arrived -> next, until the site is covered.

Every tick: read camera, ranger and IMU; dead-reckon; mark the camera footprint on the coverage
map; look for a person (BlazePose); step Algorithm 1. While searching, the planner's goal and the
walking controller drive. On arrival the agent asks the camera whether a person is in front
(mission/confirm.py), publishes the ``PersonDetection``, builds an ``Encounter`` and gives it to
the arrival handler (the interview, or the location-only default), then remembers where the person
is so it does not approach them twice. An arrival the camera did not confirm is held back until the
interview is over: unseen, silent and without a pulse it is rubble, not reported but ignored for a
while like an abandoned approach's target.

When the camera gives no frame, or the body's controller no state (range, IMU: a Go1's UDP
hiccup or reboot), the robot stands still, reports ``fault`` with the reason, keeps reporting, and
goes on where it was when readings return (mission time skips the outage, mission/clock.py); a stop
asked meanwhile ends the mission as usual. A camera lost or a controller silent during an
interview is reported when it happens (mission/watch.py); the interview goes on.

The command post's standing order (mission/orders.py) holds the robot where it is, or sends it back
to where it started; it also goes back on its own when its battery runs low and when the search is
done (navigation/homing.py), and reports ``returning``, then ``returned`` (``done`` after a search).
"""

import contextlib
import logging
import math
import threading
import time
from dataclasses import dataclass, field, replace
from datetime import datetime
from typing import Any, Literal

from artemis_robot.backend.base import (
    CameraFrame,
    CameraLostError,
    ImuReading,
    RangeReading,
    RobotBackend,
    SensorLostError,
    VelocityCommand,
)
from artemis_robot.control.approach import (
    STOP,
    ApproachConfig,
    ApproachState,
    Observation,
    Phase,
    next_search,
    resumed_after,
    step,
)
from artemis_robot.control.pace import FrameRate, PaceConfig, paced
from artemis_robot.localisation.dead_reckoning import DeadReckoner, Pose
from artemis_robot.localisation.drift import DriftModel
from artemis_robot.localisation.victim import location_uncertainty_m, pose_uncertainty_m, victim_position
from artemis_robot.mission.clock import MissionClock
from artemis_robot.mission.confirm import (
    ConfirmConfig,
    look_command,
    seen_just_before,
    sighting_fits,
    worth_reporting,
)
from artemis_robot.mission.encounter import ArrivalHandler, Encounter, NextSeq, Publish, encounter_id_for
from artemis_robot.mission.orders import StandingOrders
from artemis_robot.mission.watch import BodyWatch
from artemis_robot.navigation.follow import FollowConfig, PathFollower, mark_echo
from artemis_robot.navigation.homing import ReturnConfig, ReturnReason, WayBack, return_reason
from artemis_robot.perception.appearance import KEPT_VIEWS, Appearance, looks_different
from artemis_robot.perception.detector import (
    REGIONS,
    PersonDetector,
    Sighting,
    region_for_bearing,
    snapshot_jpeg,
)
from artemis_robot.search.coverage import CoverageMap
from artemis_robot.search.driver import DriverConfig, SearchDriver
from artemis_robot.search.peer_finds import PeerFinds
from artemis_robot.search.planners import Planner
from artemis_robot.search.revisit import sight_passes_near
from artemis_robot.search.shared import CoverageShare
from artemis_shared.messages import (
    PersonDetection,
    Pose2D,
    PoseSample,
    RobotMessage,
    RobotMode,
    RobotStatus,
    SitePoint,
    Snapshot,
    TrackSample,
)
from artemis_shared.timeutil import utc_now

log = logging.getLogger(__name__)
MAX_LOOKS = 3 * KEPT_VIEWS  # of one reached person, the newest kept: from three sides
TRACK_BATCH_MAX = 2000  # samples a TrackSample may carry (its contract's max_length)
_MODES = {
    Phase.SEARCH: RobotMode.SEARCHING,
    Phase.APPROACH: RobotMode.APPROACHING,
    Phase.ARRIVED: RobotMode.INTERVIEWING,
}


@dataclass(frozen=True)
class AgentConfig:
    approach: ApproachConfig = field(default_factory=ApproachConfig)
    follow: FollowConfig = field(default_factory=FollowConfig)
    # Camera footprint: ground this near counts as seen after one look. BlazePose's recall is
    # 0.67-0.83 at 3 m and 0.33-0.67 at 5 m (bench_detection); at 5 m the search marked 95% seen and
    # reached 7 of 18 people in bench_pacing's scenes, at 3 m 13 of 18 (in 149 simulated s, not 81).
    see_range_m: float = 3.0
    report_period_s: float = 1.0  # status and track batches (simulated/body time)
    # Stand still this long to learn the gyro bias: at the start, and again after every interview
    # (the body has stood still for a minute anyway). The bias wanders, and a heading dead-reckoned
    # on a stale one was off by a radian after ten minutes in the simulator's gyro; 3 s of samples
    # leave a third of the error 1 s did (white noise averages as 1/sqrt(n)).
    calibrate_s: float = 3.0
    drift: DriftModel = field(default_factory=DriftModel)  # the sensors' errors, for the stated uncertainty
    driver: DriverConfig = field(default_factory=DriverConfig)
    pace: PaceConfig = field(default_factory=PaceConfig)  # search no faster than the camera is watched
    revisit_radius_m: float = 1.5  # a line of sight this near a reported person is that person
    # ... unless they look unlike (perception/appearance.py); an approach begun for that reason that
    # arrives this near them was them after all. The arrival point on one body differs by side
    # (the echo meets its nearest part: a lying adult is 1.7 m long), the pose by a minute's drift.
    same_person_m: float = 1.0
    ignore_given_up_s: float = 120.0  # sightings toward an abandoned approach's target, ignored this long
    confirm: ConfirmConfig = field(default_factory=ConfirmConfig)  # is a person in front on arrival
    near_m: float = 2.5  # nearer than this, look at the whole frame
    homing: ReturnConfig = field(default_factory=ReturnConfig)  # when and how it goes back to its start
    max_duration_s: float = 3600.0  # of mission time, a hold not counted
    # Camera lost or controller silent: try again this often (wall-clock s), which is also the
    # status period meanwhile. A read that fails at once must not spin the loop; one that blocks
    # has waited already.
    camera_retry_s: float = 1.0


@dataclass(frozen=True)
class Senses:
    """One reading of the camera, ranger and IMU; the frame's time is mission time."""

    frame: CameraFrame
    ranged: RangeReading
    imu: ImuReading


@dataclass
class Found:
    """A person the agent reached, for its own bookkeeping and for tests and benchmarks."""

    encounter_id: str
    position: tuple[float, float]
    t: float
    # The person's torso colours, one per sighting on the way (arrays: not compared).
    looks: tuple[Appearance, ...] = field(default=(), compare=False)


class SearchMission:
    def __init__(
        self,
        backend: RobotBackend,
        planner: Planner,
        detector: PersonDetector,
        handler: ArrivalHandler,
        coverage: CoverageMap,
        ids: tuple[str, str],
        publish: Publish,
        next_seq: NextSeq,
        *,
        start: Pose,
        config: AgentConfig | None = None,
        share: CoverageShare | None = None,
        peers: PeerFinds | None = None,
        orders: StandingOrders | None = None,
    ) -> None:
        self.backend, self.planner, self.detector, self.handler = backend, planner, detector, handler
        self.coverage, self._publish, self._next_seq = coverage, publish, next_seq
        self._incident_id, self._robot_id = ids
        self.config = config or AgentConfig()
        self.reckoner = DeadReckoner(start, drift=self.config.drift)
        self._start = (start.x_m, start.y_m)
        self._way_back: WayBack | None = None  # going back to the start, or back there
        self._battery_low = False  # once low, low for the rest of the mission
        self._driver = SearchDriver(planner, PathFollower(self.config.follow), self.config.driver)
        self._share, self._peers, self._orders = share, peers, orders
        self._held = False  # standing still on the command post's order
        self._held_since = 0.0
        self._held_s = 0.0  # mission time spent held, which the maximum duration does not count
        self.held_ticks = 0
        self.state = ApproachState()
        self.found: list[Found] = []
        self._given_up: list[Found] = []  # targets of abandoned approaches and of non-persons, with when
        self.done = False
        # How run() ended: "over" (done, or out of time) or "stopped"; None while it runs.
        self._ended: Literal["over", "stopped"] | None = None
        self._cmd = STOP
        self._best: tuple[Sighting, CameraFrame, Pose] | None = None
        self._looks: list[Appearance] = []  # of the person approached, kept with them on arrival
        self._told_apart: list[Found] = []  # reached people the approached one looked unlike
        self._track: list[PoseSample] = []
        self._track_t: datetime | None = None  # the last sample's time
        self._last_report = -math.inf
        self.t = 0.0
        self._clock = MissionClock()
        self._fault: SensorLostError | None = None  # what the body lost, while it is lost
        self._battery_pct = 100.0  # the last charge the body told (the simulated one has none)
        self._stop = threading.Event()  # run() gives the real one
        self.frame_rate = FrameRate(self.config.pace.smoothing)
        self.paced_ticks = 0  # search ticks whose command the frame rate slowed
        self.search_ticks = 0

    # --- the loop -------------------------------------------------------------------------

    def calibrate(self) -> None:
        """Stand still and average the gyro: its bias now. The pose is held, not integrated."""
        self.backend.command(STOP)
        rates: list[float] = []
        t0: float | None = None
        while (senses := self._sense()) is not None:  # paces the wait at camera rate
            rates.append(senses.imu.gyro_rad_s[2])
            t0 = senses.frame.t if t0 is None else t0
            if senses.frame.t - t0 >= self.config.calibrate_s:
                self.reckoner.calibrate(senses.frame.t, rates)
                return
        # Asked to stop before the end: keep the bias learnt before.

    def run(self, stop: threading.Event) -> None:
        self._stop = stop
        self.calibrate()
        t_start = self.t = self.reckoner._t or 0.0
        try:
            while not stop.is_set() and not self._finished(t_start):
                self.tick()
        finally:
            self._stand_still()
        # The last status: what the body does from now on, not the phase it was in when stopped.
        self._ended = "stopped" if stop.is_set() else "over"
        self._report(force=True)

    def _stand_still(self) -> None:
        """The body's last command: a stand, on an error too (the reporting's shutdown that follows
        may wait seconds for acknowledgements, and a body keeps its last command meanwhile)."""
        try:
            self.backend.command(STOP)
        except Exception:  # the body itself failing: what it was raising matters more
            log.exception("robot %s: could not command the stand", self._robot_id)

    def _finished(self, t_start: float) -> bool:
        held_s = self._held_s + (self.t - self._held_since if self._held else 0.0)
        if self.t - t_start - held_s >= self.config.max_duration_s:
            return True
        trip = self._way_back
        back = trip is not None and (trip.arrived or trip.lost)
        return self.done and (back or not self.config.homing.when_done)

    def tick(self) -> None:
        senses = self._sense()
        if senses is None:  # asked to stop while the camera was lost or the controller silent
            return
        frame, ranged, imu = senses.frame, senses.ranged, senses.imu
        self.t = frame.t
        self.frame_rate.frame(frame.t)
        pose = self.reckoner.update(frame.t, imu.gyro_rad_s[2], self._cmd, imu.body_velocity_m_s)
        if self._hold_ordered():
            self._stand(pose)
            return
        self._observe_ground(pose, frame, ranged.range_m)
        if self._going_back(pose):
            self._drive_back(pose, ranged.range_m)
            return
        sighting = self._look(frame, pose)
        obs = Observation(
            t=frame.t,
            heading_rad=pose.yaw_rad,
            range_m=ranged.range_m,
            bearing_rad=sighting.bearing_rad if sighting else None,
            image_range_m=sighting.range_from_image_m if sighting else None,
        )
        self.state, cmd = step(self.state, obs, self.config.approach)
        if self.state.gave_up:
            self._give_up(pose)
        if self.state.phase is Phase.ARRIVED:
            self._arrive(pose, ranged.range_m)
            cmd = STOP
        elif cmd is None:
            self._forget_target()
            cmd = self._search_command(pose, ranged.range_m, frame.horizontal_fov_rad)
        self._cmd = cmd
        self.backend.command(cmd)
        self._note_track(pose)
        self._report()

    # --- parts of a tick -------------------------------------------------------------------

    def _hold_ordered(self) -> bool:
        held = self._orders is not None and self._orders.held
        if held != self._held:
            self._held = held
            if held:
                self._held_since = self.t
            else:
                self._resume_after_hold(self.t - self._held_since)
            self._report(force=True)  # the command post sees "held" (or its end) now
        return held

    def _resume_after_hold(self, paused: float) -> None:
        """A hold is not time spent approaching or driving to a goal. Nor is it being stuck: a
        follower that wanted to walk and saw no progress for its ``stuck_s`` mapped rubble ahead and
        backed off on release, so the walk goes on with a fresh one (it replans the same path)."""
        self._held_s += paused
        self.state = resumed_after(self.state, paused)
        self._driver.pause(paused)
        self._driver.follower = PathFollower(self.config.follow)
        if self._way_back is not None:
            self._way_back.follower = PathFollower(self.config.follow)

    def _stand(self, pose: Pose) -> None:
        """Held: stand still, keep reckoning and reporting; no search, no approach until released
        (an approach then goes on, or gives up if the person is out of sight)."""
        self.held_ticks += 1
        self._cmd = STOP
        self.backend.command(STOP)
        self._note_track(pose)
        self._report()

    def _going_back(self, pose: Pose) -> bool:
        """Whether to be on the way back (or standing at the start) now; sets off, or searches
        again when the order to go back was taken back."""
        self._battery_low = self._battery_low or self._battery_pct < self.config.homing.battery_pct
        ordered = self._orders is not None and self._orders.returning
        why = return_reason(ordered, self._battery_low, self.done, self.config.homing)
        if why is None:
            if self._way_back is not None:
                log.info("robot %s: no longer ordered back, searching again", self._robot_id)
                self._way_back = None
                self._report(force=True)
            return False
        if self._way_back is None:
            self._set_off(pose, why)
        return True

    def _set_off(self, pose: Pose, why: ReturnReason) -> None:
        self._way_back = WayBack(self._start, PathFollower(self.config.follow), self.config.homing)
        log.info(
            "robot %s going back to its start (%.1f, %.1f), %.1f m away: %s (battery %.0f%%)",
            self._robot_id,
            *self._start,
            self._way_back.distance_m(pose),
            why,
            self._battery_pct,
        )
        self.state = next_search(self.state)  # an approach under way is dropped: the order comes first
        self._driver.drop_goal()
        self._forget_target()
        self._report(force=True)

    def _drive_back(self, pose: Pose, range_m: float | None) -> None:
        trip = self._way_back
        assert trip is not None
        before = (trip.arrived, trip.lost)
        self._cmd = trip.command(self.t, pose, range_m, self.coverage)
        self.backend.command(self._cmd)
        self._note_track(pose)
        if (trip.arrived, trip.lost) != before:
            what = "back at its start" if trip.arrived else "no known way back" if trip.lost else "on its way"
            log.info("robot %s %s, at (%.1f, %.1f)", self._robot_id, what, pose.x_m, pose.y_m)
        self._report(force=(trip.arrived, trip.lost) != before)

    def _sense(self) -> Senses | None:
        """The next frame, stamped in mission time, with the range and IMU read after it, waiting
        as long as any of them gives none; None when asked to stop first."""
        while not self._stop.is_set():
            began = time.monotonic()
            try:
                frame = self.backend.camera()
                ranged, imu = self.backend.range(), self.backend.imu()
            except SensorLostError as error:
                self._sensor_lost(error)
                self._stop.wait(max(0.0, self.config.camera_retry_s - (time.monotonic() - began)))
                continue
            outage, self._fault = self._fault is not None, None
            if outage:
                log.info("robot %s: readings again, going on", self._robot_id)
                self._report(force=True)  # the operator sees the fault end now, not a period later
            # After an outage the frame takes the last frame's time, so dead reckoning integrates
            # nothing across the gap: the body stood (or was stood by its backend) meanwhile.
            frame = replace(frame, t=self._clock.time_of(frame.t, after_outage=outage))
            return Senses(frame, ranged, imu)
        return None

    def _sensor_lost(self, error: SensorLostError) -> None:
        """Stand still and tell the operator, on every failed read while the fault lasts."""
        if self._fault is None:
            log.warning(
                "robot %s: %s (%s); standing still until it is back", self._robot_id, error.what, error
            )
            if isinstance(error, CameraLostError):  # else no IMU to tell the stretch by
                self._reckon_blind_drive()
        self._fault = error
        self._cmd = STOP
        self.backend.command(STOP)  # again each time: a command sent over Zenoh may be lost
        self._report(force=True)

    def _reckon_blind_drive(self) -> None:
        """The robot drove on its last command until the camera timed out; the outage is cut out of
        mission time, so dead-reckon that stretch now, from the IMU's time and leg odometry."""
        if self._clock.last_t is None or self._cmd == STOP:
            return  # no frame yet, or standing (beside a victim, say): nothing driven to reckon
        try:
            imu = self.backend.imu()
        except SensorLostError:
            return  # the controller is silent too: nothing is known of that stretch, nothing is added
        t = self._clock.time_of(imu.t)
        self.reckoner.update(t, imu.gyro_rad_s[2], STOP, imu.body_velocity_m_s)

    def _observe_ground(self, pose: Pose, frame: CameraFrame, range_m: float | None) -> None:
        here = (pose.x_m, pose.y_m, pose.yaw_rad)
        self.coverage.mark_footprint(here, frame.horizontal_fov_rad, self.config.see_range_m)
        if self._share is not None:
            self._share.add(here)
        if self.state.phase is Phase.SEARCH:  # while approaching, the echo may be the person
            mark_echo(self.coverage, pose, range_m, self.config.follow)

    def _look(self, frame: CameraFrame, pose: Pose) -> Sighting | None:
        if self.state.phase is Phase.APPROACH:
            bearing = math.remainder(self.state.target_heading_rad - pose.yaw_rad, math.tau)
            near = (self.state.image_range_m or 99.0) < self.config.near_m
            region = region_for_bearing(bearing, near, frame.horizontal_fov_rad)
        else:
            region = self.detector.next_search_region()
        sighting = self.detector.detect(frame.rgb, frame.horizontal_fov_rad, region)
        if sighting is None:
            return None
        if self._already_found(pose, sighting):
            if self.state.phase is Phase.APPROACH and (them := self._told_apart_alike(sighting)) is not None:
                self._it_was_them(them)
            return None
        if self.state.phase is Phase.SEARCH:  # this sighting starts an approach
            self._told_apart = [f for f in self.found if self._on_line(pose, sighting, [f.position])]
            if self._told_apart:
                log.info(
                    "robot %s: a person on the line to %s looks unlike them: approaching",
                    self._robot_id,
                    ", ".join(f.encounter_id for f in self._told_apart),
                )
        if (
            self._best is None
            or sighting.box_px[3] - sighting.box_px[1] >= self._best[0].box_px[3] - self._best[0].box_px[1]
        ):
            self._best = (sighting, frame, pose)  # the largest view makes the best snapshot
        if sighting.appearance is not None and len(self._looks) < KEPT_VIEWS:
            self._looks.append(sighting.appearance)
        return sighting

    def _already_found(self, pose: Pose, sighting: Sighting) -> bool:
        """A sighting whose line of sight passes near a person already reached, by this robot or a
        peer, is that person, unless it looks unlike every view this robot kept of them
        (perception/appearance.py); one toward a target just given up is not worth starting again."""
        recent = [g.position for g in self._given_up if self.t - g.t < self.config.ignore_given_up_s]
        peers = self._peers.positions() if self._peers else []
        alike = [f.position for f in self.found if not looks_different(f.looks, sighting.appearance)]
        return self._on_line(pose, sighting, alike + peers + recent)

    def _on_line(self, pose: Pose, sighting: Sighting, people: list[tuple[float, float]]) -> bool:
        return sight_passes_near(
            (pose.x_m, pose.y_m),
            pose.yaw_rad + sighting.bearing_rad,
            max(sighting.range_from_image_m or 0.0, 4.0),
            people,
            self.config.revisit_radius_m,
        )

    def _give_up(self, pose: Pose) -> None:
        """Note where the abandoned target was, so the next sightings of it do not start it again."""
        reach = self.state.image_range_m or self.config.approach.arrive_range_m
        heading = self.state.target_heading_rad
        where = (pose.x_m + reach * math.cos(heading), pose.y_m + reach * math.sin(heading))
        log.info("robot %s gave up an approach toward (%.1f, %.1f)", self._robot_id, *where)
        self._given_up.append(Found("given-up", where, self.t))
        self.state = next_search(self.state)
        self._driver.drop_goal()

    def _search_command(self, pose: Pose, range_m: float | None, fov_rad: float) -> VelocityCommand:
        cmd = self._driver.command(self.t, pose, range_m, self.coverage)
        if cmd is None:
            self.done = True
            return STOP
        gap = self.frame_rate.gap_s
        slowed = paced(cmd, None if gap is None else gap * len(REGIONS), fov_rad, self.config.pace)
        self.search_ticks += 1
        if slowed != cmd:
            if self.paced_ticks == 0:
                log.warning(
                    "robot %s processes %.1f frames/s: searching slower so the camera still sees "
                    "the ground it passes",
                    self._robot_id,
                    1.0 / (gap or 1.0),
                )
            self.paced_ticks += 1
        return slowed

    def _arrive(self, pose: Pose, range_m: float | None) -> None:
        # Stand now: a body keeps its last command (the Go1's link re-sends it), and the interview
        # would otherwise walk the robot into the person and turn it, unreckoned, throughout.
        self.backend.command(STOP)
        reach = range_m if range_m is not None else self.config.approach.arrive_range_m
        x, y = victim_position(pose, reach)
        if (known := self._back_beside((x, y))) is not None:
            self._not_again(known, (x, y))
            return
        # Named by its detection's seq, which the outbox keeps across restarts: a count kept in memory
        # began again at p1 after a restart, and the hub, which knows an encounter by robot and id,
        # filed the next person found under the first one's record.
        seq = self._next_seq()
        encounter_id = encounter_id_for(self._robot_id, seq)
        # Of the pose the person is placed from: backing away to look undoes part of the drift's
        # swing in the covariance, and the person's stated spread came out smaller than it is.
        spread_m = location_uncertainty_m(self.reckoner.uncertainty, pose, reach, self.reckoner.distance_m)
        last_seen_s = self.t - self.state.last_seen_t  # before the arrival look moves the clock on
        seen = self._person_in_front(range_m)
        held: list[RobotMessage] = []
        # What the camera did not confirm waits for the interview's and the vitals' word.
        publish = self._publish if seen else held.append
        detection = self._detection(encounter_id, seq, pose, reach, (x, y))
        publish(detection)
        encounter = Encounter(
            encounter_id=encounter_id,
            detection=detection,
            robot_pose=self._pose2d(pose),
            victim_position=SitePoint(x_m=x, y_m=y),
            location_uncertainty_m=spread_m,
            landmarks_at_arrival=detection.landmarks,
        )
        log.info(
            "robot %s arrived beside %s at (%.1f, %.1f), echo %s m, target last seen %.1f s before; %s",
            self._robot_id,
            encounter_id,
            x,
            y,
            "none" if range_m is None else f"{range_m:.2f}",
            last_seen_s,
            "a person in view" if seen else "no person in view: held back until the interview",
        )
        self._report(force=True)
        self._cmd = STOP  # it stands beside the victim from here on
        watched = BodyWatch(self.backend, self._sensor_lost, self._sensor_back, self.config.camera_retry_s)
        self.handler.handle(watched, encounter, publish, self._next_seq)
        self._settle_arrival(seen, held, Found(encounter_id, (x, y), self.t, tuple(self._looks)))
        self.calibrate()  # still beside the victim: re-learn the wandering gyro bias
        self.frame_rate.pause()
        self.state = next_search(self.state)
        self._driver.drop_goal()
        self._forget_target()

    def _forget_target(self) -> None:
        self._best = None
        self._looks = []
        self._told_apart = []

    def _told_apart_alike(self, sighting: Sighting) -> Found | None:
        looks = sighting.appearance
        if looks is None:
            return None
        return next((f for f in self._told_apart if not looks_different(f.looks, looks)), None)

    def _it_was_them(self, known: Found) -> None:
        """An approach begun because the target looked unlike someone reached ends as soon as a
        view of it looks like them (the same person seen from another side often looks unlike the
        views kept from one, bench_appearance). The approach's views were theirs: kept with them,
        a sighting from this side no longer sets out again."""
        log.info(
            "robot %s: the person approached looks like %s after all: searching on",
            self._robot_id,
            known.encounter_id,
        )
        self._search_on_as_them(known)

    def _search_on_as_them(self, known: Found) -> None:
        """The approach was to ``known``: its views are kept with them, and the search goes on."""
        index = self.found.index(known)
        self.found[index] = replace(known, looks=(*known.looks, *self._looks)[-MAX_LOOKS:])
        self.state = next_search(self.state)
        self._forget_target()

    def _back_beside(self, where: tuple[float, float]) -> Found | None:
        """The reached person this arrival is beside, when the approach set out only because the
        target looked unlike them: a person seen from another side can look unlike their views."""
        near = [f for f in self._told_apart if math.dist(f.position, where) < self.config.same_person_m]
        return min(near, key=lambda f: math.dist(f.position, where), default=None)

    def _not_again(self, known: Found, where: tuple[float, float]) -> None:
        """Not interviewed twice: this side's views are kept with them, and the search goes on."""
        log.info(
            "robot %s: back beside %s, %.1f m from where they were reported; they only looked unlike "
            "themselves from here: not asked again",
            self._robot_id,
            known.encounter_id,
            math.dist(known.position, where),
        )
        self._search_on_as_them(known)
        self._driver.drop_goal()

    def _person_in_front(self, echo_m: float | None) -> bool:
        """The camera's word: the target seen just before the arrival, else a person ahead in the
        whole frame while the robot stands, then backs away (``confirm.look_command``)."""
        cfg = self.config.confirm
        bearing = self.state.target_heading_rad - self.reckoner.pose.yaw_rad
        fresh = seen_just_before(self.state.last_seen_t, self.t, cfg)
        if fresh and sighting_fits(bearing, self.state.image_range_m, echo_m, cfg):
            return True
        return self._look_ahead()

    def _look_ahead(self) -> bool:
        """Stand, then back away slowly, looking with the whole frame for a person ahead. A hold
        ordered meanwhile stands the robot at once (the look backs away for seconds); the look
        goes on where it was when the robot is released."""
        cfg = self.config.confirm
        cmd, looked_s, seen = self._cmd, 0.0, False
        last_t: float | None = None
        while not seen and (senses := self._sense()) is not None:  # paces the look at camera rate
            frame, imu, echo_m = senses.frame, senses.imu, senses.ranged.range_m
            pose = self.reckoner.update(frame.t, imu.gyro_rad_s[2], cmd, imu.body_velocity_m_s)
            since = 0.0 if last_t is None else frame.t - last_t
            last_t = self.t = frame.t
            if self._hold_ordered():
                self._stand(pose)
                cmd = STOP
                continue
            looked_s += since
            sighting = self.detector.detect(frame.rgb, frame.horizontal_fov_rad, "full")
            seen = sighting is not None and sighting_fits(
                sighting.bearing_rad, sighting.range_from_image_m, echo_m, cfg
            )
            if (next_cmd := look_command(looked_s, cfg)) is None:
                break
            cmd = next_cmd
            self.backend.command(cmd)
        self.backend.command(STOP)
        return seen

    def _sensor_back(self, kind: type[SensorLostError]) -> None:
        """A good read during the interview (a frame, the controller heard) ends a fault of that
        kind; the next tick's readings end any other."""
        if isinstance(self._fault, kind):
            log.info("robot %s: %s no more, during the interview", self._robot_id, self._fault.what)
            self._fault = None
            self._report(force=True)

    def _settle_arrival(self, seen: bool, held: list[RobotMessage], arrival: Found) -> None:
        """Send what was held back, or drop an unseen, silent arrival without a pulse: rubble."""
        if not worth_reporting(seen, held):
            log.warning(
                "robot %s: %s at (%.1f, %.1f) was not seen, did not answer and has no pulse: "
                "not a person, not reported",
                self._robot_id,
                arrival.encounter_id,
                *arrival.position,
            )
            self._given_up.append(replace(arrival, encounter_id="not-a-person"))
            return
        for message in held:
            self._publish(message)
        self.found.append(arrival)

    def _detection(
        self, encounter_id: str, seq: int, pose: Pose, range_m: float, where: tuple[float, float]
    ) -> PersonDetection:
        snapshot, landmarks, confidence = None, None, 0.0
        if self._best is not None:
            sighting, frame, _seen_from = self._best
            snapshot = Snapshot(jpeg=snapshot_jpeg(frame.rgb, sighting.box_px))
            landmarks, confidence = sighting.landmarks, sighting.confidence
        return PersonDetection(
            incident_id=self._incident_id,
            robot_id=self._robot_id,
            seq=seq,
            encounter_id=encounter_id,
            detector="blazepose",
            bearing_rad=0.0,  # on arrival the person is straight ahead (Algorithm 1)
            range_m=range_m,
            range_source="rangefinder",
            robot_pose=self._pose2d(pose),
            position=SitePoint(x_m=where[0], y_m=where[1]),
            confidence=min(1.0, max(0.0, confidence)),
            landmarks=landmarks,
            snapshot=snapshot,
        )

    # --- reporting ----------------------------------------------------------------------------

    def _note_track(self, pose: Pose) -> None:
        """A track sample, never dated before the last one: a wall clock stepped back (NTP on a Go1,
        which keeps no time while off) made the batch out of time order, and the refused message
        ended the mission."""
        now = utc_now()
        self._track_t = now if self._track_t is None else max(now, self._track_t)
        self._track.append(PoseSample(t=self._track_t, pose=self._pose2d(pose), source="fused"))

    @staticmethod
    def _pose2d(pose: Pose) -> Pose2D:
        return Pose2D(x_m=pose.x_m, y_m=pose.y_m, yaw_rad=math.remainder(pose.yaw_rad, math.tau))

    def _envelope(self) -> dict[str, Any]:
        return {"incident_id": self._incident_id, "robot_id": self._robot_id, "seq": self._next_seq()}

    def _report(self, force: bool = False) -> None:
        if not force and self.t - self._last_report < self.config.report_period_s:
            return
        self._last_report = self.t
        if self._share is not None:
            self._share.exchange()
        for first in range(0, len(self._track), TRACK_BATCH_MAX):  # a long pause between reports
            self._publish(
                TrackSample(**self._envelope(), samples=self._track[first : first + TRACK_BATCH_MAX])
            )
        self._track = []
        battery = self._battery()
        self._publish(
            RobotStatus(
                **self._envelope(),
                pose=self._pose2d(self.reckoner.pose),
                battery_pct=battery,
                mode=self._mode(),
                last_error=self._problem(),
                pose_uncertainty_m=pose_uncertainty_m(self.reckoner.uncertainty, self.reckoner.distance_m),
            )
        )

    def _mode(self) -> RobotMode:
        trip = self._way_back
        if self._fault is not None:
            return RobotMode.FAULT
        if self._ended is not None:
            return self._final_mode()
        if self._held and not (self.done and (trip is None or trip.arrived)):
            return RobotMode.HELD
        if trip is not None and not trip.arrived:
            return RobotMode.RETURNING
        if self.done:
            return RobotMode.DONE
        return RobotMode.RETURNED if trip is not None else _MODES[self.state.phase]

    def _final_mode(self) -> RobotMode:
        """Standing for good: back at the start, done (its search, or its time), or stopped."""
        trip = self._way_back
        if trip is not None and trip.arrived and not self.done:
            return RobotMode.RETURNED
        return RobotMode.DONE if self.done or self._ended == "over" else RobotMode.IDLE

    def _problem(self) -> str | None:
        if self._fault is not None:
            return f"{self._fault.what}: {self._fault}"[:500]
        if self._way_back is not None and self._way_back.lost:
            return "no known way back to the start round the rubble mapped: standing where it is"
        if (note := self._unfinished()) is not None:
            return note
        if self.done and self._driver.cut_off is not None:
            seen = f"{100 * self._driver.cut_off:.0f}%"
            return f"search ended at {seen} of the site seen: the rest is cut off by the rubble mapped"
        return None

    def _unfinished(self) -> str | None:
        """Why the mission ended before its search did (none while it runs, or once back at the start)."""
        if self._ended is None or self.done or self._final_mode() is RobotMode.RETURNED:
            return None
        seen = f"{100 * self.coverage.fraction_seen():.0f}% of the site seen"
        why = "stopped" if self._ended == "stopped" else f"at its {self.config.max_duration_s:.0f} s limit"
        return f"mission {why} with {seen}: standing where it is"

    def _battery(self) -> float:
        """The charge a backend that knows it tells (a Go1's pack, the world's simulated one). A
        status must carry a figure, so a body that cannot tell now keeps the last one told."""
        battery = getattr(self.backend, "battery_pct", None)
        if callable(battery):
            with contextlib.suppress(SensorLostError):
                if (charge := battery()) is not None:
                    self._battery_pct = float(charge)
        return self._battery_pct
