"""What triage-api answers for a data set's rows: the decision layer's level, then the safety rules.

triage-api never serves the decision layer alone. ``rules.apply_columns`` caps its level wherever an
ESI floor fires (issue #4: a heart rate over 100 or a breathing rate over 20 in an adult means at
most level 2, SpO2 under 90 means level 1, ...), and a responder sees the capped level. Scoring the
decision layer alone would hide the over-triage the floors add, so the report also scores the
served acuity, computed by triage-api's own rule code on the same rows.
"""

import math
from collections import Counter
from typing import Any

import numpy as np
import pandas as pd

from artemis_triage import rules
from artemis_triage.columns import NUMBER_FIELDS, TEXT_FIELDS, Batch
from artemis_triage.rules import esi
from artemis_triage.training.arrays import Array


def _text(frame: pd.DataFrame, name: str) -> list[str | None]:
    if name not in frame:
        return [None] * len(frame)
    return [
        None if value is None or (isinstance(value, float) and math.isnan(value)) else value
        for value in frame[name]
    ]


def batch(frame: pd.DataFrame) -> Batch:
    """The rows as the batch triage-api's rules read. The frames use ``TriageRequest``'s field names;
    a field a data set does not record (``ambulatory`` in both, AVPU in NHAMCS) is missing, and a
    missing value never fires a rule."""
    missing = np.full(len(frame), np.nan)
    numbers = {
        name: frame[name].to_numpy(dtype=np.float64) if name in frame else missing for name in NUMBER_FIELDS
    }
    sex, mental_status, complaint = (_text(frame, name) for name in TEXT_FIELDS)
    return Batch(len(frame), numbers, sex, mental_status, complaint)


def acuity(frame: pd.DataFrame, levels: Array) -> Array:
    """The acuity triage-api answers for each row whose decision layer said ``levels``."""
    ruled = rules.apply_columns(batch(frame), np.asarray(levels, dtype=int).tolist())
    return np.asarray(ruled.acuity, dtype=int)


def floors(frame: pd.DataFrame) -> dict[str, Any]:
    """How often the ESI floors bind on these rows: the share capped at level 2 or 1, and each rule's
    count (a row can fire several)."""
    caps, fired = esi.floors(esi.Reading.of_columns(batch(frame)))
    counts = Counter(name for names in fired for name in names)
    return {
        "rows": len(frame),
        "capped_at_2_or_1": float(np.mean(caps <= 2)),
        "capped_at_1": float(np.mean(caps == 1)),
        "rule_counts": dict(counts.most_common()),
    }
