"""The interview state machine (pure): re-asking, giving up, silence, the command, the time budget."""

import pytest

from artemis_robot.interview.answers import Complaint
from artemis_robot.interview.dialogue import Interview, Prompt
from artemis_robot.interview.script import AGE, COMPLAINT, HEAR_ME, PAIN, RAISE_ARM, SCRIPT, WALK
from artemis_robot.mission.assessment import _complaint
from artemis_robot.speech.recognition import HeardWord, Recognition

SILENCE = Recognition(None, None, "test")


def said(text: str) -> Recognition:
    return Recognition(text, 0.9, "test")


def current(interview: Interview) -> Prompt:
    prompt = interview.prompt(0.0)
    assert prompt is not None
    return prompt


def test_a_cooperative_victim_is_asked_each_question_once() -> None:
    interview = Interview(SCRIPT)
    replies = {
        "hear_me": "Yes, I can hear you.",
        "complaint": "My leg is broken.",
        "pain": "The pain is 8.",
        "age": "I am 67 years old.",
        "age_confirm": "Yes.",
        "raise_arm": "Okay.",
        "walk": "No, I can't walk.",
    }
    asked = []
    while (prompt := interview.prompt(0.0)) is not None:
        asked.append(prompt.question.question_id)
        interview.hear(said(replies[prompt.question.question_id]))
        if prompt.question.question_id == "raise_arm":
            interview.observe_command(True)
    assert asked == ["hear_me", "complaint", "pain", "age", "age_confirm", "raise_arm", "walk"]
    answers = interview.outcome.answers
    assert answers["complaint"] == Complaint("My leg is broken.", "limb_injury")
    assert (answers["pain"], answers["age"], answers["walk"]) == (8, 67, False)
    assert interview.outcome.command_obeyed is True and interview.outcome.spoke


def test_silence_is_reasked_with_other_words_then_the_answer_is_kept() -> None:
    interview = Interview((HEAR_ME, AGE))
    interview.hear(said("yes"))
    assert current(interview).wording == AGE.text
    interview.hear(SILENCE)
    second = current(interview)
    assert second.attempt == 2 and second.wording.startswith(AGE.reask_silent)
    interview.hear(said("I'm forty two"))
    interview.hear(said("Yes."))  # "You said 42 years old. Is that right?"
    assert interview.outcome.answers["age"] == 42 and interview.prompt(0.0) is None


def test_an_unclear_answer_is_reasked_then_given_up_without_a_guess() -> None:
    interview = Interview((HEAR_ME, AGE, WALK))
    interview.hear(said("yes"))
    interview.hear(said("I'm out here."))
    assert current(interview).wording.startswith(AGE.reask_unclear)
    interview.hear(said("over there"))
    assert current(interview).question is WALK  # moved on after AGE.attempts
    assert "age" not in interview.outcome.answers


def test_an_unplaced_complaint_is_asked_once_more_and_kept_if_it_stays_unplaced() -> None:
    interview = Interview((COMPLAINT,))
    interview.hear(said("the purple elephant"))
    assert current(interview).attempt == 2
    interview.hear(said("the purple elephant again"))
    assert interview.outcome.answers["complaint"] == Complaint("the purple elephant again", "other")


@pytest.mark.parametrize("reply", [SILENCE, Recognition(None, None, "test", error="decoder failed")])
def test_an_unplaced_complaint_is_kept_when_the_reask_brings_no_answer(reply: Recognition) -> None:
    # The one complaint the victim gave was dropped when asking it again brought silence or a voice
    # the engine could not write down, and the report went out with none.
    interview = Interview((COMPLAINT, PAIN))
    interview.hear(said("the purple elephant"))
    interview.hear(reply)
    assert current(interview).question is PAIN
    assert interview.outcome.answers["complaint"] == Complaint("the purple elephant", "other")
    chief = _complaint(interview.outcome)  # as reported: with the words' confidence, not the silence's
    assert chief is not None and (chief.text, chief.confidence) == ("the purple elephant", 0.9)


def test_a_victim_silent_through_every_greeting_gets_one_command_and_nothing_else() -> None:
    interview = Interview(SCRIPT)
    for attempt in range(1, HEAR_ME.attempts + 1):
        prompt = current(interview)
        assert (prompt.question, prompt.attempt) == (HEAR_ME, attempt)
        interview.hear(SILENCE)
    command = current(interview)
    assert command.question.question_id == RAISE_ARM.question_id
    interview.hear(SILENCE)
    interview.observe_command(False)
    assert interview.prompt(0.0) is None
    assert not interview.outcome.spoke and interview.outcome.command_obeyed is False


def test_a_command_not_obeyed_is_repeated_once() -> None:
    interview = Interview((RAISE_ARM, WALK))
    interview.hear(said("what"))
    interview.observe_command(False)
    again = current(interview)
    assert again.question is RAISE_ARM and again.attempt == 2
    interview.hear(said("I can't"))
    interview.observe_command(False)
    assert current(interview).question is WALK and interview.outcome.command_obeyed is False


def test_nothing_more_is_asked_past_the_time_budget() -> None:
    interview = Interview(SCRIPT, max_duration_s=30.0)
    assert interview.prompt(29.9) is not None
    assert interview.prompt(30.0) is None and interview.outcome.timed_out


def test_an_interview_cut_short_keeps_its_answers_and_asks_nothing_more() -> None:
    interview = Interview(SCRIPT)
    interview.hear(said("yes I can hear you"))
    interview.cut_short()
    assert interview.prompt(0.0) is None and interview.outcome.cut_short
    assert [e.heard.text for e in interview.outcome.exchanges] == ["yes I can hear you"]
    assert not interview.outcome.timed_out


def test_cutting_short_an_interview_already_over_changes_nothing() -> None:
    interview = Interview((WALK,))
    interview.hear(said("yes"))
    interview.cut_short()
    assert not interview.outcome.cut_short and interview.outcome.answers == {"walk": True}


def test_hearing_after_the_end_is_an_error() -> None:
    interview = Interview((WALK,))
    interview.hear(said("yes"))
    with pytest.raises(ValueError, match="already over"):
        interview.hear(said("yes"))


def test_a_voice_the_engine_failed_on_is_a_response_not_silence() -> None:
    failed = Recognition(None, None, "test", error="RequestError: no network")
    interview = Interview((HEAR_ME, AGE))
    interview.hear(failed)
    again = current(interview)
    assert again.question is HEAR_ME and again.wording.startswith(HEAR_ME.reask_unclear)
    interview.hear(failed)
    interview.hear(failed)
    assert current(interview).question is AGE  # not the silent path (the lone command)
    assert interview.outcome.spoke


def heard_as(*words: tuple[str, float]) -> Recognition:
    """What Whisper gives: the text and each word's probability."""
    return Recognition(
        " ".join(w for w, _ in words), 0.5, "test", words=tuple(HeardWord(w, p) for w, p in words)
    )


def test_a_number_the_engine_doubts_is_asked_again_and_never_kept() -> None:
    interview = Interview((PAIN, AGE))
    interview.hear(heard_as(("To", 0.2), ("10?", 0.003)))  # said: "two out of ten"
    assert current(interview).attempt == 2 and "pain" not in interview.outcome.answers
    interview.hear(heard_as(("To", 0.2), ("10?", 0.003)))
    assert "pain" not in interview.outcome.answers and current(interview).question is AGE
    interview.hear(heard_as(("I've", 0.5), ("been", 0.4), ("5", 0.033), ("years", 0.9), ("old", 0.9)))
    interview.hear(heard_as(("I", 0.9), ("am", 0.9), ("85", 0.6), ("years", 0.9), ("old", 0.9)))
    interview.hear(said("Yes, that's right."))
    assert interview.outcome.answers["age"] == 85


def test_a_sure_score_stands_beside_a_doubted_scale() -> None:
    interview = Interview((PAIN,))
    interview.hear(heard_as(("8", 0.64), ("out", 0.7), ("of", 0.8), ("10", 0.014)))
    assert interview.outcome.answers["pain"] == 8
    interview = Interview((PAIN,))
    interview.hear(heard_as(("4", 0.172), ("out", 0.696), ("of", 0.984), ("10.", 0.976)))  # a clean sim voice
    assert interview.outcome.answers["pain"] == 4
    interview = Interview((AGE,))
    interview.hear(heard_as(("sixty", 0.9), ("seven", 0.05)))  # a number half heard is not 60 either
    assert "age" not in interview.outcome.answers


def test_without_word_probabilities_the_text_alone_decides() -> None:
    interview = Interview((PAIN,))
    interview.hear(said("It's a 10"))
    assert interview.outcome.answers["pain"] == 10


def _asked_age(reply: str, *confirmations: Recognition) -> Interview:
    interview = Interview((AGE, WALK))
    interview.hear(said(reply))
    for heard in confirmations:
        interview.hear(heard)
    return interview


def test_an_age_is_kept_only_once_confirmed_unless_as_old_as_a_missing_one_reads() -> None:
    interview = _asked_age("I am 92 years old.")  # a missing age reads as 90: nothing milder to fear
    assert interview.outcome.answers["age"] == 92 and current(interview).question is WALK
    interview = _asked_age("I may be 8 years old.")
    check = current(interview)
    assert (check.question.confirms, check.wording) == ("age", "You said 8 years old. Is that right?")
    assert "age" not in interview.outcome.answers  # held back until the yes
    interview.hear(said("Yes, that is right."))
    assert interview.outcome.answers["age"] == 8 and current(interview).question is WALK


@pytest.mark.parametrize(
    "confirmations",
    [(said("No. I am 88 years old."),), (SILENCE, SILENCE), (said("over there"), said("again"))],
)
def test_an_age_not_confirmed_is_unknown(confirmations: tuple[Recognition, ...]) -> None:
    interview = _asked_age("I'm 5.", *confirmations)
    assert "age" not in interview.outcome.answers and "age_confirm" not in interview.outcome.answers
    assert current(interview).question is WALK


def test_an_interview_cut_short_before_the_confirmation_keeps_no_age() -> None:
    interview = _asked_age("I am 3.")
    interview.cut_short()
    assert "age" not in interview.outcome.answers and interview.prompt(0.0) is None


@pytest.mark.parametrize("reply", ["That's correct.", "Exactly.", "Correct.", "That's right.", "Right."])
def test_an_age_is_confirmed_in_other_words(reply: str) -> None:
    interview = _asked_age("I'm 45.", said(reply))
    assert interview.outcome.answers["age"] == 45 and current(interview).question is WALK


def test_a_yes_naming_another_age_keeps_none() -> None:
    # "You said 15 years old. Is that right?" "Yes, fifty": a yes to the age they believe was heard.
    interview = _asked_age("I'm fifteen.", said("Yes, fifty."))
    assert current(interview).question.confirms == "age"  # asked again
    interview.hear(said("Yes, fifty!"))
    assert "age" not in interview.outcome.answers and current(interview).question is WALK
    assert _asked_age("I'm fifteen.", said("Yes, 15.")).outcome.answers["age"] == 15
