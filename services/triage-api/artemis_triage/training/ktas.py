"""KTAS triage records (Moon et al., PLOS ONE 2019): 1267 adult visits at two Korean EDs.

Only robot-collectable columns become inputs. ``KTAS_RN`` (the nurse's level) is kept beside the
inputs as the human baseline; the other post-triage columns named in ``ktas/PROVENANCE.md``
(diagnosis, disposition, error group, length of stay, triage duration, mistriage) are dropped on
read. Markers ``??``, ``#BOŞ!`` and empty cells are missing values.
"""

import math
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from artemis_triage.training.paths import data_dir, sha256_of

LEAKING_COLUMNS = (
    "KTAS_RN",
    "Diagnosis in ED",
    "Disposition",
    "Error_group",
    "Length of stay_min",
    "KTAS duration_min",
    "mistriage",
)
# Not patient state: the site and the ED's crowding. Kept for per-site reporting, never a feature.
CONTEXT_COLUMNS = ("Group", "Patients number per hour", "Arrival mode")
MENTAL = {"1": "alert", "2": "verbal", "3": "pain", "4": "unresponsive"}


def csv_path() -> Path:
    return data_dir() / "ktas" / "data_utf8.csv"


def read_raw() -> pd.DataFrame:
    return pd.read_csv(csv_path(), sep=";", dtype=str, keep_default_na=False)


def _number(series: pd.Series) -> pd.Series:
    """'??', '#BOŞ!' and '' become NaN; decimal commas are accepted."""
    text = series.str.strip().str.replace(",", ".", regex=False)
    return pd.to_numeric(text, errors="coerce").astype("float64")


def _pain(raw: pd.DataFrame) -> pd.Series:
    # Pain == 0 means "no pain": its blank NRS is a 0, not a missing value. A blank NRS with
    # Pain == 1 (3 rows) is genuinely unknown.
    nrs = _number(raw["NRS_pain"])
    return nrs.mask(raw["Pain"].str.strip() == "0", 0.0).where(lambda s: s.between(0, 10))


def clean(raw: pd.DataFrame) -> pd.DataFrame:
    """TriageRequest-named inputs, the expert label, the nurse's level and the site."""
    complaint = raw["Chief_complain"].str.strip()
    out = pd.DataFrame(
        {
            "age_years": _number(raw["Age"]),
            "sex": raw["Sex"].str.strip().map({"1": "female", "2": "male"}),
            "heart_rate_bpm": _number(raw["HR"]),
            "resp_rate_per_min": _number(raw["RR"]),
            "spo2_pct": _number(raw["Saturation"]),
            "systolic_bp_mmhg": _number(raw["SBP"]),
            "diastolic_bp_mmhg": _number(raw["DBP"]),
            "temperature_c": _number(raw["BT"]),
            "pain_0_10": _pain(raw),
            "mental_status": raw["Mental"].str.strip().map(MENTAL),
            "injury": raw["Injury"].str.strip().map({"1": 0.0, "2": 1.0}).astype("float64"),
            "chief_complaint": complaint.where(complaint != "", None),
            "label": raw["KTAS_expert"].astype("int64"),
            "nurse_level": raw["KTAS_RN"].astype("int64"),
            "site": raw["Group"].astype("int64"),
            "arrived_by_ambulance": raw["Arrival mode"].str.strip().isin(["2", "4"]).astype("float64"),
        }
    )
    out.loc[out["spo2_pct"] <= 0, "spo2_pct"] = np.nan
    return out


def load() -> pd.DataFrame:
    return clean(read_raw())


def data_files() -> dict[str, str]:
    return {"ktas/data_utf8.csv": sha256_of(csv_path())}


# The KTAS columns a robot could collect, under the TriageRequest field names (issue #3's inputs).
REQUEST_COLUMNS = (
    "age_years",
    "sex",
    "heart_rate_bpm",
    "resp_rate_per_min",
    "spo2_pct",
    "systolic_bp_mmhg",
    "diastolic_bp_mmhg",
    "temperature_c",
    "pain_0_10",
    "mental_status",
    "injury",
    "chief_complaint",
)


def request_bodies(frame: pd.DataFrame) -> list[dict[str, Any]]:
    """Each row as a triage request body: missing values left out, flags and scores typed for JSON."""
    bodies = []
    for row in frame[list(REQUEST_COLUMNS)].to_dict("records"):
        body = {k: v for k, v in row.items() if not (v is None or (isinstance(v, float) and math.isnan(v)))}
        if "injury" in body:
            body["injury"] = bool(body["injury"])
        if "pain_0_10" in body:
            body["pain_0_10"] = int(body["pain_0_10"])
        bodies.append(body)
    return bodies


def contract_rows(frame: pd.DataFrame) -> list[bool]:
    """False where the shared contract refuses the row (a few KTAS typos put diastolic above systolic)."""
    return [not d > s for d, s in zip(frame["diastolic_bp_mmhg"], frame["systolic_bp_mmhg"], strict=True)]
