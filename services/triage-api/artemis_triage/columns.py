"""A batch of requests as columns: what the encoder and the rules read, built once per batch.

Two sources build the same ``Batch``: validated ``TriageRequest`` objects (``Batch.of_requests``)
and the fast JSON decoder of the batch route (``assessment.wire``), which never makes a
``TriageRequest`` at all. Everything downstream works on whole columns.
"""

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from itertools import chain
from operator import itemgetter
from typing import Any, Final

import numpy as np
import numpy.typing as npt

from artemis_shared.triage import TriageRequest

Columns = Mapping[str, npt.NDArray[np.float64]]

# Every TriageRequest field is one of these two kinds (a test holds the contract to it).
NUMBER_FIELDS: Final = (
    "age_years",
    "heart_rate_bpm",
    "resp_rate_per_min",
    "spo2_pct",
    "systolic_bp_mmhg",
    "diastolic_bp_mmhg",
    "temperature_c",
    "pain_0_10",
    "injury",  # True/False/None -> 1/0/NaN
    "ambulatory",  # likewise
)
TEXT_FIELDS: Final = ("sex", "mental_status", "chief_complaint")


def float_matrix(rows: Iterable[Sequence[Any]], count: int, width: int) -> npt.NDArray[np.float64]:
    """``count`` rows of ``width`` numbers (None = NaN, bools 1/0) as one float matrix.

    One flat pass with None made NaN before numpy sees it (numpy's own None handling is slower),
    then one reshape: converting 1,000 x 10 Python values is most of the cost of reading a batch.
    """
    values = chain.from_iterable(rows) if width > 1 else rows
    flat = [math.nan if value is None else value for value in values]
    return np.array(flat, dtype=np.float64).reshape(count, width)


@dataclass(frozen=True)
class Batch:
    """``size`` requests, field by field: numbers as float columns (NaN where missing), the text
    fields as lists of str or None (an enum member is its own str)."""

    size: int
    numbers: Columns  # every ``NUMBER_FIELDS`` column
    sex: list[str | None]
    mental_status: list[str | None]
    chief_complaint: list[str | None]

    @classmethod
    def of_requests(cls, requests: Sequence[TriageRequest]) -> "Batch":
        fields = list(map(vars, requests))
        matrix = float_matrix(map(itemgetter(*NUMBER_FIELDS), fields), len(requests), len(NUMBER_FIELDS))
        sex, mental, complaint = (list(map(itemgetter(name), fields)) for name in TEXT_FIELDS)
        return cls(len(requests), dict(zip(NUMBER_FIELDS, matrix.T, strict=True)), sex, mental, complaint)
