"""Whisper, given the question as its prompt, sometimes writes the question back ("How old are you?
How old are you?" over babble). An echoed "Where does it hurt?" would pass for a complaint, so every
run of words that repeats a sentence of the question is taken out of what was heard."""

import re
from collections.abc import Sequence

from artemis_robot.speech.recognition import HeardWord

_SENTENCE_END = re.compile(r"(?<=[.?!])\s+")


def _plain(word: str) -> str:
    return re.sub(r"[^a-z0-9]", "", word.lower())


def _sentences(question: str) -> list[list[str]]:
    sentences = [[_plain(w) for w in s.split()] for s in _SENTENCE_END.split(question.strip())]
    return [[w for w in s if w] for s in sentences if any(s)]


def without_echo(words: Sequence[HeardWord], question: str) -> tuple[HeardWord, ...]:
    """``words`` less every run that says a whole sentence of ``question`` again."""
    plain = [_plain(w.text) for w in words]
    echoed = [False] * len(words)
    for sentence in _sentences(question):
        for start in range(len(words) - len(sentence) + 1):
            if plain[start : start + len(sentence)] == sentence:
                echoed[start : start + len(sentence)] = [True] * len(sentence)
    return tuple(w for w, echo in zip(words, echoed, strict=True) if not echo)
