"""ESI safety floors applied on top of the model: each one can only make the answer more urgent.

Source: ``../shared/docs/triage-references.md``, section "ESI (Emergency Severity Index, v4
handbook, AHRQ)". A rule is a named condition plus a *cap*: when the condition holds, the answer is
at most that level (1 = most urgent), whatever the model said.

* Decision point A (needs an immediate life-saving intervention) -> level 1. The reference lists
  apnoea, pulselessness, severe respiratory distress, SpO2 < 90 and unresponsiveness. The numeric
  cut-offs for severe distress and shock (RR < 8 or > 35, SBP < 80, HR < 40 or > 150) are issue #4's
  operationalisation of that list. "Unresponsive" follows the ESI v4 handbook's definition: needs a
  noxious stimulus to respond, i.e. P or U on AVPU.
  The *high* limits (RR > 35, HR > 150) and SBP < 80 are adult limits: a healthy infant breathes
  40/min with a heart rate of 150 and a systolic pressure near 80. They apply over 8 years (the
  reference's adult band) and when the age is unknown; children are covered by decision point D
  below and by JumpSTART's own breathing limits (``mci.py``). The *low* limits apply at every age.
* Decision point B (new confusion, lethargy or disorientation) -> at most level 2: AVPU "V", the
  person responds to voice but is not alert. B's "severe pain/distress" is no floor: the reference
  gives it no threshold, a pain score heard through speech recognition is the input most often
  misheard, and the model weighs ``pain_0_10`` itself. It weighs it lightly: an adult's ankle sprain
  with normal vitals stays level 3 at pain 10 as at 0 (P(level 3) 0.33 -> 0.39, session 26).
  Whether severe pain should be a floor is a clinical call this code leaves open.
* Decision point D ("danger zone" vitals) -> at most level 2: heart and breathing rate over the
  age-banded limits of the reference's table, SpO2 under 92 at any age, and fever in infants under
  3 months (the reference: "for children under 3 years, fever is also considered"; we make it a
  floor only where the ESI handbook treats it as level 2, the febrile young infant).

Unknown age uses the adult limits, which are the lowest of the table: the most urgent reading.
Every limit is strict, exactly as the reference writes it ("SpO2 < 90": 90 does not fire); fever
is the usual 38.0 C or more.
A missing vital never fires a rule.
"""

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Final, NamedTuple

import numpy as np
import numpy.typing as npt

from artemis_shared.messages import MentalStatus
from artemis_shared.triage import TriageRequest
from artemis_triage.columns import Batch

ADULT_FROM_YEARS: Final = 8.0  # the reference's "over 8 years" band; 8.0 itself counts as adult
FEVER_C: Final = 38.0
# ESI v4 decision point D, from the reference's table: (age under, heart rate over, resp rate over).
DANGER_ZONE: Final[tuple[tuple[float, float, float], ...]] = (
    (0.25, 180.0, 50.0),  # under 3 months
    (3.0, 160.0, 40.0),  # 3 months - 3 years
    (ADULT_FROM_YEARS, 140.0, 30.0),  # 3 - 8 years
    (math.inf, 100.0, 20.0),  # over 8 years, and unknown age
)


def danger_limits(age_years: float | None) -> tuple[float, float]:
    """(heart rate over, respiratory rate over) for this age; unknown age -> adult limits."""
    if age_years is None:
        return DANGER_ZONE[-1][1], DANGER_ZONE[-1][2]
    return next((heart, resp) for under, heart, resp in DANGER_ZONE if age_years < under)


# AVPU as an ordinal (NaN when not known), so "responds only to pain or not at all" is ``>= PAIN``.
AVPU: Final = {
    MentalStatus.ALERT: 0.0,
    MentalStatus.VERBAL: 1.0,
    MentalStatus.PAIN: 2.0,
    MentalStatus.UNRESPONSIVE: 3.0,
}
AVPU_BY_TEXT: Final = {str(status): value for status, value in AVPU.items()}  # a batch's plain text
VERBAL, PAIN = AVPU[MentalStatus.VERBAL], AVPU[MentalStatus.PAIN]
NUMERIC: Final = (
    "age_years",
    "heart_rate_bpm",
    "resp_rate_per_min",
    "spo2_pct",
    "systolic_bp_mmhg",
    "temperature_c",
    "ambulatory",  # True/False/None -> 1/0/NaN
)  # the ``Batch`` columns ``Reading.of_columns`` reads
Values = Any  # a float for one patient, a numpy column for a batch


def _value(x: float | None) -> float:
    return math.nan if x is None else x


class Reading(NamedTuple):
    """The request's vitals as floats, NaN where missing: every comparison with NaN is False, so a
    missing vital can never fire a rule, without a None check in each rule. For a batch each field
    is a numpy column and the very same rule expressions (``&``, not ``and``) run on all rows."""

    age: Values
    adult: Values  # over the child bands, or age unknown
    hr: Values
    rr: Values
    spo2: Values
    sbp: Values
    temp: Values
    avpu: Values
    danger_hr: Values
    danger_rr: Values
    walks: Values  # ``ambulatory`` is True: no ESI rule reads it, START's first question (``mci``)

    @classmethod
    def of(cls, r: TriageRequest) -> "Reading":
        danger_hr, danger_rr = danger_limits(r.age_years)
        adult = r.age_years is None or r.age_years >= ADULT_FROM_YEARS
        avpu = math.nan if r.mental_status is None else AVPU[r.mental_status]
        hr, rr, spo2 = _value(r.heart_rate_bpm), _value(r.resp_rate_per_min), _value(r.spo2_pct)
        sbp, temp = _value(r.systolic_bp_mmhg), _value(r.temperature_c)
        walks = r.ambulatory is True
        return cls(_value(r.age_years), adult, hr, rr, spo2, sbp, temp, avpu, danger_hr, danger_rr, walks)

    @classmethod
    def of_columns(cls, batch: Batch) -> "Reading":
        columns = batch.numbers
        age, hr, rr, spo2, sbp, temp, ambulatory = (columns[name] for name in NUMERIC)
        bands = np.array(DANGER_ZONE)
        # The first band whose upper age bound is above the age; unknown age -> the adult band.
        band = np.searchsorted(bands[:, 0], np.nan_to_num(age, nan=ADULT_FROM_YEARS), side="right")
        avpu = np.array([math.nan if m is None else AVPU_BY_TEXT[m] for m in batch.mental_status])
        adult = np.isnan(age) | (age >= ADULT_FROM_YEARS)
        danger_hr, danger_rr = bands[band, 1], bands[band, 2]
        return cls(age, adult, hr, rr, spo2, sbp, temp, avpu, danger_hr, danger_rr, ambulatory == 1)


@dataclass(frozen=True)
class Rule:
    name: str  # stable identifier reported in ``rules_fired`` and in the metrics
    cap: int  # when the rule fires the answer is at most this level
    fires: Callable[[Reading], Values]  # a bool, or a bool column for a batch


DECISION_POINT_A: Final[tuple[Rule, ...]] = (
    Rule("esi_a_unresponsive", 1, lambda v: v.avpu >= PAIN),  # P or U on AVPU
    Rule("esi_a_spo2_below_90", 1, lambda v: v.spo2 < 90),
    Rule("esi_a_apnea", 1, lambda v: v.rr == 0),
    Rule("esi_a_resp_rate_below_8", 1, lambda v: (v.rr > 0) & (v.rr < 8)),
    Rule("esi_a_resp_rate_above_35", 1, lambda v: v.adult & (v.rr > 35)),
    Rule("esi_a_pulseless", 1, lambda v: v.hr == 0),
    Rule("esi_a_heart_rate_below_40", 1, lambda v: (v.hr > 0) & (v.hr < 40)),
    Rule("esi_a_heart_rate_above_150", 1, lambda v: v.adult & (v.hr > 150)),
    Rule("esi_a_sbp_below_80", 1, lambda v: v.adult & (v.sbp < 80)),
)
DECISION_POINT_B: Final[tuple[Rule, ...]] = (
    Rule("esi_b_responds_to_voice_only", 2, lambda v: v.avpu == VERBAL),
)
DECISION_POINT_D: Final[tuple[Rule, ...]] = (
    Rule("esi_d_danger_heart_rate", 2, lambda v: v.hr > v.danger_hr),
    Rule("esi_d_danger_resp_rate", 2, lambda v: v.rr > v.danger_rr),
    Rule("esi_d_spo2_below_92", 2, lambda v: v.spo2 < 92),
    Rule("esi_d_febrile_infant_under_3_months", 2, lambda v: (v.age < 0.25) & (v.temp >= FEVER_C)),
)
ESI_RULES: Final = DECISION_POINT_A + DECISION_POINT_B + DECISION_POINT_D
RULE_NAMES: Final = tuple(rule.name for rule in ESI_RULES)


def fired(request: TriageRequest) -> list[Rule]:
    reading = Reading.of(request)
    return [rule for rule in ESI_RULES if rule.fires(reading)]


def floor(request: TriageRequest) -> tuple[int, list[str]]:
    """The least urgent level the rules allow (5 when none fires) and the names of those that fired."""
    rules = fired(request)
    return min((rule.cap for rule in rules), default=5), [rule.name for rule in rules]


def floor_batch(requests: Sequence[TriageRequest]) -> tuple[npt.NDArray[np.int64], list[list[str]]]:
    """``floor`` for every request at once: the same rules, evaluated on whole columns."""
    return floors(Reading.of_columns(Batch.of_requests(requests)))


def floors(reading: Reading) -> tuple[npt.NDArray[np.int64], list[list[str]]]:
    """``floor_batch`` of an already read batch."""
    caps = np.full(reading.age.shape, 5, dtype=np.int64)
    names: list[list[str]] = [[] for _ in range(len(caps))]
    for rule in ESI_RULES:
        fires = np.broadcast_to(rule.fires(reading), caps.shape)
        caps[fires] = np.minimum(caps[fires], rule.cap)
        for row in np.flatnonzero(fires).tolist():
            names[row].append(rule.name)
    return caps, names
