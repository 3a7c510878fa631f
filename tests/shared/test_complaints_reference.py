"""The one-pass ``primary`` answers exactly what the per-category search did, text for text.

Training (KTAS features), serving and the robot all map complaints through ``primary``; the shipped
model was trained on its old answers, so not one may change. Compared over every distinct KTAS
``Chief_complain``, every NHAMCS RFV code label in the codebook files, the phrases of
``test_complaints`` and seeded two-complaint joins of those.
"""

import csv
import os
import random
import re
from pathlib import Path

import pytest
from helpers import complaints_reference as reference
from hypothesis import given, settings
from hypothesis import strategies as st

from artemis_shared.complaints import (
    _ABBREVIATIONS,
    _SHORTHAND_FIRST_WORDS,
    CATEGORIES,
    _best_at_boundaries,
    _best_by_words,
    _buckets,
    _first_word,
    _is_word_local,
    _literal_prefixes,
    _pattern_first,
    categories,
    normalise,
    primary,
)

DATA = Path(os.environ.get("ARTEMIS_DATA_DIR", Path(__file__).resolve().parents[3] / "shared" / "data"))
NHAMCS = DATA / "nhamcs_ed"
RFV_LABEL_SETS = {"RFVF", "RFV3DF"}  # 5-digit codes and 3-digit groups in the value-label files

PHRASES = [
    "my chest hurts",
    "i can't breathe",
    "SOB",
    "I was stabbed in the chest",
    "the building collapsed on my legs",
    "abd pain x2 days",
    "n/v",
    "pregnant and bleeding",
    "I want to kill myself",
    "hello can you help me",
    "chest pain and short of breath",
    "ankle injury",
    "pain",
    "no complaint",
    "I am fine",
    "??",
    "   ",
    "",
    "a w w b",  # shorthand next to shorthand: the sequential replacements consume shared spaces
    "f c s",
    "chest congestion in chest",
    "kidney dialysis",
    "Rt. arm Fx, LOC (+), HTN/DM",
]


def _ktas_complaints() -> set[str]:
    with (DATA / "ktas" / "data_utf8.csv").open(newline="", encoding="utf-8") as handle:
        raw = {row["Chief_complain"] for row in csv.DictReader(handle, delimiter=";")}
    return raw | {text.strip() for text in raw}  # the loader strips; the robot may not


def _rfv_labels() -> set[str]:
    labels: set[str] = set()
    for name in ("nhamcs_rfv_codes_2016-2019.csv", "nhamcs_rfv_3digit_groups_2016-2019.csv"):
        with (NHAMCS / name).open(newline="") as handle:
            labels |= {row["label"] for row in csv.DictReader(handle)}
    for path in sorted(NHAMCS.glob("nhamcs_ed*_value_labels.csv")):
        with path.open(newline="") as handle:
            rows = csv.DictReader(handle)
            labels |= {row["label"] for row in rows if row["value_label_set"] in RFV_LABEL_SETS}
    return labels


def _joins(texts: list[str], count: int = 3000) -> list[str]:
    """Two complaints in one answer, as a victim gives them: priorities across categories meet."""
    rng = random.Random(4)
    return [f"{rng.choice(texts)} and {rng.choice(texts)}" for _ in range(count)]


def _differences(texts: list[str]) -> list[tuple[str, str, str]]:
    return [(t, primary(t), reference.primary(t)) for t in texts if primary(t) != reference.primary(t)]


@pytest.fixture(scope="module")
def corpus() -> dict[str, list[str]]:
    ktas, rfv = sorted(_ktas_complaints()), sorted(_rfv_labels())
    return {"ktas": ktas, "rfv": rfv, "phrases": PHRASES, "joins": _joins(ktas + rfv + PHRASES)}


@pytest.mark.parametrize("name", ["ktas", "rfv", "phrases", "joins"])
def test_primary_equals_the_reference(corpus: dict[str, list[str]], name: str) -> None:
    assert _differences(corpus[name]) == []


@pytest.mark.parametrize("name", ["ktas", "rfv", "phrases", "joins"])
def test_normalise_equals_the_reference(corpus: dict[str, list[str]], name: str) -> None:
    assert [t for t in corpus[name] if normalise(t) != reference.normalise(t)] == []


def test_primary_is_the_first_of_categories(corpus: dict[str, list[str]]) -> None:
    texts = [*corpus["ktas"], *corpus["rfv"], *PHRASES]
    assert [t for t in texts if primary(t) != categories(t)[0]] == []


def test_normalised_text_is_words_apart_by_single_spaces(corpus: dict[str, list[str]]) -> None:
    """What the word-start scan relies on: a boundary before a letter or digit starts a word."""
    texts = [normalise(t) for name in ("ktas", "rfv", "phrases") for t in corpus[name]]
    odd = [t for t in texts if t and not re.fullmatch(r"[a-z0-9]+( [a-z0-9]+)*", t)]
    assert odd == []


def test_word_starts_equal_every_boundary(corpus: dict[str, list[str]]) -> None:
    """The general scan (kept for tables whose patterns may begin anywhere) agrees with the word memo."""
    by_char, other, words_only = _buckets()
    assert words_only
    norms = [n for name in ("ktas", "rfv", "joins") for t in corpus[name] if (n := normalise(t))]
    assert [n for n in norms if _best_by_words(n) != _best_at_boundaries(n, by_char, other)] == []


# Words the rules are made of (and pieces of them), so generated texts hit multi-word patterns,
# optional spaces ("sore ?throat") and look-arounds far more often than real complaints do.
_RULE_WORDS = sorted(
    {w for c in CATEGORIES for p in c.patterns for w in re.findall(r"[a-z0-9]+", p)}
    | {"sorethroat", "postop", "chestpain", "x", "s", "my", "the", "and", "not", "in", "of"}
)


@settings(max_examples=3000, deadline=None, derandomize=True)
@given(
    st.lists(st.sampled_from(_RULE_WORDS), min_size=1, max_size=6), st.sampled_from([" ", ", ", "-", " and "])
)
def test_primary_equals_the_reference_on_texts_made_of_rule_words(words: list[str], joint: str) -> None:
    text = joint.join(words)
    assert primary(text) == reference.primary(text)


@pytest.mark.parametrize(
    ("pattern", "first"),
    [
        ("short(ness)? (of|on) breath", "short(ness)?"),
        (r"difficult\w* (in )?breath\w*", r"difficult\w*"),
        ("sore ?throat", None),  # the space is optional: "sorethroat" is one word
        ("sore +throat", None),
        ("a b|c", None),  # the other alternative begins with another word
        ("a|b c", None),
        ("(cant|can not) wake", None),  # the first part may itself hold a space
        (r"a\ b", None),  # an escaped space is no top-level space
        ("a[ ]b", None),
        (r"(?<!congestion in )chest(?! cold)", None),
        (r"a\s+b", None),
    ],
)
def test_first_word_is_only_claimed_when_it_must_be_the_whole_first_word(
    pattern: str, first: str | None
) -> None:
    assert _first_word(pattern) == first


@pytest.mark.parametrize(
    ("pattern", "local"),
    [
        ("fits?", True),
        (r"drown\w*", True),
        ("a b", False),
        ("a.b", False),
        ("ab$", False),
        ("(?!x)ab", False),
    ],
)
def test_word_local_patterns_cannot_match_across_words(pattern: str, local: bool) -> None:
    assert _is_word_local(pattern) is local


def test_the_corpus_is_the_real_one(corpus: dict[str, list[str]]) -> None:
    """Guards the comparison itself: an empty or truncated corpus would pass it vacuously."""
    assert len({t.strip() for t in corpus["ktas"]}) >= 400
    assert len(corpus["rfv"]) >= 800


@pytest.mark.parametrize(
    ("pattern", "bound"),
    [
        ("a?b", {"a", "b"}),
        ("[a-c]d", {"a", "b", "c"}),
        (r"(?<!\w\s)infection", {"i"}),
        ("(a|b)*", None),  # can match empty: tried everywhere
        (r"\w+x", None),
        ("(?i)chest", None),  # another case would match
        ("(?i:c)hest", None),
    ],
)
def test_first_character_bound_never_excludes_a_match(pattern: str, bound: set[str] | None) -> None:
    assert _pattern_first(pattern) == (None if bound is None else frozenset(bound))


def test_no_expansion_writes_a_word_that_begins_a_shorthand() -> None:
    """What lets ``normalise`` skip the replacements whose first word the text does not hold."""
    written = {word for long in _ABBREVIATIONS.values() for word in long.split(" ")}
    assert written.isdisjoint(_SHORTHAND_FIRST_WORDS)


_SHORTHAND_WORDS = sorted(
    {w for short in _ABBREVIATIONS for w in short.split(" ")} | {"pain", "x", "and", "b"}
)


@settings(max_examples=3000, deadline=None, derandomize=True)
@given(
    st.lists(st.sampled_from(_SHORTHAND_WORDS), min_size=1, max_size=7),
    st.sampled_from([" ", "/", ", ", "  "]),
)
def test_normalise_equals_the_reference_on_shorthand(words: list[str], joint: str) -> None:
    text = joint.join(words)
    assert normalise(text) == reference.normalise(text)


@pytest.mark.parametrize(
    ("pattern", "prefixes"),
    [
        (r"post ?op\w*", ("post",)),
        ("(cant|cannot|can not|unable to) wake", ("cant", "cannot", "can", "unable")),
        ("(?<!congestion in )chest(?! cold)", ("chest",)),
        ("black(ed)? ?out", ("black",)),
        ("a|bc", ("a", "bc")),
        ("(blood )?sugar", None),  # may begin with "sugar": no prefix every match shares
        ("[ab]c", None),
        ("(?i)chest", None),
    ],
)
def test_literal_prefixes_are_what_every_match_begins_with(
    pattern: str, prefixes: tuple[str, ...] | None
) -> None:
    assert _literal_prefixes(pattern) == prefixes
