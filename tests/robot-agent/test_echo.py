"""Taking the question Whisper wrote back out of what it heard (pure)."""

from artemis_robot.speech.echo import without_echo
from artemis_robot.speech.recognition import HeardWord

COMPLAINT_Q = "What happened? Where does it hurt?"
RAISE_ARM_Q = "Can you raise your arm? Please raise your arm now."


def words(text: str) -> tuple[HeardWord, ...]:
    return tuple(HeardWord(w, 0.5) for w in text.split())


def said(kept: tuple[HeardWord, ...]) -> str:
    return " ".join(w.text for w in kept)


def test_each_repeat_of_a_sentence_of_the_question_is_taken_out() -> None:
    heard = words("How old are you? How old are you? how old are you It hurts so much.")
    assert said(without_echo(heard, "How old are you?")) == "It hurts so much."


def test_an_echoed_question_leaves_nothing_that_could_pass_for_a_complaint() -> None:
    assert without_echo(words("Where does it hurt?"), COMPLAINT_Q) == ()
    assert said(without_echo(words("What happened? My leg is broken."), COMPLAINT_Q)) == "My leg is broken."


def test_the_questions_words_in_a_real_answer_stay() -> None:
    assert (
        said(without_echo(words("I am 46 years old, are you?"), "How old are you?"))
        == "I am 46 years old, are you?"
    )
    assert said(without_echo(words("Okay, I raise your arm"), RAISE_ARM_Q)) == "Okay, I raise your arm"
    assert said(without_echo(words("It hurts in my chest"), COMPLAINT_Q)) == "It hurts in my chest"
