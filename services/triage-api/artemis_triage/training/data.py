"""Splits, encoding and resampling shared by every experiment.

NHAMCS is split by survey year (train 2016-2018, validation 2019, test 2020); KTAS by repeated
stratified folds. Resampling (SMOTE) only ever receives the rows of the training part it is
given; validation and test rows are encoded with a spec fitted on training rows only.
"""

from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np
import pandas as pd
from imblearn.over_sampling import SMOTE
from sklearn.model_selection import RepeatedStratifiedKFold, train_test_split

from artemis_triage import features
from artemis_triage.training import nhamcs
from artemis_triage.training.arrays import Array

SEED = 0
KTAS_FOLDS = 5
KTAS_REPEATS = 2
INNER_VALIDATION = 0.2  # share of a KTAS training fold held out for checkpoints and thresholds


@dataclass(frozen=True)
class YearSplit:
    train: pd.DataFrame
    validation: pd.DataFrame
    test: pd.DataFrame


def by_year(frame: pd.DataFrame) -> YearSplit:
    """Temporal split: nothing from the test year is in train or validation."""

    def pick(years: tuple[int, ...]) -> pd.DataFrame:
        return frame[frame["year"].isin(years)].reset_index(drop=True)

    return YearSplit(pick(nhamcs.TRAIN_YEARS), pick(nhamcs.VALIDATION_YEARS), pick(nhamcs.TEST_YEARS))


def encode(frame: pd.DataFrame, spec: dict[str, object]) -> Array:
    return features.encode_rows(frame.to_dict("records"), spec)


def labels(frame: pd.DataFrame) -> Array:
    out: Array = np.asarray(frame["label"], dtype=np.int64)
    return out


def fit_encode(train: pd.DataFrame, *others: pd.DataFrame) -> tuple[dict[str, object], list[Array]]:
    """Fit the preprocessing spec on ``train`` only, then encode it and every other frame."""
    spec = features.fit(train.to_dict("records"))
    return spec, [encode(f, spec) for f in (train, *others)]


def smote(x: Array, y: Array, seed: int = SEED) -> tuple[Array, Array]:
    """SMOTE every level up to the largest level's count (the paper's 'equalised' classes)."""
    smallest = int(np.bincount(y)[np.unique(y)].min())
    sampler = SMOTE(k_neighbors=min(5, smallest - 1), random_state=seed)
    xs, ys = sampler.fit_resample(x, y)
    return np.asarray(xs, dtype=np.float32), np.asarray(ys, dtype=np.int64)


@dataclass(frozen=True)
class Fold:
    repeat: int
    fold: int
    train: Array  # row positions
    test: Array


def ktas_folds(y: Array) -> Iterator[Fold]:
    splitter = RepeatedStratifiedKFold(n_splits=KTAS_FOLDS, n_repeats=KTAS_REPEATS, random_state=SEED)
    for i, (train, test) in enumerate(splitter.split(np.zeros(len(y)), y)):
        yield Fold(i // KTAS_FOLDS, i % KTAS_FOLDS, train, test)


def inner_split(frame: pd.DataFrame, seed: int) -> tuple[pd.DataFrame, pd.DataFrame]:
    """A stratified validation part of a (KTAS) training fold."""
    train, validation = train_test_split(
        frame, test_size=INNER_VALIDATION, stratify=frame["label"], random_state=seed
    )
    return train.reset_index(drop=True), validation.reset_index(drop=True)
