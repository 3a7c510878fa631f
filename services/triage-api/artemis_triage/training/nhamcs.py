"""NHAMCS emergency-department public-use files (CDC/NCHS), 2016-2020: load, clean, cache.

Only the columns in ``RAW_COLUMNS`` are ever read from the SAS files, so nothing recorded after
triage (diagnoses, disposition, waiting times) can reach a feature. Sentinels follow
``nhamcs_ed/PROVENANCE.md``: -9 blank and -8 unknown everywhere; 998 in PULSE and BPDIAS means
"measured by Doppler / palpation" (no number); vitals of exactly 0 are implausible here and
treated as missing; TEMPF is tenths of a degree Fahrenheit.
"""

import tempfile
import zipfile
from pathlib import Path

import numpy as np
import pandas as pd
import pyreadstat

from artemis_shared.complaints import category_for_rfv
from artemis_shared.limits import AGE_LIMIT, VITAL_LIMITS
from artemis_triage.training.paths import cache_dir, data_dir, sha256_of

YEARS = (2016, 2017, 2018, 2019, 2020)
TRAIN_YEARS = (2016, 2017, 2018)
VALIDATION_YEARS = (2019,)
TEST_YEARS = (2020,)

# Triage-time inputs, the label, and survey bookkeeping (year, hospital, weight) only.
RAW_COLUMNS = (
    "IMMEDR",
    "AGE",
    "SEX",
    "ARREMS",
    "TEMPF",
    "PULSE",
    "RESPR",
    "BPSYS",
    "BPDIAS",
    "POPCT",
    "PAINSCALE",
    "RFV1",
    "INJPOISAD",
    "YEAR",
    "HOSPCODE",
    "PATWT",
)
CACHE_VERSION = 3  # bump when cleaning changes, so stale parquet files are not reused


def zip_path(year: int) -> Path:
    return data_dir() / "nhamcs_ed" / f"ed{year}_sas.zip"


def read_raw(year: int, row_limit: int = 0) -> pd.DataFrame:
    """The raw columns of one survey year, straight from the NCHS SAS file (unpacked to a temp dir)."""
    with zipfile.ZipFile(zip_path(year)) as archive, tempfile.TemporaryDirectory(dir=cache_dir()) as tmp:
        member = next(n for n in archive.namelist() if n.lower().endswith(".sas7bdat"))
        sas_path = archive.extract(member, tmp)
        frame, _ = pyreadstat.read_sas7bdat(sas_path, usecols=list(RAW_COLUMNS), row_limit=row_limit)
    return frame[list(RAW_COLUMNS)]


def _vital(series: pd.Series, field: str, extra_missing: tuple[float, ...] = ()) -> pd.Series:
    """Sentinels, zeros and physically impossible values become NaN."""
    low, high, _ = VITAL_LIMITS[field]
    bad = series.isin((-9.0, -8.0, 0.0, *extra_missing)) | ~series.between(low, high)
    return series.mask(bad).astype("float64")


def _bool_code(series: pd.Series, yes: tuple[float, ...], no: tuple[float, ...]) -> pd.Series:
    out = pd.Series(np.nan, index=series.index, dtype="float64")
    out[series.isin(yes)] = 1.0
    out[series.isin(no)] = 0.0
    return out


def clean(raw: pd.DataFrame) -> pd.DataFrame:
    """Rows with a usable triage level, in TriageRequest field names and units."""
    raw = raw[raw["IMMEDR"].between(1, 5)]
    temp_f = raw["TEMPF"].mask(raw["TEMPF"] <= 0) / 10.0
    out = pd.DataFrame(
        {
            "age_years": raw["AGE"].where(raw["AGE"].between(AGE_LIMIT.low, AGE_LIMIT.high)),
            "sex": raw["SEX"].map({1.0: "female", 2.0: "male"}),
            "heart_rate_bpm": _vital(raw["PULSE"], "heart_rate_bpm", (998.0,)),
            "resp_rate_per_min": _vital(raw["RESPR"], "resp_rate_per_min"),
            "spo2_pct": _vital(raw["POPCT"], "spo2_pct"),
            "systolic_bp_mmhg": _vital(raw["BPSYS"], "systolic_bp_mmhg", (998.0,)),
            "diastolic_bp_mmhg": _vital(raw["BPDIAS"], "diastolic_bp_mmhg", (998.0,)),
            "temperature_c": _vital((temp_f - 32.0) * 5.0 / 9.0, "temperature_c"),
            "pain_0_10": raw["PAINSCALE"].where(raw["PAINSCALE"].between(0, 10)),
            "mental_status": None,  # NHAMCS does not record AVPU
            "injury": _bool_code(raw["INJPOISAD"], yes=(1.0,), no=(2.0, 3.0, 4.0)),
            "complaint_category": raw["RFV1"].map(category_for_rfv),
            "label": raw["IMMEDR"].astype("int64"),
            "year": raw["YEAR"].astype("int64"),
            "arrived_by_ambulance": _bool_code(raw["ARREMS"], yes=(1.0,), no=(2.0,)),
            "rfv1": raw["RFV1"].astype("int64"),
            "rfv1_group": (raw["RFV1"].where(raw["RFV1"] > 0) // 10).fillna(-1).astype("int64"),
            "hospital": raw["HOSPCODE"].astype("int64"),
            "weight": raw["PATWT"].astype("float64"),
        }
    )
    return out.reset_index(drop=True)


def load_year(year: int) -> pd.DataFrame:
    """One cleaned survey year, cached as parquet keyed by the zip's sha256."""
    digest = sha256_of(zip_path(year))[:16]
    cached = cache_dir() / "nhamcs" / f"ed{year}_v{CACHE_VERSION}_{digest}.parquet"
    if cached.exists():
        frame = pd.read_parquet(cached)
    else:
        frame = clean(read_raw(year))
        cached.parent.mkdir(parents=True, exist_ok=True)
        frame.drop(columns="complaint_category").to_parquet(cached, index=False)
    # Mapped on every load, not cached: a change to the complaint rules must never meet stale rows.
    frame["complaint_category"] = frame["rfv1"].map(category_for_rfv)
    return frame


def rfv_labels() -> dict[int, str]:
    """The Reason-for-Visit code list's label of each 5-digit code (10500: "Chest pain and related
    symptoms"), read in place; labels are cut at 40 characters in the list itself."""
    codes = pd.read_csv(data_dir() / "nhamcs_ed" / "nhamcs_rfv_codes_2016-2019.csv")
    return {
        int(c): str(label) for c, label in zip(codes["rfv_code_5digit"], codes["label"], strict=True) if c > 0
    }


def load(years: tuple[int, ...] = YEARS) -> pd.DataFrame:
    return pd.concat([load_year(y) for y in years], ignore_index=True)


def data_files(years: tuple[int, ...] = YEARS) -> dict[str, str]:
    """sha256 of the zips this loader reads for ``years``, for the model's metadata."""
    return {f"nhamcs_ed/{zip_path(y).name}": sha256_of(zip_path(y)) for y in years}
