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
  person responds to voice but is not alert.
* Decision point D ("danger zone" vitals) -> at most level 2: heart and breathing rate over the
  age-banded limits of the reference's table, SpO2 under 92 at any age, and fever in infants under
  3 months (the reference: "for children under 3 years, fever is also considered"; we make it a
  floor only where the ESI handbook treats it as level 2, the febrile young infant).

Unknown age uses the adult limits, which are the lowest of the table: the most urgent reading.
Every limit is strict, exactly as the reference writes it ("SpO2 < 90": 90 does not fire); fever
is the usual 38.0 C or more.
A missing vital never fires a rule.
"""

from collections.abc import Callable
from dataclasses import dataclass
from typing import Final

from artemis_shared.messages import MentalStatus
from artemis_shared.triage import TriageRequest


@dataclass(frozen=True)
class Rule:
    name: str  # stable identifier reported in ``rules_fired`` and in the metrics
    cap: int  # when the rule fires the answer is at most this level
    fires: Callable[[TriageRequest], bool]


ADULT_FROM_YEARS: Final = 8.0  # the reference's "over 8 years" band; 8.0 itself counts as adult
FEVER_C: Final = 38.0
# ESI v4 decision point D, from the reference's table: (age under, heart rate over, resp rate over).
DANGER_ZONE: Final[tuple[tuple[float, float, float], ...]] = (
    (0.25, 180.0, 50.0),  # under 3 months
    (3.0, 160.0, 40.0),  # 3 months - 3 years
    (ADULT_FROM_YEARS, 140.0, 30.0),  # 3 - 8 years
    (float("inf"), 100.0, 20.0),  # over 8 years, and unknown age
)


def _adult_or_unknown(request: TriageRequest) -> bool:
    return request.age_years is None or request.age_years >= ADULT_FROM_YEARS


def danger_limits(age_years: float | None) -> tuple[float, float]:
    """(heart rate over, respiratory rate over) for this age; unknown age -> adult limits."""
    if age_years is None:
        return DANGER_ZONE[-1][1], DANGER_ZONE[-1][2]
    return next((heart, resp) for under, heart, resp in DANGER_ZONE if age_years < under)


def _below(value: float | None, limit: float) -> bool:
    return value is not None and value < limit


def _above(value: float | None, limit: float) -> bool:
    return value is not None and value > limit


def _responds_only_to_pain_or_not_at_all(r: TriageRequest) -> bool:
    return r.mental_status in (MentalStatus.PAIN, MentalStatus.UNRESPONSIVE)


def _danger_heart_rate(r: TriageRequest) -> bool:
    return _above(r.heart_rate_bpm, danger_limits(r.age_years)[0])


def _danger_resp_rate(r: TriageRequest) -> bool:
    return _above(r.resp_rate_per_min, danger_limits(r.age_years)[1])


def _febrile_young_infant(r: TriageRequest) -> bool:
    infant = r.age_years is not None and r.age_years < 0.25
    return infant and r.temperature_c is not None and r.temperature_c >= FEVER_C


DECISION_POINT_A: Final[tuple[Rule, ...]] = (
    Rule("esi_a_unresponsive", 1, _responds_only_to_pain_or_not_at_all),
    Rule("esi_a_spo2_below_90", 1, lambda r: _below(r.spo2_pct, 90.0)),
    Rule("esi_a_apnea", 1, lambda r: r.resp_rate_per_min == 0),
    Rule(
        "esi_a_resp_rate_below_8",
        1,
        lambda r: r.resp_rate_per_min is not None and 0 < r.resp_rate_per_min < 8,
    ),
    Rule("esi_a_resp_rate_above_35", 1, lambda r: _adult_or_unknown(r) and _above(r.resp_rate_per_min, 35.0)),
    Rule("esi_a_pulseless", 1, lambda r: r.heart_rate_bpm == 0),
    Rule(
        "esi_a_heart_rate_below_40", 1, lambda r: r.heart_rate_bpm is not None and 0 < r.heart_rate_bpm < 40
    ),
    Rule("esi_a_heart_rate_above_150", 1, lambda r: _adult_or_unknown(r) and _above(r.heart_rate_bpm, 150.0)),
    Rule("esi_a_sbp_below_80", 1, lambda r: _adult_or_unknown(r) and _below(r.systolic_bp_mmhg, 80.0)),
)
DECISION_POINT_B: Final[tuple[Rule, ...]] = (
    Rule("esi_b_responds_to_voice_only", 2, lambda r: r.mental_status == MentalStatus.VERBAL),
)
DECISION_POINT_D: Final[tuple[Rule, ...]] = (
    Rule("esi_d_danger_heart_rate", 2, _danger_heart_rate),
    Rule("esi_d_danger_resp_rate", 2, _danger_resp_rate),
    Rule("esi_d_spo2_below_92", 2, lambda r: _below(r.spo2_pct, 92.0)),
    Rule("esi_d_febrile_infant_under_3_months", 2, _febrile_young_infant),
)
ESI_RULES: Final = DECISION_POINT_A + DECISION_POINT_B + DECISION_POINT_D
RULE_NAMES: Final = tuple(rule.name for rule in ESI_RULES)


def fired(request: TriageRequest) -> list[Rule]:
    return [rule for rule in ESI_RULES if rule.fires(request)]


def floor(request: TriageRequest) -> tuple[int, list[str]]:
    """The least urgent level the rules allow (5 when none fires) and the names of those that fired."""
    rules = fired(request)
    return min((rule.cap for rule in rules), default=5), [rule.name for rule in rules]
