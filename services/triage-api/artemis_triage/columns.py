"""A batch's numeric fields as float columns, read once and shared by the encoder and the rules."""

from collections.abc import Mapping, Sequence
from operator import attrgetter
from typing import Any

import numpy as np
import numpy.typing as npt

from artemis_shared.triage import TriageRequest

Columns = Mapping[str, npt.NDArray[np.float64]]


def numeric_columns(requests: Sequence[TriageRequest], names: Sequence[str]) -> Columns:
    """One float column per named field, NaN where missing (``ambulatory``: 1/0/NaN).

    A single ``attrgetter`` pass over the requests, numpy turning None into NaN, instead of a
    Python loop per column: converting the Python values is most of the cost, so a batch reads
    them once (``assess_batch``) for the encoder and the rules together.
    """
    rows: list[Any] = list(map(attrgetter(*names), requests))
    matrix = np.array(rows, dtype=np.float64).reshape(len(requests), len(names))
    return dict(zip(names, matrix.T, strict=True))
