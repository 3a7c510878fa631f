"""Is a search goal done? When the ground around it has been seen, not just its one cell.

A farthest-point goal traded off against the walk (``FarthestPointPlanner``, travel weight 1) is a
frontier cell (a cell's distance from the seen ground grows no faster than the walk to it, so depth
never outweighs the walk): the unexplored cell nearest to walk to, which once the robot has looked
round lies at about the camera's reach (5 m; in the bench a median 5.0 m off, one cell deep). The
driver used to finish a goal as soon as that one cell was seen, which happened the moment the robot
turned to face it, before it took a step; the next goal was then picked among frontier cells all
round the robot whose scores differ by centimetres. Over the search bench's 20 scenes goals came
0.5 s apart (median; 52 a search minute) and the robot turned on the spot in 42% of its search
ticks (with this rule: 3.0 s, 15 a minute, 24%); counted outside the bench, 94% of goals were given
up unreached within 3 s and one in nine pointed more than 120 degrees away from the one before.

A goal here stands for the unexplored ground around the chosen cell: it is done when nothing within
``radius_m`` of it is left unexplored (unseen and not rubble), so the robot walks into that ground
before it chooses again. ``radius_m = 0`` is the old one-cell rule for a goal at a cell's centre.
"""

import numpy as np

from artemis_robot.search.coverage import CoverageMap

Point = tuple[float, float]


def ground_around_seen(coverage: CoverageMap, goal: Point, radius_m: float) -> bool:
    """True when no unexplored cell's centre lies within ``radius_m`` of ``goal``."""
    xs, ys = coverage.cell_centres()
    near = np.hypot(xs - goal[0], ys - goal[1]) <= radius_m
    return not bool(np.any(near & coverage.unexplored()))
