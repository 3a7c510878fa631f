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
# Any "n't" ("won't", "isn't") and a plain "wrong" too: "Yes, that's wrong", said to an age read back,
# opened like a yes and kept the age. A no to "Can you walk?" is as safe as no answer (START sends
# neither to Minor), so a wider no costs nothing there.
_NEGATIVE = re.compile(
    r"\b(no|nope|nah|not|never|cannot|can ?t|cant|couldn ?t|unable|don ?t|dont|wont|isnt|didnt|doesnt"
    r"|\w+n t|wrong|incorrect)\b"
)
# A reassurance is no refusal: "Yes, no problem" to "Can you walk?" was a no for its "no". It is set
# aside before the no is looked for, so the rest must still be a yes ("No. Problem is my leg" is none).
_REASSURANCE = re.compile(
    r"\b((it|that) (s|is) )?(no|not a) (problems?|worries|worry|trouble|bother|big deal)( at all)?\b"
)
# Not knowing is no "no": "I don't know" was a confident no for its "don't".
_UNSURE = re.compile(r"\b(don ?t|dont|do not) know\b|\bnot (sure|certain)\b|\bno idea\b")
# A yes must open the answer, and the weak ones ("okay", "right") must be all of it: matched anywhere,
# "My right leg is broken", said to "Can you walk?", was a yes, and START's first step made it Minor.
_FILLER = r"^(?:(?:uh|um|er|erm|well|oh|ah|hmm)\s+)*"
_YES_OPENING = re.compile(
    _FILLER + r"(yes|yeah|yep|yup|correct|of course|i can|i do|i will|that s right|that is right"
    r"|that s correct|that is correct|that s true|that is true|exactly|absolutely|definitely|certainly)\b"
)
_WEAK_YES = r"(sure|okay|ok|alright|all right|right|true)"
_YES_ALONE = re.compile(_FILLER + _WEAK_YES + rf"( {_WEAK_YES})*$")
# "I can hear you", "I will die here", said to "Can you walk?", opened like a yes and sent them to
# Minor: "I can", "I do" and "I will" are a yes only alone, said twice, or as walking.
_OTHER_FEAT = re.compile(
    r"\bi (can|do|will) (?!((still|now|yes|yeah) )*(walk\w*|i|yes|yeah|do (it|that))\b)\w+"
)
# A qualified yes ("yes but slowly", "I can barely stand") is no answer: the robot asks again, and an
# answer never made plain leaves walking unknown, which START never sends to Minor. START's walking
# wounded walk unaided, so help, a crutch or a condition ("with help", "if you hold me") qualifies
# a yes too, as do a doubt ("I think I can") and another feat ("I can stand"). Not bare "help":
# "Yes, please help me" confirms an age.
# An injury beside a yes makes it no answer too: "Yes, my leg is broken" to "Can you walk?" was a yes
# (the "yes" of someone who heard the question, not of someone who walks), and START's Minor.
_HEDGE = re.compile(
    r"\b(but|barely|hardly|only|maybe|perhaps|probably|sort of|kind of|a bit|a little|try|think|guess"
    r"|except|with|if|unless|slowly|stand|crawl|crawling|holds?|holding|lean|leaning|crutch(es)?|cane"
    r"|broken|stuck|trapped|pinned|bleeding|hurts?|hurting|pain|painful|injured)\b"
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
# "No pain in my arm but my leg hurts so much" and "not hurting too bad" were both pain 0: a no-pain
# phrase means 0 only when nothing limits or softens it.
_NO_PAIN_LIMITED = re.compile(
    r"\b(but|except|only|just|though|although|apart|besides|however|when|if|unless|while"
    r"|too|so|very|much|really|bad|badly|lot)\b"
)

_NUMBER = r"(\d+(\.\d+)?|hundred|" + "|".join((*_UNITS, *_TENS)) + ")"
_THINGS = (
    r"minutes?|hours?|days?|weeks?|months?|meters?|metres?|feet|foot|floors?|stor(ey|ie|y)s?|times?"
    r"|people|persons?|kids?|children|legs?|arms?|ribs?|fingers?|toes?|cars?|percent"
)


def _counts_of(things: str) -> re.Pattern[str]:
    """A number that counts something ("two days", "two broken legs"): no score, no age."""
    return re.compile(rf"\b{_NUMBER}( (and )?{_NUMBER})* ((of my|broken|more|other|of) )?({things})\b")


# "It's been hurting for two days" was pain 2, "I fell two meters" an age of 2; years are an age's unit.
_COUNTED_IN_PAIN = _counts_of(_THINGS + "|years?")
_COUNTED_IN_AGE = _counts_of(_THINGS)
# "It's a bad one", "the worst one": a pronoun, and it was pain 1.
_PRONOUN_ONE = re.compile(
    r"\b(this|that|the|which|each|every|any|no|some|left|right|other|another|last|first|same|bad|worst"
    r"|big|little|good|real|new) one\b|\bone of\b"
)


def _scores_only(text: str, counted: re.Pattern[str]) -> str:
    """The words, without the numbers that count or name something else."""
    said = counted.sub(" ", " ".join(_words(text)))
    return _PRONOUN_ONE.sub(" ", said)


def pain_score(text: str | None) -> int | None:
    """Pain on the 0-10 numeric rating scale; "eight out of ten" is 8; "no pain" with no number is 0.

    A number wins over the words: "not hurting too bad, maybe a four" is 4, not 0.
    """
    if text is None:
        return None
    said = _THE_SCALE.sub(" ", text.lower())
    said = _SCORE_SLASH_TEN.sub(r"\1", said)  # Whisper writes "eight out of ten" as 8/10 or 8.10
    said = _scores_only(_OUT_OF_TEN.sub(" ", said), _COUNTED_IN_PAIN)
    score = one_whole_number(said, 0, 10)
    if score is None and not numbers_in(said) and _NO_PAIN.search(said) and not _NO_PAIN_LIMITED.search(said):
        return 0
    return score


_BORN = re.compile(r"\bborn\b")


def age_years(text: str | None) -> int | None:
    """Years of age; a year of birth is none ("born in eighty" was an age of 80)."""
    if text is None or _BORN.search(text.lower()):
        return None
    return one_whole_number(_scores_only(text, _COUNTED_IN_AGE), 0, 125)


def yes_no(text: str | None) -> bool | None:
    """True for a plain yes, False for no (negation wins: "yes, but I can't" is no), None otherwise."""
    if text is None:
        return None
    spoken = " ".join(_words(text))
    rest = " ".join(_REASSURANCE.sub(" ", _UNSURE.sub(" ", spoken)).split())
    if _NEGATIVE.search(rest):
        return False
    if _UNSURE.search(spoken) or _HEDGE.search(rest) or _OTHER_FEAT.search(rest):
        return None
    if not rest:
        return True if _REASSURANCE.search(spoken) else None  # "No problem." alone, a yes like "Okay."
    return True if _YES_OPENING.search(rest) or _YES_ALONE.search(rest) else None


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
