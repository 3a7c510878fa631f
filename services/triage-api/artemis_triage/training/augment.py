"""The paper's "Y-MED-SYN+" idea on our data: the SMOTE-augmented, class-balanced training sets.

``make augment`` writes, to ``$ARTEMIS_CACHE_DIR/augmented`` (never into git):

* ``nhamcs_2016_2019_smote.parquet``: NHAMCS training years only (2020, the test year, is
  never augmented), every level SMOTEd up to the largest;
* ``ktas_smote.parquet``: all KTAS rows, likewise;
* ``manifest.json``: source sha256s, seed, code commit, row counts per level.

Rows are in the model's feature space (``features.feature_names``) with the continuous inputs
also converted back to their units, a ``label`` and a ``synthetic`` flag. Synthetic rows carry
fractional one-hot values (SMOTE interpolates them): they are a training aid, not patients.
"""

import json
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from artemis_triage.training import data, export, ktas, nhamcs
from artemis_triage.training.arrays import Array
from artemis_triage.training.paths import cache_dir


def _frame(x: Array, y: Array, n_real: int, spec: dict[str, Any]) -> pd.DataFrame:
    out = pd.DataFrame(x, columns=spec["feature_names"])
    for i, column in enumerate(spec["continuous"]):
        out[column["name"]] = x[:, i] * column["std"] + column["mean"]  # back to units
    out["label"] = y
    out["synthetic"] = np.arange(len(y)) >= n_real
    return out


def _augment(frame: pd.DataFrame) -> tuple[pd.DataFrame, dict[str, Any]]:
    spec, (x,) = data.fit_encode(frame)
    xs, ys = data.smote(x, data.labels(frame))
    counts = {str(level): int(n) for level, n in zip(*np.unique(ys, return_counts=True), strict=True)}
    return _frame(xs, ys, len(frame), spec), {"rows_real": len(frame), "rows": len(ys), "per_level": counts}


def export_all(where: Path | None = None) -> Path:
    where = where or cache_dir() / "augmented"
    where.mkdir(parents=True, exist_ok=True)
    train_years = (*nhamcs.TRAIN_YEARS, *nhamcs.VALIDATION_YEARS)
    manifest: dict[str, Any] = {
        "seed": data.SEED,
        "smote": "imblearn SMOTE, k_neighbors=5, all levels up to the largest",
        **export.git_commit(),
        "sources": {**nhamcs.data_files(train_years), **ktas.data_files()},
    }
    for name, frame in (("nhamcs_2016_2019_smote", nhamcs.load(train_years)), ("ktas_smote", ktas.load())):
        augmented, facts = _augment(frame)
        augmented.to_parquet(where / f"{name}.parquet", index=False)
        manifest[name] = facts
    (where / "manifest.json").write_text(json.dumps(manifest, indent=2) + "\n")
    print(f"augmented training sets written to {where}")
    return where
