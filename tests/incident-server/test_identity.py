"""Whether two sets of reports can be one person, by the ages the person gave."""

from artemis_hub.victim.identity import AGE_TOLERANCE_YEARS, stated_ages, why_two_people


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
