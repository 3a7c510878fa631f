"""Parsing recognised speech into answers (pure)."""

import pytest

from artemis_robot.interview.answers import age_years, complaint, numbers_in, pain_score, yes_no


@pytest.mark.parametrize(
    ("text", "numbers"),
    [
        ("I'm 67 years old.", [67]),
        ("sixty seven", [67]),
        ("forty-five", [45]),
        ("about seven out of ten", [7, 10]),
        ("one hundred and five", [105]),
        ("one hundred twenty three", [123]),
        ("five six", [5, 6]),
        ("seven and eight", [7, 8]),
        ("I'm out here.", []),
        ("", []),
    ],
)
def test_numbers_in_digits_and_words(text: str, numbers: list[float]) -> None:
    assert numbers_in(text) == numbers


def test_pain_is_the_one_number_on_the_scale() -> None:
    assert pain_score("The pain is 8.") == 8
    assert pain_score("seven out of ten") == 7
    assert pain_score("8 out of 10.") == 8
    assert pain_score("8/10") == pain_score("8.10") == 8  # how Whisper writes "eight out of ten"
    assert pain_score("It is a twelve") is None  # off the 0-10 scale: ask again, don't clamp
    assert pain_score("five or six") is None  # two answers: ask again
    assert pain_score("no pain") == 0
    assert pain_score("it hurts a lot") is None
    assert pain_score(None) is None


def test_age_in_range() -> None:
    assert age_years("I am 67 years old.") == 67
    assert age_years("I'm twenty-two") == 22
    assert age_years("I'm 67, 67 years old") == 67
    assert age_years("I don't know.") is None
    assert age_years("two hundred") is None


@pytest.mark.parametrize(
    "text", ["On a scale of 0 to 10, it's an 8.", "From zero to ten, eight.", "Eight, on a 0-10 scale."]
)
def test_the_scale_said_back_is_not_part_of_the_score(text: str) -> None:
    assert pain_score(text) == 8


def test_a_hundred_and_more_is_one_number() -> None:
    # "a hundred and two" was read as 2: a centenarian asked to confirm being two years old.
    assert numbers_in("a hundred and two") == [102]
    assert age_years("I'm a hundred and one.") == 101
    assert age_years("I'm a hundred.") == 100
    assert numbers_in("one hundred and fifteen") == [115]


def test_a_garbled_age_is_no_answer_rather_than_a_wrong_one() -> None:
    assert age_years("I'm six six seven years old.") is None  # sixty-seven, misheard
    assert age_years("I am 6.7 years old.") is None


@pytest.mark.parametrize(
    ("text", "answer"),
    [
        ("Yes, I can walk.", True),
        ("Yeah.", True),
        ("Okay", True),
        ("No, I can't walk.", False),
        ("I cannot", False),
        ("I don't think so", False),
        ("Yes, but I can't stand", False),  # negation wins
        ("Uh, yes.", True),
        ("Right.", True),
        ("Yes, that's right.", True),
        # To "Can you walk?": a yes word inside the answer is no yes, or START sends them to Minor.
        ("My right leg is broken", None),
        ("I'm okay but my leg is stuck", None),
        ("I can barely stand", None),
        ("I can try", None),
        ("Okay, my leg hurts", None),
        ("hmm", None),
        (None, None),
    ],
)
def test_yes_no(text: str | None, answer: bool | None) -> None:
    assert yes_no(text) is answer


@pytest.mark.parametrize(
    "text",
    [
        "Yes, with help.",
        "Yeah, with a crutch.",
        "I can walk if you help me.",
        "Yes, if someone holds me.",
        "Yes, slowly.",
        "I can crawl.",
        "I can stand.",
        "Yeah, I think I can.",
        "Yes, probably.",
    ],
)
def test_a_walk_that_needs_help_or_is_unsure_is_no_yes(text: str) -> None:
    # To "Can you walk?": START's walking wounded walk unaided, and a yes sends them to Minor before
    # any vital is looked at; a qualified yes is asked again and, if it stays so, left unknown.
    assert yes_no(text) is None


def test_complaint_uses_the_shared_mapper() -> None:
    found = complaint("My leg is broken and it hurts.")
    assert found is not None and found.category == "limb_injury"
    chest = complaint("I have chest pain and I can't breathe")
    assert chest is not None and chest.category in {"chest_pain", "breathing_difficulty"}
    assert complaint("nothing") is None  # "no complaint" is no answer, so the robot asks again
    assert complaint(None) is None
    other = complaint("the purple elephant")
    assert other is not None and other.category == "other"


def test_a_score_given_beside_no_pain_words_is_the_score() -> None:
    assert pain_score("It's not hurting too bad, maybe a four") == 4
    assert pain_score("no pain in my arm but my leg is an eight") == 8
    assert pain_score("I'd say eight, not hurt that bad") == 8
    assert pain_score("It doesn't hurt.") == pain_score("It doesn\u2019t hurt.") == 0  # Whisper's apostrophes
    assert pain_score("It doesn't hurt, five or six") is None  # two scores: ask again, not 0


def test_a_cry_is_not_a_zero() -> None:
    assert pain_score("I have the pain, my dog, or my... So much pain, oh, and hurt so much...") is None
    assert pain_score("Oh, eight out of ten.") == 8
