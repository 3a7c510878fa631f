"""The scorer: nearest-first matching, each side once; DARPA tolerances; under/over-triage."""

from datetime import UTC, datetime, timedelta
from typing import Any

import pytest

from artemis_sim import score_cli
from artemis_sim.scene import PatientRecord, Scene, SceneVictim
from artemis_sim.scorer import ReportedVictim, markdown, match, score_run

T0 = datetime(2026, 1, 1, tzinfo=UTC)


def _victim(
    name: str, x: float, y: float, acuity: int, hr: float = 100, rr: float = 20, age: float | None = None
) -> SceneVictim:
    record = PatientRecord(
        source="test",
        acuity=acuity,
        age_years=age,
        heart_rate_bpm=hr,
        resp_rate_per_min=rr,
        complaint="chest pain",
    )
    return SceneVictim(
        victim_id=name, x_m=x, y_m=y, posture="lying", walks=False, responsive=True, record=record
    )


def _report(
    ident: int,
    x: float,
    y: float,
    after_s: float,
    acuity: int | None,
    hr: float | None = None,
    rr: float | None = None,
    category: str | None = None,
    uncertainty: float | None = None,
    duplicates: tuple[int, ...] = (),
    age: float | None = None,
) -> ReportedVictim:
    return ReportedVictim(
        victim_id=ident,
        x_m=x,
        y_m=y,
        found_at=T0 + timedelta(seconds=after_s),
        acuity=acuity,
        heart_rate_bpm=hr,
        resp_rate_per_min=rr,
        complaint_category=category,
        location_uncertainty_m=uncertainty,
        possible_duplicates=duplicates,
        age_years=age,
    )


def _scene(*victims: SceneVictim) -> Scene:
    return Scene(name="t", seed=0, width_m=30, height_m=30, rubble=[], victims=list(victims))


def test_matching_takes_nearest_pairs_first_and_uses_each_once() -> None:
    truth = [_victim("a", 0, 0, 3), _victim("b", 3, 0, 3)]
    reports = [_report(1, 2.6, 0, 1, None), _report(2, 2.9, 0, 1, None)]
    assert match(truth, reports, max_match_m=5) == {"b": 2, "a": 1}
    assert match(truth, [_report(3, 20, 20, 1, None)], max_match_m=5) == {}


def test_a_run_is_scored_with_darpa_tolerances_and_triage_direction() -> None:
    scene = _scene(
        _victim("a", 1, 1, acuity=1, hr=130, rr=30),
        _victim("b", 10, 10, acuity=3),
        _victim("c", 20, 20, acuity=4),
    )
    reports = [
        _report(
            1, 1.5, 1.0, 40, acuity=2, hr=126, rr=34, category="chest_pain"
        ),  # HR ok, RR off, under-triaged
        _report(
            2, 10, 11, 90, acuity=2, hr=107, category="abdominal_pain", uncertainty=0.8
        ),  # HR off by 7, over-triaged, 1 m off
        _report(3, 25, 1, 100, acuity=5),  # nobody there: a false report
    ]
    run = score_run(scene, reports, T0)
    assert (run.found, run.missed, run.false_reports) == (2, 1, 1)
    assert run.seconds_to_all_found is None
    assert run.seconds_to_each_level_1_2 == {"a": 40.0}
    assert run.location_error_median_m == 0.75
    assert (run.within_stated_uncertainty, run.within_twice_stated_uncertainty) == ("0/1 (0%)", "1/1 (100%)")
    assert (run.heart_rate_within_5, run.resp_rate_within_3) == ("1/2 (50%)", "0/1 (0%)")
    assert (run.acuity_exact, run.under_triage, run.over_triage) == ("0/2 (0%)", "1/2 (50%)", "1/2 (50%)")
    assert run.complaints_recognised == "1/2 (50%)"


def test_the_hubs_duplicate_hints_are_scored_against_who_is_really_there() -> None:
    scene = _scene(
        _victim("a", 1, 1, acuity=3),
        _victim("b", 2.5, 1, acuity=3),
        _victim("c", 20, 20, acuity=3),
    )
    reports = [
        _report(1, 1, 1, 10, None, duplicates=(2, 3)),
        _report(2, 2.5, 1, 20, None, duplicates=(1,)),  # b: a real second person, offered as a
        _report(3, 2.0, 3.0, 30, None, duplicates=(1,)),  # a again, 2.2 m off: offered
        _report(4, 21, 21, 40, None),  # c again, not offered
        _report(5, 20, 20, 50, None),
    ]
    run = score_run(scene, reports, T0)
    assert (run.found, run.false_reports) == (3, 2)
    assert run.false_reports_offered_as_duplicates == "1/2 (50%)"
    assert run.two_people_offered_as_one == 1  # the pair (1, 2), counted once for both directions


def test_a_second_report_of_one_person_is_no_find_of_someone_else_near_by() -> None:
    # Session 23's scenario: robot-2 reported v2 (46, confirmed) again 2.1 m from robot-1's report,
    # 4.9 m from v1 (36), whom nobody reached; by distance alone that was a find of v1.
    scene = _scene(_victim("v1", 12.0, 12.2, 3, age=36), _victim("v2", 12.2, 6.3, 3, age=46))
    reports = [
        _report(3, 11.8, 6.5, 200, 2, age=46, duplicates=(5,)),
        _report(5, 13.9, 7.6, 480, 2, age=46, duplicates=(3,)),
    ]
    run = score_run(scene, reports, T0)
    assert (run.found, run.false_reports) == (1, 1)
    assert run.false_reports_offered_as_duplicates == "1/1 (100%)"
    assert run.two_people_offered_as_one == 0
    # Ages within the tolerance, or not known on either side, still match by distance alone.
    assert match(scene.victims, [_report(7, 13.9, 7.6, 1, None, age=37)], 5) == {"v1": 7}
    assert match(scene.victims, [_report(8, 13.9, 7.6, 1, None)], 5) == {"v2": 8}


def test_a_coded_complaint_is_held_to_its_code_not_to_what_the_mapper_reads_in_its_words() -> None:
    # NHAMCS 2020: "Oth symptoms/problems relat to psycho..." is RFV 11650, psychiatric; the mapper
    # reads "other" in the words the victim says, and the robot is still held to the code.
    victim = _victim("a", 0, 0, 3)
    assert victim.record is not None
    victim.record.complaint, victim.record.complaint_category = (
        "other symptoms problems related",
        "psychiatric",
    )
    run = score_run(_scene(victim), [_report(1, 0, 0, 60, 3, category="psychiatric")], T0)
    assert run.complaints_recognised == "1/1 (100%)"
    run = score_run(_scene(victim), [_report(1, 0, 0, 60, 3, category="other")], T0)
    assert run.complaints_recognised == "0/1 (0%)"


def test_within_the_stated_sigma_is_judged_on_the_error_before_it_is_rounded() -> None:
    # 1.004 m is shown as 1.0 m; against a stated 1.0 m it is still outside.
    run = score_run(_scene(_victim("a", 0, 0, 3)), [_report(1, 1.004, 0, 10, 3, uncertainty=1.0)], T0)
    assert run.per_victim[0].location_error_m == 1.0
    assert run.within_stated_uncertainty == "0/1 (0%)"
    assert run.within_twice_stated_uncertainty == "1/1 (100%)"


def _detail(ident: int, x: float | None, merged_into: int | None = None) -> dict[str, Any]:
    return {
        "id": ident,
        "x_m": x,
        "y_m": None if x is None else 0.0,
        "found_at": "2026-01-01T00:01:00Z",
        "acuity": 3,
        "vitals": [],
        "merged_into_id": merged_into,
    }


def test_a_victim_merged_away_while_the_board_is_read_is_no_second_report(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # The robots still run while the run is scored: victim 2 was merged into 1 between the list and
    # its detail, which still answers, with the position it keeps for an undo.
    details = [_detail(1, 0.2), _detail(2, 0.5, merged_into=1)]
    monkeypatch.setattr(score_cli, "fetch_details", lambda _url, _token: details)
    run = score_cli.score_from_hub(_scene(_victim("a", 0, 0, 3)), "http://hub", "t", T0)
    assert (run.found, run.false_reports) == (1, 0)


def test_victims_on_the_board_with_no_position_are_counted_not_dropped(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # Victim 3 is on the board with no position (a sighting without a range, no report yet).
    details = [_detail(1, 0.2), _detail(3, None)]
    monkeypatch.setattr(score_cli, "fetch_details", lambda _url, _token: details)
    run = score_cli.score_from_hub(_scene(_victim("a", 0, 0, 3)), "http://hub", "t", T0)
    assert (run.found, run.false_reports, run.reports_without_position) == (1, 0, 1)
    assert "| reports without position | 1 |" in markdown(run, "t")
