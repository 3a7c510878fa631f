"""Scene victims bound to real patient records (NHAMCS 2020 / KTAS) through the triage loaders."""

import math
import tempfile
from pathlib import Path

import pytest

from artemis_sim.records import (
    REPO_ROOT,
    RecordsUnavailableError,
    bind_records,
    check_output_path,
    record_from_row,
    spoken_reason,
    whole_words,
)
from artemis_sim.scene import Scene, generate_scene

KTAS_ROW = {
    "label": 2,
    "age_years": 71.0,
    "heart_rate_bpm": 84.0,
    "resp_rate_per_min": 18.0,
    "spo2_pct": math.nan,
    "systolic_bp_mmhg": 160.0,
    "diastolic_bp_mmhg": 100.0,
    "temperature_c": 36.6,
    "mental_status": "unresponsive",
    "chief_complaint": "chest pain",
    "arrived_by_ambulance": 1.0,
}


def test_a_ktas_row_becomes_a_record_with_missing_values_as_none() -> None:
    record = record_from_row("ktas", 17, KTAS_ROW)
    assert record.source == "ktas:row 17" and record.acuity == 2 and record.spo2_pct is None
    assert record.complaint == "chest pain" and record.mental_status == "unresponsive"
    assert record.arrived_by_ambulance is True
    assert record.complaint_category is None  # KTAS codes no category: the text is the truth
    row = {
        **KTAS_ROW,
        "mental_status": None,
        "complaint_category": "chest_pain",
        "reason_for_visit": "chest pain",
    }
    nhamcs = record_from_row("nhamcs2020", 5, row)
    assert nhamcs.source == "nhamcs:2020:row 5" and nhamcs.mental_status is None
    assert nhamcs.complaint == "chest pain" and nhamcs.complaint_category == "chest_pain"
    unlisted = record_from_row("nhamcs2020", 6, {**row, "reason_for_visit": math.nan})
    assert unlisted.complaint == "chest_pain"  # a code the list lacks: said as its category


def test_a_code_list_label_is_said_as_a_person_would_without_its_cut_or_shorthand() -> None:
    whole = whole_words(["Headache, pain in head", "Knee pain, ache, soreness, discomfort"])
    assert (
        spoken_reason("Injury, other and unspecified of head...", whole)
        == "injury other and unspecified of head"
    )
    assert (
        spoken_reason("Foot and toe pain, ache, soreness, di...", whole) == "foot and toe pain ache soreness"
    )
    assert (
        spoken_reason("Oth symptoms/problems relat to psycho...", whole) == "other symptoms problems related"
    )
    assert spoken_reason("Abdominal pain, cramps, spasms, NOS", whole) == "abdominal pain cramps spasms"
    assert spoken_reason(None, whole) is None and spoken_reason("NOS", whole) is None


def test_bound_scenes_go_to_var_or_a_temporary_folder_only() -> None:
    check_output_path(REPO_ROOT / "var" / "scenes" / "a.json")
    check_output_path(Path(tempfile.gettempdir()) / "a.json")
    with pytest.raises(ValueError, match="never the tree"):
        check_output_path(REPO_ROOT / "sim" / "scenes" / "a.json")


def _bound_or_skip(source: str) -> Scene:
    try:
        return bind_records(generate_scene(7, 30, rubble=5), source)  # type: ignore[arg-type]
    except RecordsUnavailableError as exc:
        pytest.skip(f"records not readable here: {exc}")


def test_ktas_records_decide_who_answers_and_who_walks() -> None:
    scene = _bound_or_skip("ktas")
    assert all(v.record is not None and v.record.source.startswith("ktas:row ") for v in scene.victims)
    assert len({v.record.source for v in scene.victims if v.record}) == 30  # distinct patients
    for v in scene.victims:
        assert v.record is not None
        assert v.responsive == (v.record.mental_status in ("alert", "verbal"))
        assert not v.walks or (v.posture == "standing" and v.record.acuity >= 3)
        assert v.responsive or v.posture == "lying"
    again = _bound_or_skip("ktas")
    assert [v.record for v in again.victims] == [v.record for v in scene.victims]  # seeded


def test_nhamcs_2020_records_carry_the_test_year() -> None:
    scene = _bound_or_skip("nhamcs2020")
    assert all(v.record is not None and v.record.source.startswith("nhamcs:2020:row ") for v in scene.victims)
    assert {v.record.acuity for v in scene.victims if v.record} <= {1, 2, 3, 4, 5}
    assert all(v.responsive for v in scene.victims if v.record and v.record.acuity >= 2)  # ESI A is level 1
    # Victims say the code list's words, never the category the mapper would only have to echo.
    said = [(v.record.complaint, v.record.complaint_category) for v in scene.victims if v.record]
    assert all(category is not None for _, category in said)
    assert sum(text != category for text, category in said) >= 25, said


def test_cli_writes_a_bound_scene_and_refuses_the_tree(tmp_path: Path) -> None:
    from artemis_sim.cli import main

    _bound_or_skip("ktas")
    out = tmp_path / "bound.json"
    main(["scene", "--seed", "3", "--victims", "4", "--records", "ktas", "--out", str(out)])
    assert all(v.record is not None for v in Scene.load(out).victims)
    with pytest.raises(SystemExit) as refused:
        main(["scene", "--records", "ktas", "--out", str(REPO_ROOT / "sim" / "bound.json")])
    assert refused.value.code == 2 and not (REPO_ROOT / "sim" / "bound.json").exists()
