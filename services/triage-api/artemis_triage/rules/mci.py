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
Delayed fall-through), which ``rules_fired`` reports.
"""

from typing import Final

from artemis_shared.messages import MentalStatus
from artemis_shared.triage import MciCategory, TriageRequest

CHILD_UNDER_YEARS: Final = 8.0
START_RESP_RATE_OVER: Final = 30.0
JUMPSTART_RESP_RATE_UNDER: Final = 15.0
JUMPSTART_RESP_RATE_OVER: Final = 45.0
START_SBP_PROXY_UNDER: Final = 80.0

Decision = tuple[MciCategory, str | None]
STEP_NAMES: Final = (
    "start_walking",
    "start_apnea_airway_not_repositioned",
    "start_resp_rate_above_30",
    "start_no_pulse",
    "start_sbp_below_80_no_radial_pulse",
    "start_cannot_follow_commands",
    "jumpstart_walking",
    "jumpstart_apnea_rescue_breaths_needed",
    "jumpstart_resp_rate_outside_15_45",
    "jumpstart_no_pulse",
    "jumpstart_avpu_p_or_u",
)  # every name ``colour`` can return; a test checks the list is complete


def is_child(request: TriageRequest) -> bool:
    return request.age_years is not None and request.age_years < CHILD_UNDER_YEARS


def start(r: TriageRequest) -> Decision:
    if r.ambulatory is True:
        return MciCategory.MINOR, "start_walking"
    if r.resp_rate_per_min == 0:
        return MciCategory.IMMEDIATE, "start_apnea_airway_not_repositioned"
    if r.resp_rate_per_min is not None and r.resp_rate_per_min > START_RESP_RATE_OVER:
        return MciCategory.IMMEDIATE, "start_resp_rate_above_30"
    if r.heart_rate_bpm == 0:
        return MciCategory.IMMEDIATE, "start_no_pulse"
    if r.systolic_bp_mmhg is not None and r.systolic_bp_mmhg < START_SBP_PROXY_UNDER:
        return MciCategory.IMMEDIATE, "start_sbp_below_80_no_radial_pulse"
    if r.mental_status is not None and r.mental_status != MentalStatus.ALERT:
        return MciCategory.IMMEDIATE, "start_cannot_follow_commands"
    return MciCategory.DELAYED, None


def jumpstart(r: TriageRequest) -> Decision:
    if r.ambulatory is True:
        return MciCategory.MINOR, "jumpstart_walking"
    if r.resp_rate_per_min == 0:
        return MciCategory.IMMEDIATE, "jumpstart_apnea_rescue_breaths_needed"
    rate = r.resp_rate_per_min
    if rate is not None and not JUMPSTART_RESP_RATE_UNDER <= rate <= JUMPSTART_RESP_RATE_OVER:
        return MciCategory.IMMEDIATE, "jumpstart_resp_rate_outside_15_45"
    if r.heart_rate_bpm == 0:
        return MciCategory.IMMEDIATE, "jumpstart_no_pulse"
    if r.mental_status in (MentalStatus.PAIN, MentalStatus.UNRESPONSIVE):
        return MciCategory.IMMEDIATE, "jumpstart_avpu_p_or_u"
    return MciCategory.DELAYED, None


def colour(request: TriageRequest) -> Decision:
    return jumpstart(request) if is_child(request) else start(request)
