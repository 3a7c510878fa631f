"""Is it a person the robot has arrived at? Asked before a silent arrival is reported.

Some approaches end at rubble: the sighting goes stale while the robot walks on its dead-reckoned
heading (near by, a standing person's face leaves the view, and the approach walks on for up to
8 s), or the heading drifts, and the first echo under zeta_A is taken for the person. Nobody
answers the interview there, and a silent "victim" is reported unresponsive, which the safety rules
make level 1: medics would be sent to rubble first.

Evidence of a person, any one of which is enough:

- the camera: the target was seen within ``fresh_s`` before the arrival, or a person is seen with
  the whole frame, roughly ahead and not far beyond the echo, while the robot stands there and then
  backs away slowly along the way it came (ground it has just crossed);
- the interview: someone spoke (not unresponsive), or it could not be held (the mental status is
  then unknown, which is not level 1, and reported as before);
- the vitals sensor measured a pulse-borne vital (heart or breathing rate, SpO2, blood pressure);
  a contact sensor measures none of them on rubble. Temperature does not count: rubble has one.

Only an arrival with none of them (unseen, silent, no pulse) goes unreported, and the agent then
ignores sightings toward it for a while, as for an abandoned approach, so a real person there can
still be approached again. Missing a real unresponsive person is far worse than a false report,
so one consistent sighting is enough and the range test is loose: BlazePose's range from the
shoulders of a lying person close by is off by metres (0.5-6.4 m at an echo of 0.7-0.9 m). On
rendered frames of the simulator's figures facing the robot at an echo of 0.7-0.9 m, the whole
frame finds 9 of 9 lying, 7 of 9 sitting and 1 of 9 standing figures; at 1.0-1.3 m 7, 7 and 5 of 9
(``python bench/run.py detection``): hence the backing away, and the other witnesses (a standing
person's face is above the view close by; NHAMCS records of the most urgent patients often lack
every vital, so the simulator's sensor has none to give).
"""

import math
from collections.abc import Sequence
from dataclasses import dataclass

from artemis_robot.backend.base import VelocityCommand
from artemis_robot.control.approach import STOP
from artemis_shared.messages import MentalStatus, RobotMessage, VictimReport, VitalsReading

_PULSE_BORNE = ("heart_rate_bpm", "resp_rate_per_min", "spo2_pct", "systolic_bp_mmhg", "diastolic_bp_mmhg")


@dataclass(frozen=True)
class ConfirmConfig:
    # A sighting this recent is of what the echo comes from: the approach only arrives with the
    # target straight ahead, and in 2 s at 0.45 m/s it walks 0.9 m.
    fresh_s: float = 2.0
    look_s: float = 1.0  # else stand and look with the whole frame this long (mission time)
    back_s: float = 2.5  # then back away, still looking, this long
    back_m_s: float = 0.2  # this slowly: 0.5 m
    ahead_rad: float = 0.5  # a person this near the optical axis is the one in front
    # A person seen this much farther off than the echo is behind it (the approach's own test for
    # rubble in the way, control/approach.py).
    beyond_echo_m: float = 2.0


def sighting_fits(
    bearing_rad: float, image_range_m: float | None, echo_m: float | None, cfg: ConfirmConfig
) -> bool:
    """A person roughly ahead and not far beyond the echo is what the robot stands in front of."""
    if abs(math.remainder(bearing_rad, math.tau)) > cfg.ahead_rad:
        return False
    if image_range_m is None or echo_m is None:
        return True  # no range to contradict the sighting
    return image_range_m - echo_m <= cfg.beyond_echo_m


def seen_just_before(last_seen_t: float, arrived_t: float, cfg: ConfirmConfig) -> bool:
    return arrived_t - last_seen_t <= cfg.fresh_s


def look_command(elapsed_s: float, cfg: ConfirmConfig) -> VelocityCommand | None:
    """The arrival look, ``elapsed_s`` into it: stand, then back away; None when it is over."""
    if elapsed_s < cfg.look_s:
        return STOP
    if elapsed_s < cfg.look_s + cfg.back_s:
        return VelocityCommand(-cfg.back_m_s, 0.0, 0.0)
    return None


def pulse_measured(readings: Sequence[VitalsReading]) -> bool:
    """A value for any vital only a living body has (absent values do not count)."""
    return any(
        (m := getattr(reading, name)) is not None and m.value is not None
        for reading in readings
        for name in _PULSE_BORNE
    )


def worth_reporting(camera_saw_person: bool, messages: Sequence[RobotMessage]) -> bool:
    """Whether an arrival's messages go out: all but an unseen, silent arrival without a pulse.
    With no report among them there is nothing to judge, and they go out as before."""
    reports = [m for m in messages if isinstance(m, VictimReport)]
    if camera_saw_person or not reports:
        return True
    report = reports[-1]
    readings = [*report.vitals, *(m for m in messages if isinstance(m, VitalsReading))]
    return report.mental_status is not MentalStatus.UNRESPONSIVE or pulse_measured(readings)
