"""Responsiveness from the interview: AVPU mental status and START's "follows commands".

- no speech after every repeat, and the command not obeyed -> unresponsive;
- speech, but the raise-arm command not obeyed -> verbal (responds to voice, does not follow);
- the command obeyed, as seen in the pose landmarks -> alert, follows commands;
- sensible answers to the open questions (at least two of what happened, pain score, age) ->
  alert: answering those is the bedside test of "awake and oriented", and AVPU's V is for someone
  who only rouses to a voice. "Follows commands" stays what the camera saw (unknown or not).
When the camera cannot tell whether the arm rose and the answers did not make sense, "follows
commands" stays unknown and the status is verbal at best: unsure means the more urgent call, never
the more reassuring one. Without the orientation rule every conversing victim whose arm the camera
could not see came out "verbal", which the triage rules (ESI decision point B) hold at level 2.

The arm check compares BlazePose landmarks before and after the command: a wrist that moved by
half a torso length relative to the shoulders is a raised arm, whatever the posture (a lying
person's arm moves across the image, a sitting person's upward). Moving the shoulders with it,
as when the robot or the whole body shifts, does not count.
"""

import math
from collections.abc import Sequence
from dataclasses import dataclass

from artemis_shared.messages import Landmark, MentalStatus

LEFT_SHOULDER, RIGHT_SHOULDER, LEFT_WRIST, RIGHT_WRIST, LEFT_HIP, RIGHT_HIP = 11, 12, 15, 16, 23, 24
VISIBLE = 0.5  # BlazePose visibility below this is a guess
RAISED_TORSO_FRACTION = 0.5
POSE_LANDMARKS = 33


@dataclass(frozen=True)
class Responsiveness:
    mental_status: MentalStatus
    follows_commands: bool | None


def judge(spoke: bool, command_obeyed: bool | None, oriented: bool = False) -> Responsiveness:
    if command_obeyed is True:
        return Responsiveness(MentalStatus.ALERT, True)
    if oriented:
        return Responsiveness(MentalStatus.ALERT, command_obeyed)
    if spoke:
        return Responsiveness(MentalStatus.VERBAL, False if command_obeyed is False else None)
    return Responsiveness(MentalStatus.UNRESPONSIVE, False)


def _mid(a: Landmark, b: Landmark) -> tuple[float, float]:
    return ((a.x + b.x) / 2, (a.y + b.y) / 2)


def torso_length(pose: Sequence[Landmark]) -> float:
    shoulders = _mid(pose[LEFT_SHOULDER], pose[RIGHT_SHOULDER])
    hips = _mid(pose[LEFT_HIP], pose[RIGHT_HIP])
    return math.dist(shoulders, hips)


def _wrist_offset(pose: Sequence[Landmark], wrist: int) -> tuple[float, float]:
    sx, sy = _mid(pose[LEFT_SHOULDER], pose[RIGHT_SHOULDER])
    return (pose[wrist].x - sx, pose[wrist].y - sy)


def arm_raised(before: Sequence[Landmark] | None, after: Sequence[Landmark] | None) -> bool | None:
    """Did a wrist move by half a torso relative to the shoulders? None when the camera cannot tell."""
    if before is None or after is None or len(before) != POSE_LANDMARKS or len(after) != POSE_LANDMARKS:
        return None
    scale = max(torso_length(before), torso_length(after))
    if scale < 1e-3:
        return None
    moves = [
        math.dist(_wrist_offset(before, w), _wrist_offset(after, w)) / scale
        for w in (LEFT_WRIST, RIGHT_WRIST)
        if before[w].visibility >= VISIBLE and after[w].visibility >= VISIBLE
    ]
    if not moves:
        return None
    return max(moves) >= RAISED_TORSO_FRACTION
