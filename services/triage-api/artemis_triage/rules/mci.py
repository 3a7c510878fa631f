"""MCI colour: START for adults, JumpSTART for children, from whatever the robot knows.

Source: ``../shared/docs/triage-references.md``, section "Mass-casualty field triage". Both
algorithms are sequential questions; we ask them in the published order and stop at the first one
that decides. A robot cannot answer every question, so each missing input has a fixed mapping:

| question | known from | when unknown |
|---|---|---|
| walks? | ``ambulatory`` (never guessed) | not walking: nobody is sent to Minor on a guess |
| breathing? | ``resp_rate_per_min`` | skipped |
| breathing rate | ``resp_rate_per_min`` | skipped |
| perfusion | ``heart_rate_bpm`` == 0 (no pulse); adults also ``systolic_bp_mmhg`` < 80 | skipped |
| mental status | ``mental_status`` (AVPU) | skipped |

* Apnoea. START says "not breathing after the airway is repositioned -> Expectant", JumpSTART
  "apneic with a pulse -> five rescue breaths, then reassess". A robot can do neither, and a 0 from a
  contact-free sensor may be a failed reading, so apnoea maps to **Immediate**: a responder must go
  and open the airway. This service never answers Expectant; that is a human's call.
* Perfusion. Capillary refill is not measured; no pulse (HR 0) is. For adults an SBP under 80 mmHg
  also counts as absent perfusion: it is the same limit as ESI decision point A (``esi.py``), so an
  acuity-1 shock reading is never coloured Delayed. (The classic "radial pulse ~ SBP >= 80" rule of
  thumb; our mapping, not part of the reference.) Children get no pressure proxy: normal infant SBP
  is near 80.
* Commands. START's "cannot follow simple commands" is read from AVPU: A follows; P and U cannot;
  V (responds to voice, not alert) is taken as cannot, the conservative reading. JumpSTART's "P with
  inappropriate response, or U" becomes P or U, since the robot cannot judge "inappropriate".
* JumpSTART is for children "about 1-8 years"; we use it under 8 years, infants included (an
  infant's ``ambulatory`` is normally unknown or false, so the walking step does not send it to
  Minor), START from 8 years and when the age is unknown (adults are the common case).
* When nothing decides, both algorithms end in Delayed.

``colour`` returns the category and the name of the step that decided it (``None`` for the
Delayed fall-through), which ``rules_fired`` reports. Each algorithm is a table of steps whose
questions are expressions over ``esi.Reading`` (NaN for unknown, so an unknown input answers no):
one patient asks them in order, a batch (``colour_batch``) asks each of them of whole columns and
``np.select`` keeps the first that decides, row by row: the same steps, never a second copy.
"""

from collections.abc import Callable
from typing import Final, NamedTuple

import numpy as np
import numpy.typing as npt

from artemis_shared.messages import MentalStatus
from artemis_shared.triage import MciCategory, TriageRequest
from artemis_triage.rules.esi import AVPU, PAIN, Reading, Values

CHILD_UNDER_YEARS: Final = 8.0
START_RESP_RATE_OVER: Final = 30.0
JUMPSTART_RESP_RATE_UNDER: Final = 15.0
JUMPSTART_RESP_RATE_OVER: Final = 45.0
START_SBP_PROXY_UNDER: Final = 80.0
ALERT: Final = AVPU[MentalStatus.ALERT]

Decision = tuple[MciCategory, str | None]


class Step(NamedTuple):
    name: str  # reported in ``rules_fired``
    category: MciCategory
    decides: Callable[[Reading], Values]  # a bool, or a bool column for a batch


START: Final[tuple[Step, ...]] = (
    Step("start_walking", MciCategory.MINOR, lambda v: v.walks),
    Step("start_apnea_airway_not_repositioned", MciCategory.IMMEDIATE, lambda v: v.rr == 0),
    Step("start_resp_rate_above_30", MciCategory.IMMEDIATE, lambda v: v.rr > START_RESP_RATE_OVER),
    Step("start_no_pulse", MciCategory.IMMEDIATE, lambda v: v.hr == 0),
    Step(
        "start_sbp_below_80_no_radial_pulse", MciCategory.IMMEDIATE, lambda v: v.sbp < START_SBP_PROXY_UNDER
    ),
    Step("start_cannot_follow_commands", MciCategory.IMMEDIATE, lambda v: v.avpu > ALERT),  # V, P or U
)
JUMPSTART: Final[tuple[Step, ...]] = (
    Step("jumpstart_walking", MciCategory.MINOR, lambda v: v.walks),
    Step("jumpstart_apnea_rescue_breaths_needed", MciCategory.IMMEDIATE, lambda v: v.rr == 0),
    Step(
        "jumpstart_resp_rate_outside_15_45",
        MciCategory.IMMEDIATE,
        lambda v: (v.rr < JUMPSTART_RESP_RATE_UNDER) | (v.rr > JUMPSTART_RESP_RATE_OVER),
    ),
    Step("jumpstart_no_pulse", MciCategory.IMMEDIATE, lambda v: v.hr == 0),
    Step("jumpstart_avpu_p_or_u", MciCategory.IMMEDIATE, lambda v: v.avpu >= PAIN),
)
# Every name ``colour`` can return; a test checks the list is complete.
STEP_NAMES: Final = tuple(step.name for step in START + JUMPSTART)
NOTHING_DECIDED: Final = Step("", MciCategory.DELAYED, lambda v: True)  # both algorithms end in Delayed
# ``colour_batch`` answers indices into this table.
DECISIONS: Final = (*START, *JUMPSTART, NOTHING_DECIDED)


def _ask(steps: tuple[Step, ...], reading: Reading) -> Decision:
    step = next((step for step in steps if step.decides(reading)), NOTHING_DECIDED)
    return step.category, step.name or None


def is_child(request: TriageRequest) -> bool:
    return request.age_years is not None and request.age_years < CHILD_UNDER_YEARS


def start(r: TriageRequest) -> Decision:
    return _ask(START, Reading.of(r))


def jumpstart(r: TriageRequest) -> Decision:
    return _ask(JUMPSTART, Reading.of(r))


def colour(request: TriageRequest) -> Decision:
    return jumpstart(request) if is_child(request) else start(request)


def _first(steps: tuple[Step, ...], offset: int, reading: Reading) -> npt.NDArray[np.int64]:
    shape = reading.age.shape
    asked = [np.broadcast_to(step.decides(reading), shape) for step in steps]
    chosen: npt.NDArray[np.int64] = np.select(asked, range(offset, offset + len(steps)), len(DECISIONS) - 1)
    return chosen


def colour_batch(reading: Reading) -> npt.NDArray[np.int64]:
    """``colour`` for every row of a batch's reading, as indices into ``DECISIONS``."""
    child = reading.age < CHILD_UNDER_YEARS  # unknown age (NaN) is an adult, as in ``is_child``
    return np.where(child, _first(JUMPSTART, len(START), reading), _first(START, 0, reading))
