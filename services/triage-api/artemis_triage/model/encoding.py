"""TriageRequests -> the model's input matrix, for one request or a whole batch.

``features.encode`` (shared with training) is the definition of the vector; a single request goes
through it unchanged. A batch goes through ``encode_batch``, the same arithmetic on whole numpy
columns (a Python loop over 1,000 rows would take longer than the inference). The two must agree
exactly: ``registry`` refuses to serve a model when they differ on its probe rows, and the tests
compare them on real KTAS rows and on generated requests.

The free-text complaint is mapped once per distinct text (``complaint_category``) and handed to
``features`` as ``complaint_category``, which it honours instead of mapping again.
"""

from collections.abc import Mapping, Sequence
from functools import lru_cache
from typing import Any

import numpy as np
import numpy.typing as npt

from artemis_shared import complaints
from artemis_shared.triage import TriageRequest
from artemis_triage import features
from artemis_triage.columns import Batch, Columns

Spec = Mapping[str, Any]
UNKNOWN_AGE_AS_YEARS = 30.0  # features._flags: unknown age takes the adult limits


@lru_cache(maxsize=8192)
def complaint_category(text: str | None) -> str:
    return complaints.primary(text)


def request_fields(request: TriageRequest) -> dict[str, Any]:
    fields = request.model_dump()
    fields["complaint_category"] = complaint_category(request.chief_complaint)
    return fields


def encode_one(request: TriageRequest, spec: Spec) -> npt.NDArray[Any]:
    """A (1, n_features) float32 matrix, built by the training code's own ``features.encode``."""
    return features.encode(request_fields(request), spec)[np.newaxis, :]


def _raw_continuous(columns: Columns) -> npt.NDArray[Any]:
    sbp, hr = columns["systolic_bp_mmhg"], columns["heart_rate_bpm"]
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):  # as features.raw_continuous
        shock_index = np.where(sbp > 0, hr / sbp, np.where((sbp == 0) & (hr > 0), np.inf, np.nan))
    return np.column_stack([*(columns[name] for name in features.CONTINUOUS[:-1]), shock_index])


def _scaled(raw: npt.NDArray[Any], spec: Spec) -> npt.NDArray[Any]:
    def param(key: str) -> npt.NDArray[Any]:
        return np.array([column[key] for column in spec["continuous"]], dtype=np.float64)

    clips = np.array([column["clip"] for column in spec["continuous"]], dtype=np.float64)
    filled = np.where(np.isnan(raw), param("impute"), np.clip(raw, clips[:, 0], clips[:, 1]))
    scaled: npt.NDArray[np.float64] = (filled - param("mean")) / param("std")
    return scaled


def _danger_flags(columns: Columns) -> npt.NDArray[Any]:
    age = np.nan_to_num(columns["age_years"], nan=UNKNOWN_AGE_AS_YEARS)
    bands = np.array(features.DANGER_ZONE, dtype=np.float64)
    band = np.searchsorted(bands[:, 0], age, side="right")  # first band with age < its upper bound
    hr_limit, rr_limit = bands[band, 1], bands[band, 2]
    with np.errstate(invalid="ignore"):  # NaN compares False: a missing vital raises no flag
        return np.column_stack(
            [
                columns["heart_rate_bpm"] > hr_limit,
                columns["resp_rate_per_min"] > rr_limit,
                columns["spo2_pct"] < 92.0,
                columns["temperature_c"] >= 38.0,
            ]
        )


def _one_hot(values: Sequence[str | None], levels: Sequence[str]) -> npt.NDArray[Any]:
    """Row i is True at the level equal to values[i], all False for a value not listed (None).
    Indexing through a dict: comparing an object column against every level was ~9% of a batch."""
    index: dict[str | None, int] = {level: column for column, level in enumerate(levels)}
    unlisted = len(levels)  # a spare last column takes the unlisted values and is cut off
    codes = np.fromiter((index.get(v, unlisted) for v in values), dtype=np.intp, count=len(values))
    hot = np.zeros((len(values), unlisted + 1), dtype=np.bool_)
    hot[np.arange(len(values)), codes] = True
    return hot[:, :unlisted]


def _categorical(batch: Batch, spec: Spec) -> npt.NDArray[Any]:
    mental = _one_hot(batch.mental_status, features.MENTAL)
    injury = batch.numbers["injury"]
    return np.column_stack(
        [
            _one_hot(batch.sex, features.SEXES),
            mental,
            ~mental.any(axis=1),
            injury == 1.0,
            np.isnan(injury),
            _one_hot(list(map(complaint_category, batch.chief_complaint)), spec["complaint_categories"]),
        ]
    )


def encode_columns(batch: Batch, spec: Spec) -> npt.NDArray[Any]:
    """An (n, n_features) float32 matrix equal, row for row, to ``features.encode``."""
    raw = _raw_continuous(batch.numbers)
    matrix = np.column_stack(
        [_scaled(raw, spec), np.isnan(raw[:, :-1]), _danger_flags(batch.numbers), _categorical(batch, spec)]
    )
    return matrix.astype(np.float32)


def encode_batch(requests: Sequence[TriageRequest], spec: Spec) -> npt.NDArray[Any]:
    """``encode_columns`` of validated requests."""
    return encode_columns(Batch.of_requests(requests), spec)
