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

# The contract's fields in its order, as two kinds: text (str, or an enum whose members are str) and
# the rest, numbers (floats, the pain score, and the booleans ``injury`` and ``ambulatory`` as 1/0).
TEXT_FIELDS: Final = ("sex", "mental_status", "chief_complaint")
NUMBER_FIELDS: Final = tuple(name for name in TriageRequest.model_fields if name not in TEXT_FIELDS)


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
