"""Score a run the way field triage is judged (DARPA Triage Challenge style).

Reports are matched to the scene's ground truth by distance, nearest pairs first, each true victim
and each report used at most once, within ``max_match_m``, and never to a victim whose record's age
differs from the age the report states by more than ``AGE_TOLERANCE_YEARS`` (the interview asks it
and has it confirmed): a second report of one person, placed near someone nobody reached, is not a
find of them but a false report. Then, per matched victim: time to find,
location error (and whether it lies within the uncertainty the robots stated, and within twice it),
vitals within tolerance (heart rate ±5 bpm, respiratory rate ±3/min), acuity exact / under- /
over-triage against the record's true label, and whether the complaint category matches. And the
hub's "may be reported twice" hints: how many false reports they point at, and how many pairs of two
real people they offer as one.
"""

import math
import statistics
from dataclasses import dataclass
from datetime import datetime
from typing import Any

from pydantic import BaseModel

from artemis_shared.complaints import UNKNOWN, primary
from artemis_sim.scene import PatientRecord, Scene, SceneVictim

HR_TOLERANCE_BPM = 5.0
RR_TOLERANCE_PER_MIN = 3.0
AGE_TOLERANCE_YEARS = 2.0  # ages are said in whole years; an infant's record may say 0.4


@dataclass(frozen=True)
class ReportedVictim:
    """What the hub says about one victim (from its REST API)."""

    victim_id: int
    x_m: float
    y_m: float
    found_at: datetime
    acuity: int | None
    heart_rate_bpm: float | None
    resp_rate_per_min: float | None
    complaint_category: str | None
    location_uncertainty_m: float | None = None  # the robots' own guess, as the hub combines it
    possible_duplicates: tuple[int, ...] = ()  # the hub's offer: other reports that may be this one
    age_years: float | None = None  # as the interview got it (None: not asked, not heard, not said)


class VictimScore(BaseModel):
    truth_id: str
    reported_id: int | None
    true_acuity: int | None
    reported_acuity: int | None
    found_after_s: float | None
    location_error_m: float | None
    stated_uncertainty_m: float | None = None
    # Judged on the unrounded error: 1.004 m against a stated 1.0 m is outside it, though shown as 1.0.
    within_stated: bool | None = None
    within_twice_stated: bool | None = None
    heart_rate_ok: bool | None  # None: no reading or no true value to compare
    resp_rate_ok: bool | None
    complaint_ok: bool | None


class RunScore(BaseModel):
    victims_total: int
    found: int
    missed: int
    false_reports: int
    # Live victims the hub lists with no position: neither a find nor a false report, but on the board.
    reports_without_position: int = 0
    seconds_to_all_found: float | None
    seconds_to_each_level_1_2: dict[str, float | None]
    location_error_median_m: float | None
    location_error_max_m: float | None
    within_stated_uncertainty: str  # is the robots' "±N m" honest? judged where one was stated
    within_twice_stated_uncertainty: str
    heart_rate_within_5: str
    resp_rate_within_3: str
    acuity_exact: str
    under_triage: str
    over_triage: str
    complaints_recognised: str
    # False reports the hub offers to a responder as possibly someone already listed (either way round).
    false_reports_offered_as_duplicates: str
    # Pairs of reports of two different real people the hub offers as possibly one (a needless question).
    two_people_offered_as_one: int
    per_victim: list[VictimScore]


def match(truth: list[SceneVictim], reports: list[ReportedVictim], max_match_m: float) -> dict[str, int]:
    """Truth id -> reported id: globally nearest pairs first, each side used once, ages agreeing."""
    pairs = sorted(
        (math.dist((t.x_m, t.y_m), (r.x_m, r.y_m)), t.victim_id, r.victim_id)
        for t in truth
        for r in reports
        if not _ages_disagree(t, r)
    )
    matched: dict[str, int] = {}
    used: set[int] = set()
    for distance, truth_id, report_id in pairs:
        if distance <= max_match_m and truth_id not in matched and report_id not in used:
            matched[truth_id] = report_id
            used.add(report_id)
    return matched


def _ages_disagree(victim: SceneVictim, report: ReportedVictim) -> bool:
    true_age = victim.record.age_years if victim.record else None
    if true_age is None or report.age_years is None:
        return False
    return abs(true_age - report.age_years) > AGE_TOLERANCE_YEARS


def _within(reported: float | None, true: float | None, tolerance: float) -> bool | None:
    if reported is None or true is None:
        return None
    return abs(reported - true) <= tolerance


def true_complaint_category(record: PatientRecord | None) -> str:
    """The record's coded category (NHAMCS), else what the mapper reads in its written complaint."""
    if record is None:
        return UNKNOWN
    if record.complaint_category is not None:
        return record.complaint_category
    return primary(record.complaint) if record.complaint else UNKNOWN


def _complaint_ok(victim: SceneVictim, report: ReportedVictim) -> bool | None:
    truth = true_complaint_category(victim.record)
    if truth == UNKNOWN:
        return None
    return report.complaint_category == truth


def score_victim(victim: SceneVictim, report: ReportedVictim | None, started_at: datetime) -> VictimScore:
    record = victim.record
    if report is None:
        return VictimScore(
            truth_id=victim.victim_id,
            reported_id=None,
            true_acuity=record.acuity if record else None,
            reported_acuity=None,
            found_after_s=None,
            location_error_m=None,
            heart_rate_ok=None,
            resp_rate_ok=None,
            complaint_ok=None,
        )
    error = math.dist((victim.x_m, victim.y_m), (report.x_m, report.y_m))
    return VictimScore(
        truth_id=victim.victim_id,
        reported_id=report.victim_id,
        true_acuity=record.acuity if record else None,
        reported_acuity=report.acuity,
        found_after_s=round((report.found_at - started_at).total_seconds(), 1),
        location_error_m=round(error, 2),
        stated_uncertainty_m=report.location_uncertainty_m,
        within_stated=_inside(error, report.location_uncertainty_m, 1.0),
        within_twice_stated=_inside(error, report.location_uncertainty_m, 2.0),
        heart_rate_ok=_within(
            report.heart_rate_bpm, record.heart_rate_bpm if record else None, HR_TOLERANCE_BPM
        ),
        resp_rate_ok=_within(
            report.resp_rate_per_min, record.resp_rate_per_min if record else None, RR_TOLERANCE_PER_MIN
        ),
        complaint_ok=_complaint_ok(victim, report),
    )


def _share(flags: list[bool | None]) -> str:
    """'k/n (p%)' over the cases that could be judged."""
    judged = [f for f in flags if f is not None]
    if not judged:
        return "0/0"
    return f"{sum(judged)}/{len(judged)} ({100 * sum(judged) / len(judged):.0f}%)"


def _triage_flags(
    scores: list[VictimScore],
) -> tuple[list[bool | None], list[bool | None], list[bool | None]]:
    judged = [(s.true_acuity, s.reported_acuity) for s in scores if s.true_acuity and s.reported_acuity]
    return ([r == t for t, r in judged], [r > t for t, r in judged], [r < t for t, r in judged])


def score_run(
    scene: Scene,
    reports: list[ReportedVictim],
    started_at: datetime,
    max_match_m: float = 5.0,
    unplaced: int = 0,
) -> RunScore:
    matched = match(scene.victims, reports, max_match_m)
    by_id = {r.victim_id: r for r in reports}
    scores = [score_victim(v, by_id.get(matched.get(v.victim_id, -1)), started_at) for v in scene.victims]
    found = [s for s in scores if s.reported_id is not None]
    errors = [s.location_error_m for s in found if s.location_error_m is not None]
    times = [s.found_after_s for s in found if s.found_after_s is not None]
    exact, under, over = _triage_flags(scores)
    return RunScore(
        victims_total=len(scores),
        found=len(found),
        missed=len(scores) - len(found),
        false_reports=len(reports) - len(found),
        reports_without_position=unplaced,
        seconds_to_all_found=max(times) if len(found) == len(scores) and times else None,
        seconds_to_each_level_1_2={s.truth_id: s.found_after_s for s in scores if s.true_acuity in (1, 2)},
        location_error_median_m=round(statistics.median(errors), 2) if errors else None,
        location_error_max_m=max(errors) if errors else None,
        within_stated_uncertainty=_share([s.within_stated for s in found]),
        within_twice_stated_uncertainty=_share([s.within_twice_stated for s in found]),
        heart_rate_within_5=_share([s.heart_rate_ok for s in found]),
        resp_rate_within_3=_share([s.resp_rate_ok for s in found]),
        acuity_exact=_share(exact),
        under_triage=_share(under),
        over_triage=_share(over),
        complaints_recognised=_share([s.complaint_ok for s in found]),
        false_reports_offered_as_duplicates=_share(_false_reports_offered(reports, matched)),
        two_people_offered_as_one=_two_people_offered(reports, matched),
        per_victim=scores,
    )


def _offered_pairs(reports: list[ReportedVictim]) -> set[frozenset[int]]:
    return {frozenset((r.victim_id, other)) for r in reports for other in r.possible_duplicates}


def _false_reports_offered(reports: list[ReportedVictim], matched: dict[str, int]) -> list[bool | None]:
    true_ones = set(matched.values())
    offered = {i for pair in _offered_pairs(reports) for i in pair}
    return [r.victim_id in offered for r in reports if r.victim_id not in true_ones]


def _two_people_offered(reports: list[ReportedVictim], matched: dict[str, int]) -> int:
    true_ones = set(matched.values())
    return sum(pair <= true_ones for pair in _offered_pairs(reports))


def _inside(error_m: float, stated_m: float | None, times: float) -> bool | None:
    return None if stated_m is None else error_m <= times * stated_m


def reports_from_hub(details: list[dict[str, Any]]) -> tuple[list[ReportedVictim], int]:
    """The hub's live victims with a position as reports, and how many live ones have none. A detail
    fetched just after its victim was merged away still says so, and is that person again."""
    live = [d for d in details if d.get("merged_into_id") is None]
    placed = [reported_from_hub(d) for d in live if d["x_m"] is not None and d["y_m"] is not None]
    return placed, len(live) - len(placed)


def reported_from_hub(detail: dict[str, Any]) -> ReportedVictim:
    """A hub VictimDetail (GET /api/v1/victims/{id}) as the scorer sees it: latest vitals values."""
    latest: dict[str, float] = {}
    for reading in sorted(detail["vitals"], key=lambda v: v["created_at"]):
        latest |= {k: reading[k] for k in ("heart_rate_bpm", "resp_rate_per_min") if reading[k] is not None}
    return ReportedVictim(
        victim_id=detail["id"],
        x_m=detail["x_m"],
        y_m=detail["y_m"],
        found_at=datetime.fromisoformat(detail["found_at"].replace("Z", "+00:00")),
        acuity=detail["acuity"],
        heart_rate_bpm=latest.get("heart_rate_bpm"),
        resp_rate_per_min=latest.get("resp_rate_per_min"),
        complaint_category=detail.get("complaint_category"),
        location_uncertainty_m=detail.get("location_uncertainty_m"),
        possible_duplicates=tuple(d["victim_id"] for d in detail.get("possible_duplicates", [])),
        age_years=detail.get("age_years"),
    )


def markdown(run: RunScore, title: str) -> str:
    lines = [f"# {title}", "", "| measure | value |", "|---|---|"]
    for name in (
        "victims_total",
        "found",
        "missed",
        "false_reports",
        "reports_without_position",
        "seconds_to_all_found",
        "location_error_median_m",
        "location_error_max_m",
        "within_stated_uncertainty",
        "within_twice_stated_uncertainty",
        "heart_rate_within_5",
        "resp_rate_within_3",
        "acuity_exact",
        "under_triage",
        "over_triage",
        "complaints_recognised",
        "false_reports_offered_as_duplicates",
        "two_people_offered_as_one",
    ):
        lines.append(f"| {name.replace('_', ' ')} | {getattr(run, name)} |")
    lines += [
        "",
        "| victim | true ESI | reported ESI | found after (s) | location error (m) | stated 1-sigma (m) |"
        " HR ok | RR ok | complaint ok |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for s in run.per_victim:
        lines.append(
            f"| {s.truth_id} | {s.true_acuity} | {s.reported_acuity} | {s.found_after_s} |"
            f" {s.location_error_m} | {s.stated_uncertainty_m} | {s.heart_rate_ok} | {s.resp_rate_ok} |"
            f" {s.complaint_ok} |"
        )
    return "\n".join(lines) + "\n"
