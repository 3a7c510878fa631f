"""Whether two sets of reports can be one person, by the ages the person gave and where they lie."""

import pytest

from artemis_hub.victim.identity import AGE_TOLERANCE_YEARS, could_be_one_place, stated_ages, why_two_people


def test_ages_far_apart_are_two_people_and_close_ones_may_be_one() -> None:
    assert why_two_people([30.0], [71.0]) == "ages 30 and 71 were given"
    assert why_two_people([50.0], [52.0]) is None
    assert why_two_people([50.0], [50.0 + AGE_TOLERANCE_YEARS]) is None
    assert why_two_people([50.0], [50.5 + AGE_TOLERANCE_YEARS]) is not None


def test_a_person_who_gave_no_age_says_nothing_either_way() -> None:
    assert why_two_people([], [71.0]) is None
    assert why_two_people([30.0], []) is None


def test_any_disagreeing_pair_is_enough() -> None:
    assert why_two_people([30.0, 31.0], [32.0, 80.0]) == "ages 30 and 80 were given"


def test_stated_ages_skip_reports_without_one() -> None:
    reports = [{"age_years": 30}, {"age_years": None}, {}, None, {"age_years": 8.5}]
    assert stated_ages(reports) == [30.0, 8.5]


def test_two_places_may_be_one_person_within_twice_the_robots_combined_uncertainty() -> None:
    assert could_be_one_place(1.2, 1.6, floor_m=2.0) == pytest.approx(4.0)  # 2 * hypot(1.2, 1.6)
    assert could_be_one_place(0.3, 0.4, floor_m=2.0) == 2.0  # never closer than the merge radius
    assert could_be_one_place(None, 1.5, floor_m=2.0) == pytest.approx(3.0)  # no guess: taken as exact
    assert could_be_one_place(None, None, floor_m=2.0) == 2.0


def test_one_robots_two_reports_are_set_apart_only_by_what_it_drifted_in_between() -> None:
    # robot-2 in a bench run: a 45-year-old at 1.61 m stated, then a 2-year-old 3 minutes on at 2.22 m.
    assert could_be_one_place(1.61, 2.22, floor_m=3.0) == pytest.approx(5.48, abs=0.01)  # two robots
    assert could_be_one_place(1.61, 2.22, floor_m=3.0, one_reckoning=True) == pytest.approx(3.06, abs=0.01)
    assert could_be_one_place(1.0, 3.0, floor_m=3.0, one_reckoning=True) == pytest.approx(5.66, abs=0.01)
