"""The complaint mapper as it was before its one-pass scan: kept verbatim as the reference the
fast ``artemis_shared.complaints.primary`` must equal. It reads the same ``CATEGORIES`` tables, so
it pins the matching and normalising code, not the rules (the rules may still change, and both
follow them)."""

import re
from functools import cache

from artemis_shared.complaints import (
    _ABBREVIATIONS,
    _NO_COMPLAINT_RE,
    _WORD_RE,
    CATEGORIES,
    FALLBACKS,
    OTHER,
    UNKNOWN,
)


def normalise(text: str) -> str:
    words = _WORD_RE.sub(" ", text.lower().replace("'", "")).strip()
    padded = f" {words} "
    for short, long in _ABBREVIATIONS.items():
        padded = padded.replace(f" {short} ", f" {long} ")
    return re.sub(r"\s+", " ", padded).strip()


@cache
def _compiled() -> tuple[tuple[str, re.Pattern[str]], ...]:
    return tuple((c.name, re.compile(r"\b(?:" + "|".join(c.patterns) + r")\b")) for c in CATEGORIES)


def categories(text: str | None) -> list[str]:
    if text is None:
        return [UNKNOWN]
    norm = normalise(text)
    if not norm or _NO_COMPLAINT_RE.match(norm):
        return [UNKNOWN]
    found = [name for name, pattern in _compiled() if pattern.search(norm)]
    specific = [name for name in found if name not in FALLBACKS]
    return specific or found or [OTHER]


def primary(text: str | None) -> str:
    return categories(text)[0]
