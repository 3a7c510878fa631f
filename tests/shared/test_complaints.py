"""The complaint mapper: free text and NHAMCS RFV codes land in the same categories."""

import csv
import os
import subprocess
import sys
from pathlib import Path

import pytest

from artemis_shared import complaints
from artemis_shared.complaints import CATEGORY_NAMES, OTHER, UNKNOWN, categories, category_for_rfv, primary

DATA = Path(os.environ.get("ARTEMIS_DATA_DIR", Path(__file__).resolve().parents[3] / "shared" / "data"))

# Phrases a robot hears or a nurse types; written for this test, not taken from any data set.
SPOKEN = {
    "my chest hurts": "chest_pain",
    "CHEST PAIN": "chest_pain",
    "i can't breathe": "breathing_difficulty",
    "short of breath": "breathing_difficulty",
    "SOB": "breathing_difficulty",
    "he is not breathing": "cardiac_arrest",
    "she is unresponsive": "unresponsive_altered",
    "I was stabbed in the chest": "violence_assault",
    "I got shot": "violence_assault",
    "my leg is broken": "limb_injury",
    "I think I broke my wrist": "limb_injury",
    "I hit my head": "head_neck_injury",
    "there is a lot of blood": "bleeding",
    "burned my hands": "burn",
    "smoke inhalation": "environmental_exposure",
    "the building collapsed on my legs": "accident_fall",
    "I cannot move my legs": "stroke_neuro_deficit",
    "my stomach hurts": "abdominal_pain",
    "abd pain x2 days": "abdominal_pain",
    "I feel dizzy": "dizziness",
    "he fainted": "syncope",
    "she had a seizure": "seizure",
    "slurred speech": "stroke_neuro_deficit",
    "n/v": "gi_nausea_vomiting",
    "vomiting blood": "gi_bleeding",
    "it hurts everywhere": "general_pain",
    "pregnant and bleeding": "pregnancy",
    "bee sting": "bites_stings",
    "took too many pills": "intoxication_poisoning",
    "I want to kill myself": "suicidal_self_harm",
}


@pytest.mark.parametrize(("text", "expected"), SPOKEN.items())
def test_spoken_and_typed_complaints(text: str, expected: str) -> None:
    assert primary(text) == expected


@pytest.mark.parametrize("text", [None, "", "   ", "??", "???? ??", "none", "no complaint", "I am fine"])
def test_no_complaint_is_unknown(text: str | None) -> None:
    assert categories(text) == [UNKNOWN]


@pytest.mark.parametrize(
    ("typed", "plain"),
    [
        ("he won\u2019t wake up", "he won't wake up"),  # a phone's apostrophe
        ("I can\u2019t breathe", "I can't breathe"),
        ("\uff43\uff48\uff45\uff53\uff54 \uff50\uff41\uff49\uff4e", "chest pain"),  # fullwidth letters
    ],
)
def test_a_complaint_typed_on_a_phone_reads_as_typed_in_ascii(typed: str, plain: str) -> None:
    assert complaints.primary(typed) == complaints.primary(plain) != complaints.OTHER


def test_unrecognised_text_is_other() -> None:
    assert categories("hello can you help me") == [OTHER]


def test_several_complaints_most_urgent_first() -> None:
    assert categories("chest pain and short of breath") == ["breathing_difficulty", "chest_pain"]


def test_fallbacks_give_way_to_a_specific_category() -> None:
    # "pain" alone is general; "ankle injury" is a limb injury, not also an unspecified injury.
    assert categories("pain") == ["general_pain"]
    assert "injury_other" not in categories("ankle injury")
    assert primary("ankle injury") == "limb_injury"


@pytest.mark.parametrize(
    ("code", "expected"),
    [
        (10500.0, "chest_pain"),  # 1050.0 chest pain and related symptoms
        (14150.0, "breathing_difficulty"),
        (58370.0, "cardiac_arrest"),
        (58400.0, "unresponsive_altered"),
        (10552.0, "abdominal_pain"),  # flank pain: a 5-digit override of the 'pain NOS' group
        (58154.0, "violence_assault"),  # gunshot wound
        (52250.0, "wound_laceration"),
        (-9.0, UNKNOWN),
        (0.0, UNKNOWN),
        (float("nan"), UNKNOWN),
        (89970.0, UNKNOWN),  # entry of 'none'
    ],
)
def test_rfv_codes(code: float, expected: str) -> None:
    assert category_for_rfv(code) == expected


def test_every_listed_rfv_group_has_a_category() -> None:
    """Every 3-digit group in the NCHS list (beside the data) maps to a named category, bar a known few."""
    path = DATA / "nhamcs_ed" / "nhamcs_rfv_3digit_groups_2016-2019.csv"
    with path.open(newline="") as handle:
        groups = [int(row["rfv_3digit_code"]) for row in csv.DictReader(handle)]
    unmapped = {g for g in groups if g > 0 and category_for_rfv(g * 10) == OTHER}
    # Varicose veins and a few perinatal/congenital groups: no triage-relevant category fits.
    assert unmapped <= {2540, 2736, 2950, 2960, 2980, 2990, 8990}, sorted(unmapped)


def test_category_names_are_unique_and_cover_rules() -> None:
    names = [c.name for c in complaints.CATEGORIES]
    assert len(names) == len(set(names))
    assert set(CATEGORY_NAMES) == {*names, OTHER, UNKNOWN}


def test_module_is_pure_python() -> None:
    """The robot imports the mapper without numpy: importing it must not pull numpy in."""
    code = (
        "import sys, artemis_shared.complaints as c; c.primary('chest pain'); print('numpy' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
