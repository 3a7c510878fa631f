"""A batch's numeric fields as float columns, read once and shared by the encoder and the rules."""

import math
from collections.abc import Mapping, Sequence
from itertools import chain
from operator import itemgetter

import numpy as np
import numpy.typing as npt

from artemis_shared.triage import TriageRequest

Columns = Mapping[str, npt.NDArray[np.float64]]


def numeric_columns(requests: Sequence[TriageRequest], names: Sequence[str]) -> Columns:
    """One float column per named field, NaN where missing (``ambulatory``: 1/0/NaN).

    Converting 1,000 x 9 Python values is most of the cost, so it is done once per batch
    (``assess_batch``), for the encoder and the rules together, in one flat pass: the fields
    straight from each instance's dict, None made NaN before numpy sees it (numpy's own None
    handling is slower), then one reshape: about 0.5 ms per 1,000 rows, 0.8 through numpy's.
    """
    rows = map(itemgetter(*names), map(vars, requests))
    values = chain.from_iterable(rows) if len(names) > 1 else rows  # one name: no tuples
    flat = [math.nan if value is None else value for value in values]
    matrix = np.array(flat, dtype=np.float64).reshape(len(requests), len(names))
    return dict(zip(names, matrix.T, strict=True))
