"""Whether reports of two robots can be one person, by what the person told them.

The merge radius says two reports may be one person; what each person said can say they are not.
People lie close together at a crash site, and the two errors are not alike: a wrong merge hides a
person from the medics, a wrong split only shows one person twice (a responder merges them by hand).
So answers that disagree keep reports apart, even where a misheard number could be the cause.
"""

import math
from collections.abc import Iterable, Mapping
from typing import Any

# The robots ask people their age, so one person gives one age. Two ages further apart than this are
# two people, unless the recogniser misheard one; a few years' slack is for "fifty" heard as "fifty-two".
AGE_TOLERANCE_YEARS = 10.0


def stated_ages(reports: Iterable[Mapping[str, Any] | None]) -> list[float]:
    """The ages people gave in these reports (the robots' VictimReport payloads, as stored)."""
    return [float(r["age_years"]) for r in reports if r and r.get("age_years") is not None]


def why_two_people(ages_here: Iterable[float], ages_there: Iterable[float]) -> str | None:
    """A reason the two sets of reports cannot be one person, or None if nothing says so."""
    there = list(ages_there)
    for here in ages_here:
        for other in there:
            if abs(here - other) > AGE_TOLERANCE_YEARS:
                return f"ages {here:g} and {other:g} were given"
    return None


def could_be_one_place(
    sigma_here_m: float | None, sigma_there_m: float | None, floor_m: float, *, one_reckoning: bool = False
) -> float:
    """How far apart two reports may lie and still be one person: twice the 1-sigma of the difference
    of their positions, never less than floor_m. Two robots' errors are independent. One robot's
    (one_reckoning) are not: its pose error only grows, so its later report carries the earlier one's
    error plus what it drifted since, and only that drift sets the two apart. A position without a
    guess counts as exact, so only the floor covers it."""
    here, there = sigma_here_m or 0.0, sigma_there_m or 0.0
    spread = math.sqrt(abs(here**2 - there**2)) if one_reckoning else math.hypot(here, there)
    return max(floor_m, 2.0 * spread)
