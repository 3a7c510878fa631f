"""Responsiveness decisions: AVPU mental status, "follows commands", and the arm check on landmarks."""

import pytest

from artemis_robot.interview.responsiveness import arm_raised, judge
from artemis_shared.messages import Landmark, MentalStatus


def pose(wrist: tuple[float, float], shoulders_dx: float = 0.0, visibility: float = 0.9) -> list[Landmark]:
    points = [Landmark(x=0.5, y=0.5, z=0.0, visibility=0.9) for _ in range(33)]
    for index, (x, y) in {11: (0.45, 0.3), 12: (0.55, 0.3), 23: (0.46, 0.6), 24: (0.54, 0.6)}.items():
        points[index] = Landmark(x=x + shoulders_dx, y=y, z=0.0, visibility=0.9)
    points[15] = Landmark(x=wrist[0], y=wrist[1], z=0.0, visibility=visibility)
    points[16] = Landmark(x=0.6 + shoulders_dx, y=0.55, z=0.0, visibility=0.9)
    return points


@pytest.mark.parametrize(
    ("spoke", "obeyed", "status", "follows", "oriented"),
    [
        (False, False, MentalStatus.UNRESPONSIVE, False, False),
        (False, None, MentalStatus.UNRESPONSIVE, False, False),
        (True, False, MentalStatus.VERBAL, False, False),
        (True, None, MentalStatus.VERBAL, None, False),  # the camera could not tell: unsure, not alert
        (True, None, MentalStatus.ALERT, None, True),  # ... but the answers made sense: oriented
        (True, False, MentalStatus.ALERT, False, True),  # oriented, and the arm did not rise
        (True, True, MentalStatus.ALERT, True, False),
        (False, True, MentalStatus.ALERT, True, False),  # cannot speak but obeys
    ],
)
def test_judge(
    spoke: bool, obeyed: bool | None, status: MentalStatus, follows: bool | None, oriented: bool
) -> None:
    result = judge(spoke, obeyed, oriented)
    assert (result.mental_status, result.follows_commands) == (status, follows)


def test_a_wrist_raised_by_more_than_half_a_torso_is_a_raised_arm() -> None:
    assert arm_raised(pose((0.4, 0.55)), pose((0.4, 0.1))) is True


def test_a_small_twitch_is_not_a_raised_arm() -> None:
    assert arm_raised(pose((0.4, 0.55)), pose((0.41, 0.5))) is False


def test_the_whole_body_shifting_in_the_image_is_not_a_raised_arm() -> None:
    # The robot moved: every landmark shifts by 0.3, the wrist stays where it was on the body.
    assert arm_raised(pose((0.4, 0.55)), pose((0.7, 0.55), shoulders_dx=0.3)) is False


def test_a_lying_persons_arm_moving_sideways_counts() -> None:
    assert arm_raised(pose((0.4, 0.55)), pose((0.1, 0.4))) is True


def test_no_landmarks_or_hidden_wrists_cannot_tell() -> None:
    assert arm_raised(None, pose((0.4, 0.1))) is None
    assert arm_raised(pose((0.4, 0.55)), None) is None
    hidden_before = pose((0.4, 0.55), visibility=0.1)
    hidden_after = pose((0.4, 0.1), visibility=0.1)
    # the left wrist is hidden; the right one is seen and did not move
    assert arm_raised(hidden_before, hidden_after) is False
    assert arm_raised(pose((0.4, 0.55))[:20], pose((0.4, 0.1))) is None
