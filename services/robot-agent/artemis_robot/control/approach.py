"""Algorithm 1 as a small pure state machine: search -> approach -> arrived -> (next) search.

While searching, the search planner drives; a sighting starts an approach. The approach turns
toward the person with the P yaw controller and walks until the ultrasonic range falls under the
approach threshold zeta_A with the person straight ahead. If the echo is much nearer than the image
says the person is, it is rubble in the way: the robot side-steps (the Go1 can walk sideways) and
goes on. A person unseen for ``lost_after_s`` (longer when they were near) is given up. The caller
says when the arrival has been
handled (``next_search``).

The target's bearing is kept as a heading in the dead-reckoned frame, so it stays right while the
robot turns between sightings.
"""

from dataclasses import dataclass, replace
from enum import StrEnum

from artemis_robot.backend.base import VelocityCommand
from artemis_robot.control.yaw import forward_speed, p_yaw_rate, wrap

STOP = VelocityCommand(0.0, 0.0, 0.0)


class Phase(StrEnum):
    SEARCH = "search"
    APPROACH = "approach"
    ARRIVED = "arrived"


@dataclass(frozen=True)
class ApproachConfig:
    yaw_gain: float = 1.5  # P gain, (rad/s) per rad of bearing
    max_yaw_rate_rad_s: float = 1.0
    approach_speed_m_s: float = 0.45
    arrive_range_m: float = 1.0  # zeta_A
    aligned_rad: float = 0.3  # the person counts as straight ahead within this bearing
    turn_in_place_rad: float = 0.6
    lost_after_s: float = 3.0
    # Close by, a standing person's face leaves the camera's view; the dead-reckoned heading is
    # good for a few metres, so keep walking on it for longer before giving up.
    near_m: float = 2.5
    lost_after_near_s: float = 8.0
    obstacle_margin_m: float = 2.0  # echo this much nearer than the image range = an obstacle
    sidestep_s: float = 1.2
    sidestep_m_s: float = 0.3
    # An approach that has not arrived by now is given up, whoever is still "seen": a robot drove
    # into a wall for eight minutes after a sighting it could neither reach nor lose.
    give_up_after_s: float = 90.0


@dataclass(frozen=True)
class Observation:
    t: float
    heading_rad: float  # dead-reckoned yaw
    range_m: float | None  # ultrasonic
    bearing_rad: float | None = None  # the person, if seen in this frame
    image_range_m: float | None = None


@dataclass(frozen=True)
class ApproachState:
    phase: Phase = Phase.SEARCH
    target_heading_rad: float = 0.0
    last_seen_t: float = 0.0
    image_range_m: float | None = None
    sidestep_until_t: float = 0.0
    started_t: float = 0.0
    gave_up: bool = False  # set on the tick an approach is abandoned, for the caller to note where


def resumed_after(state: ApproachState, paused_s: float) -> ApproachState:
    """The approach as it was before a pause of ``paused_s`` (a hold): its timers start again where
    they stopped, so a long hold does not make the robot give up the person it was walking to."""
    return replace(
        state,
        last_seen_t=state.last_seen_t + paused_s,
        started_t=state.started_t + paused_s,
        sidestep_until_t=state.sidestep_until_t + paused_s,
    )


def _seen(state: ApproachState, obs: Observation) -> ApproachState:
    assert obs.bearing_rad is not None
    return replace(
        state,
        target_heading_rad=wrap(obs.heading_rad + obs.bearing_rad),
        last_seen_t=obs.t,
        image_range_m=obs.image_range_m if obs.image_range_m is not None else state.image_range_m,
    )


def _blocked(obs: Observation, cfg: ApproachConfig) -> bool:
    """Only a fresh image range is trusted to call an echo rubble rather than the person."""
    if obs.range_m is None or obs.range_m >= cfg.arrive_range_m or obs.image_range_m is None:
        return False
    return obs.image_range_m - obs.range_m > cfg.obstacle_margin_m


def _approach(
    state: ApproachState, obs: Observation, cfg: ApproachConfig
) -> tuple[ApproachState, VelocityCommand]:
    if obs.t < state.sidestep_until_t:
        return state, VelocityCommand(0.0, cfg.sidestep_m_s, 0.0)
    bearing = wrap(state.target_heading_rad - obs.heading_rad)
    if _blocked(obs, cfg):
        return replace(state, sidestep_until_t=obs.t + cfg.sidestep_s), VelocityCommand(
            0.0, cfg.sidestep_m_s, 0.0
        )
    near = obs.range_m is not None and obs.range_m < cfg.arrive_range_m
    if near and abs(bearing) <= cfg.aligned_rad:
        return replace(state, phase=Phase.ARRIVED), STOP
    yaw_rate = p_yaw_rate(bearing, cfg.yaw_gain, cfg.max_yaw_rate_rad_s)
    speed = 0.0 if near else forward_speed(bearing, cfg.approach_speed_m_s, cfg.turn_in_place_rad)
    return state, VelocityCommand(speed, 0.0, yaw_rate)


def step(
    state: ApproachState, obs: Observation, cfg: ApproachConfig
) -> tuple[ApproachState, VelocityCommand | None]:
    """One control tick. The command is None while searching: then the search planner drives."""
    if state.phase is Phase.ARRIVED:
        return state, STOP
    if obs.bearing_rad is not None:
        if state.phase is Phase.SEARCH:
            state = replace(state, phase=Phase.APPROACH, started_t=obs.t, image_range_m=None)
        state = _seen(state, obs)
    if state.phase is Phase.SEARCH:
        return state, None
    near = state.image_range_m is not None and state.image_range_m < cfg.near_m
    if obs.t - state.last_seen_t > (cfg.lost_after_near_s if near else cfg.lost_after_s):
        return replace(state, phase=Phase.SEARCH), None
    if obs.t - state.started_t > cfg.give_up_after_s:
        return replace(state, phase=Phase.SEARCH, gave_up=True), None
    return _approach(state, obs, cfg)


def next_search(state: ApproachState) -> ApproachState:
    """The arrival has been handled: back to searching for the next person."""
    return ApproachState(phase=Phase.SEARCH)
