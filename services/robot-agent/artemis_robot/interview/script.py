"""The questions the robot asks, in order (the paper's interview, plus START's two commands)."""

from dataclasses import dataclass
from enum import StrEnum

from artemis_shared.triage import UNKNOWN_AGE_READ_AS_YEARS


class AnswerKind(StrEnum):
    ACKNOWLEDGE = "acknowledge"  # any speech counts: the victim heard us
    COMPLAINT = "complaint"  # free text mapped to a complaint category
    PAIN = "pain"  # 0-10
    AGE = "age"  # years
    YES_NO = "yes_no"
    COMMAND = "command"  # judged by watching the body (pose landmarks), not by the words


@dataclass(frozen=True)
class Question:
    question_id: str
    text: str
    kind: AnswerKind
    listen_s: float = 5.0  # how long the robot listens (or watches) after speaking
    attempts: int = 2  # how often it is asked at most
    reask_silent: str = "I did not hear you."  # said before the question when nothing was heard
    reask_unclear: str = "Sorry, I did not understand."  # ... when the answer did not fit
    # Give the recogniser the question as context. It helps free text (complaint categories right
    # 0.54 -> 0.61 on the speech bench) but made Whisper write more wrong numbers (pain and age
    # values wrong 8-9 -> 15 of 88), so only the complaint question has it.
    context_for_engine: bool = False
    # A yes/no follow-up: the answer to the question with this id is kept only if this hears "yes".
    confirms: str | None = None

    def __post_init__(self) -> None:
        if self.attempts < 1:
            raise ValueError(f"attempts must be at least 1 for {self.question_id}")
        if not 0.5 <= self.listen_s <= 60:
            raise ValueError(f"listen_s must be 0.5-60 s for {self.question_id}, got {self.listen_s}")


HEAR_ME = Question(
    "hear_me", "I am a rescue robot. Help is coming. Can you hear me?", AnswerKind.ACKNOWLEDGE,
    listen_s=5.0, attempts=3, reask_silent="Hello? Please answer if you can.",
)  # fmt: skip
COMPLAINT = Question(
    "complaint", "What happened? Where does it hurt?", AnswerKind.COMPLAINT, listen_s=7.0,
    context_for_engine=True,
)  # fmt: skip
PAIN = Question("pain", "How bad is the pain, from 0 to 10?", AnswerKind.PAIN)
AGE = Question("age", "How old are you?", AnswerKind.AGE)
RAISE_ARM = Question(
    "raise_arm", "Can you raise your arm? Please raise your arm now.", AnswerKind.COMMAND,
    listen_s=4.0, reask_silent="Please try again.", reask_unclear="Please try again.",
)  # fmt: skip
WALK = Question("walk", "Can you walk?", AnswerKind.YES_NO)


def confirmation_for(question: Question, answer: object) -> Question | None:
    """The follow-up that must hear "yes" before this answer is kept, or None if it needs none.

    An age is confirmed unless it is as old as the age triage reads a missing one as: a misheard age
    can only be milder than none below it. Triage's urgency rises with age (the same broken leg was
    level 4 at 30 and 2 at 88), and under 8 ESI's danger-zone limits are higher still, while a
    missing age takes the adult limits and the older reading. On the speech bench, 95 was heard as
    25 and 88 as 8. A child who can answer can say yes."""
    if question.kind is not AnswerKind.AGE or not isinstance(answer, int | float) or isinstance(answer, bool):
        return None
    if answer >= UNKNOWN_AGE_READ_AS_YEARS:
        return None
    return Question(
        f"{question.question_id}_confirm",
        f"You said {answer:g} years old. Is that right?",
        AnswerKind.YES_NO,
        confirms=question.question_id,
    )


SCRIPT: tuple[Question, ...] = (HEAR_ME, COMPLAINT, PAIN, AGE, RAISE_ARM, WALK)
CLOSING = "Thank you. Help is on the way. Please stay where you are."
CLOSING_SILENT = "Help is on the way."
