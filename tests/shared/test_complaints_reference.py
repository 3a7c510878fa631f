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

from artemis_shared.complaints import (
    _best_at_boundaries,
    _best_at_word_starts,
    _buckets,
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
    """The general scan (kept for tables whose patterns may begin anywhere) agrees with the fast one."""
    by_char, other, words_only = _buckets()
    assert words_only
    norms = [n for name in ("ktas", "rfv", "joins") for t in corpus[name] if (n := normalise(t))]
    assert [
        n for n in norms if _best_at_word_starts(n, by_char) != _best_at_boundaries(n, by_char, other)
    ] == []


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
