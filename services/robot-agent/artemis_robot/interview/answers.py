"""Turn recognised speech into answers: numbers, yes/no, and the chief complaint's category.

Whisper writes numbers as digits ("I'm 67") or words ("about seven"), and yes/no in many forms
("yeah", "I can't"). Each parser returns None when the text does not answer the question, which
the dialogue treats as "ask again", never as a guessed value.
"""

import re
from collections.abc import Sequence
from dataclasses import dataclass

from artemis_robot.speech.recognition import HeardWord
from artemis_shared import complaints

# Not "oh": in a pain score it is a cry ("oh, it hurts so much" was heard as pain 0 for "nine out of ten").
_UNITS = {
    "zero": 0, "nil": 0, "none": 0, "one": 1, "two": 2, "three": 3, "four": 4, "five": 5,
    "six": 6, "seven": 7, "eight": 8, "nine": 9, "ten": 10, "eleven": 11, "twelve": 12,
    "thirteen": 13, "fourteen": 14, "fifteen": 15, "sixteen": 16, "seventeen": 17, "eighteen": 18,
    "nineteen": 19,
}  # fmt: skip
_TENS = {
    "twenty": 20, "thirty": 30, "forty": 40, "fifty": 50, "sixty": 60, "seventy": 70,
    "eighty": 80, "ninety": 90,
}  # fmt: skip
_WORD = re.compile(r"[a-z]+|\d+(?:\.\d+)?")
_NEGATIVE = re.compile(r"\b(no|nope|nah|not|never|cannot|can ?t|cant|couldn ?t|unable|don ?t)\b")
# A yes must open the answer, and the weak ones ("okay", "right") must be all of it: matched anywhere,
# "My right leg is broken", said to "Can you walk?", was a yes, and START's first step made it Minor.
_FILLER = r"^(?:(?:uh|um|er|erm|well|oh|ah|hmm)\s+)*"
_YES_OPENING = re.compile(
    _FILLER + r"(yes|yeah|yep|yup|correct|of course|i can|i do|i will|that s right|that is right)\b"
)
_YES_ALONE = re.compile(
    _FILLER + r"(sure|okay|ok|alright|all right|right)( (sure|okay|ok|alright|all right|right))*$"
)
# A qualified yes ("yes but slowly", "I can barely stand") is no answer: the robot asks again, and an
# answer never made plain leaves walking unknown, which START never sends to Minor. START's walking
# wounded walk unaided, so help, a crutch or a condition ("with help", "if you hold me") qualifies
# a yes too, as do a doubt ("I think I can") and another feat ("I can stand"). Not bare "help":
# "Yes, please help me" confirms an age.
_HEDGE = re.compile(
    r"\b(but|barely|hardly|only|maybe|perhaps|probably|sort of|kind of|a bit|a little|try|think|guess"
    r"|except|with|if|unless|slowly|stand|crawl|crawling|holds?|holding|lean|leaning|crutch(es)?|cane)\b"
)


# A number Whisper believes less than this is a guess: "To 10?" for "two out of ten" (0.003),
# "I've been 5" for 85 (0.033). Chosen on an exploration set of 96 answers (session 18), as the
# floor that lost no right answer there. Not 0.2: a clean "4 out of 10" came with 0.17-0.18 in two
# simulated voices. Word probabilities say little about short numbers (Whisper splits its belief
# between "4", "Four" and "For"), so this catches only outright guesses.
NUMBER_FLOOR = 0.1


def _words(text: str) -> list[str]:
    return _WORD.findall(text.lower().replace("'", " ").replace("\u2019", " "))


def numbers_in(text: str) -> list[float]:
    """Every number spoken in the text, in order: digits, and words up to 'one hundred and ...'."""
    found: list[float] = []
    pending: int | None = None  # a number being spelled out in words ("sixty" ... "seven")
    for word in [*_words(text), "."]:
        if word[0].isdigit() or word not in (*_UNITS, *_TENS, "hundred", "and"):
            if pending is not None:
                found.append(float(pending))
            pending = None
            if word[0].isdigit():
                found.append(float(word))
        elif word == "hundred":
            pending = 100 if pending is None else pending * 100  # "a hundred and two" is 102, not 2
        elif word != "and":
            pending = _extend(found, pending, _UNITS.get(word, _TENS.get(word, 0)))
    return found


def _extend(found: list[float], pending: int | None, value: int) -> int:
    """Join "sixty" + "seven" and "one hundred" + "five"; any other pair is two numbers."""
    if pending is not None and value < 10 and (pending % 100 == 0 or (pending >= 20 and pending % 10 == 0)):
        return pending + value
    if pending is not None and value >= 10 and pending % 100 == 0:
        return pending + value  # "one hundred twenty", "a hundred and fifteen"
    if pending is not None:
        found.append(float(pending))
    return value


def one_whole_number(text: str | None, low: float, high: float) -> int | None:
    """The one whole number in [low, high] the text gives; None when it gives none or several.

    Several different numbers ("six six seven") or a fraction ("6.7") is how the recogniser
    garbles "sixty-seven": the dialogue asks again rather than guess a 6-year-old.
    """
    if text is None:
        return None
    candidates = {n for n in numbers_in(text) if low <= n <= high}
    if len(candidates) != 1:
        return None
    (value,) = candidates
    return int(value) if value == int(value) else None


_SCORE_SLASH_TEN = re.compile(r"\b(\d{1,2})\s*[./]\s*10\b")
_OUT_OF_TEN = re.compile(r"\b(out of|of|over) (10|ten)\b")
# The question's own scale said back ("on a scale of 0 to 10, an 8") is no score: three numbers
# would leave the answer unread and the score, asked again, perhaps unknown.
_THE_SCALE = re.compile(r"\b(0|zero) ?(to|-) ?(10|ten)\b")


_NO_PAIN = re.compile(r"\bno pain\b|\b(doesn|does not|don|do not|isn|is not) ?t? hurt|\bnot hurt")


def pain_score(text: str | None) -> int | None:
    """Pain on the 0-10 numeric rating scale; "eight out of ten" is 8; "no pain" with no number is 0.

    A number wins over the words: "not hurting too bad, maybe a four" is 4, not 0.
    """
    if text is None:
        return None
    said = _THE_SCALE.sub(" ", text.lower())
    said = _SCORE_SLASH_TEN.sub(r"\1", said)  # Whisper writes "eight out of ten" as 8/10 or 8.10
    said = _OUT_OF_TEN.sub(" ", said)
    score = one_whole_number(said, 0, 10)
    if score is None and not numbers_in(said) and _NO_PAIN.search(" ".join(_words(said))):
        return 0
    return score


def age_years(text: str | None) -> int | None:
    return one_whole_number(text, 0, 125)


def yes_no(text: str | None) -> bool | None:
    """True for a plain yes, False for no (negation wins: "yes, but I can't" is no), None otherwise."""
    if text is None:
        return None
    spoken = " ".join(_words(text))
    if _NEGATIVE.search(spoken):
        return False
    if _HEDGE.search(spoken):
        return None
    return True if _YES_OPENING.search(spoken) or _YES_ALONE.search(spoken) else None


@dataclass(frozen=True)
class Complaint:
    text: str
    category: str  # a complaints category; never UNKNOWN here (that means "no answer")


def complaint(text: str | None) -> Complaint | None:
    """The chief complaint named in the text, through the shared mapper; None when none is named."""
    category = complaints.primary(text)
    if text is None or category == complaints.UNKNOWN:
        return None
    return Complaint(text=text.strip(), category=category)


def _is_number(word: str) -> bool:
    return any(w[0].isdigit() or w in _UNITS or w in _TENS or w == "hundred" for w in _words(word))


def without_unsure_numbers(words: Sequence[HeardWord], floor: float = NUMBER_FLOOR) -> str:
    """The words again, with every number the engine believed less than ``floor`` blanked out:
    an answer that reads the same without them did not rest on a guess."""
    return " ".join("…" if _is_number(w.text) and w.probability < floor else w.text for w in words)
