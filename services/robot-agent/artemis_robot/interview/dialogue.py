"""The interview as a state machine: what to say next, given what was heard so far.

Pure logic, no audio: the runner speaks each ``Prompt``, listens, and feeds the ``Recognition``
back with ``hear`` (and, for a command, what the camera saw with ``observe_command``).

Rules:
- a question is asked again when nothing was heard or the answer did not fit (a number the engine
  doubts does not fit), up to its attempts;
  then the interview moves on with no value (never a guessed one);
- a complaint the mapper cannot place ("other") is asked once more, and kept if it stays unplaced
  or the asking again brings no answer;
- an answer that needs confirming (an age: ``script.confirmation_for``) is held back and
  asked back as a yes/no question; it is kept only on "yes" (no, unclear, silence or an interview
  ending first leave it unknown; a yes naming another number is unclear);
- a victim silent through every greeting is given the raise-arm command once (a person who cannot
  speak may still obey), and the interview ends there;
- past the time budget nothing more is asked.
"""

from collections.abc import Callable
from dataclasses import dataclass, field, replace

from artemis_robot.interview import answers
from artemis_robot.interview.script import RAISE_ARM, SCRIPT, AnswerKind, Question, confirmation_for
from artemis_robot.speech.recognition import Recognition
from artemis_shared import complaints

Answer = str | float | bool | answers.Complaint


@dataclass(frozen=True)
class Prompt:
    question: Question
    attempt: int  # 1 for the first asking
    wording: str  # exactly what the robot says


@dataclass(frozen=True)
class Exchange:
    prompt: Prompt
    heard: Recognition


@dataclass
class InterviewOutcome:
    answers: dict[str, Answer] = field(default_factory=dict)  # question_id -> parsed answer
    exchanges: list[Exchange] = field(default_factory=list)
    command_obeyed: bool | None = None  # None: no command given or the camera could not tell
    timed_out: bool = False
    cut_short: bool = False  # the robot was told to stop before the last question

    @property
    def spoke(self) -> bool:
        return any(e.heard.spoke for e in self.exchanges)

    def text_of(self, question_id: str) -> str | None:
        heard = [e.heard.text for e in self.exchanges if e.prompt.question.question_id == question_id]
        return next((t for t in reversed(heard) if t), None)


def parse(kind: AnswerKind, text: str | None) -> Answer | None:
    """The answer a text gives to a question of this kind, or None if it gives none."""
    parsers: dict[AnswerKind, Callable[[str | None], Answer | None]] = {
        AnswerKind.ACKNOWLEDGE: lambda t: t.strip() if t and t.strip() else None,
        AnswerKind.COMPLAINT: answers.complaint,
        AnswerKind.PAIN: answers.pain_score,
        AnswerKind.AGE: answers.age_years,
        AnswerKind.YES_NO: answers.yes_no,
        AnswerKind.COMMAND: lambda _t: None,  # the camera answers a command, not the words
    }
    return parsers[kind](text)


def answer_to(kind: AnswerKind, heard: Recognition) -> Answer | None:
    """The answer heard, or None; a pain score or an age that rests on a number the engine itself
    doubts is no answer (asked again), since a wrong one reaches triage looking as sure as a right one."""
    answer = parse(kind, heard.text)
    if answer is None or kind not in (AnswerKind.PAIN, AnswerKind.AGE) or not heard.words:
        return answer
    return answer if parse(kind, answers.without_unsure_numbers(heard.words)) == answer else None


def _names_another_number(text: str | None, held: Answer) -> bool:
    return any(n != held for n in answers.numbers_in(text or ""))


class Interview:
    def __init__(self, script: tuple[Question, ...] = SCRIPT, max_duration_s: float = 150.0) -> None:
        self._script = list(script)
        self._index = 0
        self._attempt = 1
        self._last: Recognition | None = None
        self._max_duration_s = max_duration_s
        self._held: dict[str, Answer] = {}  # question_id -> an answer waiting for its confirmation
        self._unsettled: Answer | None = None  # this question's answer asked again ("other")
        self.outcome = InterviewOutcome()

    @property
    def current(self) -> Question | None:
        return self._script[self._index] if self._index < len(self._script) else None

    def prompt(self, elapsed_s: float) -> Prompt | None:
        """What to say now, or None when the interview is over."""
        question = self.current
        if question is None:
            return None
        if elapsed_s >= self._max_duration_s:
            self.outcome.timed_out = True
            return None
        return Prompt(question, self._attempt, self._wording(question))

    def cut_short(self) -> None:
        """End the interview now, keeping what was heard (the robot is being stopped)."""
        if self.current is not None:
            self.outcome.cut_short = True
            self._index = len(self._script)

    def _wording(self, question: Question) -> str:
        if self._attempt == 1 or self._last is None:
            return question.text
        preface = question.reask_unclear if self._last.spoke else question.reask_silent
        return f"{preface} {question.text}"

    def hear(self, heard: Recognition) -> None:
        """Record what was heard after the current prompt."""
        question = self._require_current()
        self.outcome.exchanges.append(
            Exchange(Prompt(question, self._attempt, self._wording(question)), heard)
        )
        self._last = heard
        if question.kind is AnswerKind.COMMAND:
            return  # decided by observe_command
        answer = self._answer(question, heard)
        if answer is None and self._last_attempt(question):
            answer = self._unsettled  # the complaint asked again only to be placed, lost to silence
        if answer is not None and (self._settled(answer) or self._last_attempt(question)):
            self._keep(question, answer)
            self._advance()
        elif self._last_attempt(question):
            self._give_up(question)
        else:
            self._unsettled = self._unsettled if answer is None else answer
            self._attempt += 1

    def _answer(self, question: Question, heard: Recognition) -> Answer | None:
        answer = answer_to(question.kind, heard)
        held = self._held.get(question.confirms) if question.confirms is not None else None
        if answer is True and held is not None and _names_another_number(heard.text, held):
            # "Yes, fifty" to "You said 15 years old": a yes to what they believe was heard, not
            # to the age held, which it kept. Asked again, then the age is left unknown.
            return None
        return answer

    def observe_command(self, obeyed: bool | None) -> None:
        """What the camera saw after a command: True obeyed, False not, None could not tell."""
        question = self._require_current()
        if question.kind is not AnswerKind.COMMAND:
            raise ValueError(f"observe_command: {question.question_id} is not a command")
        self.outcome.command_obeyed = obeyed
        if obeyed is False and not self._last_attempt(question):
            self._attempt += 1
        else:
            self._advance()

    def _keep(self, question: Question, answer: Answer) -> None:
        if question.confirms is not None:  # the yes/no itself is in the exchanges, not an answer
            held = self._held.pop(question.confirms, None)
            if answer is True and held is not None:
                self.outcome.answers[question.confirms] = held
            return
        follow_up = confirmation_for(question, answer)
        if follow_up is None:
            self.outcome.answers[question.question_id] = answer
            return
        self._held[question.question_id] = answer
        self._script.insert(self._index + 1, follow_up)

    def _settled(self, answer: Answer) -> bool:
        return not (isinstance(answer, answers.Complaint) and answer.category == complaints.OTHER)

    def _last_attempt(self, question: Question) -> bool:
        return self._attempt >= question.attempts

    def _give_up(self, question: Question) -> None:
        if question.kind is AnswerKind.ACKNOWLEDGE and not self.outcome.spoke:
            # Silent throughout: one command, to tell "cannot speak" from "does not respond".
            self._script = [replace(RAISE_ARM, attempts=1)]
            self._index, self._attempt, self._last = 0, 1, None
            return
        self._advance()

    def _advance(self) -> None:
        self._index += 1
        self._attempt = 1
        self._last = None
        self._unsettled = None

    def _require_current(self) -> Question:
        question = self.current
        if question is None:
            raise ValueError("the interview is already over")
        return question
