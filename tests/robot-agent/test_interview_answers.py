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


@pytest.mark.parametrize(
    "text",
    [
        "Yes, no problem.",
        "yes no problem",
        "No problem.",
        "Not a problem.",
        "sure no worries",
        "Yes I can, no trouble.",
        "I can walk, no problem at all.",
    ],
)
def test_a_reassurance_is_not_a_no(text: str) -> None:
    # To "Can you walk?": the "no" of "no problem" made each of these a no.
    assert yes_no(text) is True


@pytest.mark.parametrize(
    ("text", "answer"),
    [
        ("No, I can't.", False),
        ("not really", False),
        ("Yes... no, I can't.", False),
        ("No problem, I can't.", False),
        ("No, no problem.", False),  # a no, then a reassurance: still the no
        ("no problem is my leg", None),  # "No. Problem is my leg", unpunctuated: no yes in it
        ("No problem, my leg is stuck.", None),
    ],
)
def test_a_reassurance_leaves_the_rest_of_the_answer_to_decide(text: str, answer: bool | None) -> None:
    assert yes_no(text) is answer


@pytest.mark.parametrize(
    "text", ["That's correct.", "that is correct", "Exactly.", "exactly right", "That's true.", "Absolutely."]
)
def test_an_age_read_back_is_confirmed_in_other_words(text: str) -> None:
    # "You said 45 years old. Is that right?" -- each of these was no answer, and the age was lost.
    assert yes_no(text) is True


@pytest.mark.parametrize(
    "text", ["Yes, that's wrong.", "That's wrong.", "wrong", "Incorrect.", "Yes, it isn't."]
)
def test_wrong_is_a_no(text: str) -> None:
    # "Yes, that's wrong" opened like a yes and kept the misheard age.
    assert yes_no(text) is False


@pytest.mark.parametrize(
    "text",
    ["I can hear you.", "I can move my arms.", "Yes, I can hear you.", "I will die here.", "I do need help."],
)
def test_another_feat_is_no_walk(text: str) -> None:
    # To "Can you walk?": "I can ..." opened like a yes, and START sent them to Minor.
    assert yes_no(text) is None


@pytest.mark.parametrize(
    "text", ["I can, I can.", "I can still walk.", "Yes, I can do it.", "I will.", "I do."]
)
def test_i_can_alone_or_as_walking_is_still_a_yes(text: str) -> None:
    assert yes_no(text) is True


@pytest.mark.parametrize(
    "text",
    ["Yes, my leg is broken.", "yes i m stuck", "Yes, I'm trapped.", "Yes, I'm bleeding.", "Yes, it hurts."],
)
def test_an_injury_beside_a_yes_is_no_walk(text: str) -> None:
    # The "yes" of someone who heard the question: "Yes, my leg is broken" was a walking yes.
    assert yes_no(text) is None


@pytest.mark.parametrize("text", ["I don't know.", "I'm not sure.", "No idea.", "Yes, I don't know."])
def test_not_knowing_is_no_answer(text: str) -> None:
    # "I don't know" was a confident no for its "don't".
    assert yes_no(text) is None


def test_not_knowing_beside_a_no_is_the_no() -> None:
    assert yes_no("I can't, I don't know.") is False


@pytest.mark.parametrize(
    "text",
    [
        "It's been hurting for two days.",
        "Two hours, very bad.",
        "I have two broken legs.",
        "I fell three meters.",
        "It's 10 minutes.",
    ],
)
def test_a_number_that_counts_something_is_no_score(text: str) -> None:
    # "It's been hurting for two days" was pain 2.
    assert pain_score(text) is None


def test_a_score_beside_a_count_is_the_score() -> None:
    assert pain_score("eight, for two hours") == 8
    assert pain_score("I've been here three hours, it's an eight") == 8


@pytest.mark.parametrize("text", ["It's a bad one.", "The worst one.", "One of my legs."])
def test_one_as_a_pronoun_is_no_score(text: str) -> None:
    # "It's a bad one" was pain 1.
    assert pain_score(text) is None


def test_one_as_a_number_is_still_one() -> None:
    assert pain_score("It's a one.") == pain_score("one") == 1
    assert age_years("twenty one") == 21


@pytest.mark.parametrize(
    "text",
    [
        "No pain in my arm but my leg hurts so much.",
        "It's not hurting too bad.",
        "It doesn't hurt that much.",
        "It doesn't hurt when I sit still.",
    ],
)
def test_a_limited_no_pain_is_no_zero(text: str) -> None:
    # Each was pain 0, the first from someone whose leg hurts "so much".
    assert pain_score(text) is None


def test_a_plain_no_pain_is_still_zero() -> None:
    assert (
        pain_score("No pain.") == pain_score("It doesn't hurt anymore.") == pain_score("I'm not hurt.") == 0
    )


@pytest.mark.parametrize(
    "text", ["I was born in eighty.", "born in seventy two", "six months", "I fell two meters."]
)
def test_a_year_of_birth_or_another_count_is_no_age(text: str) -> None:
    # "born in eighty" was an age of 80; "six months" one of 6 years.
    assert age_years(text) is None


def test_an_age_beside_a_count_is_the_age() -> None:
    assert age_years("I'm 45, I've been here two hours") == 45
    assert age_years("forty five years old") == 45
