"""The issue's reference baselines, re-measured: plain scikit-learn on plain features.

NHAMCS: vitals, age, sex, pain, ambulance arrival, injury and the RFV1 3-digit group (one-hot for
logistic regression, one categorical column for gradient boosting); gradient boosting and
class-balanced logistic regression, train 2016-2019, test 2020, no resampling. Two more gradient
boostings measure what the robot's inputs cost: without ambulance arrival, and without it on the
49 complaint categories (``complaint_category``) instead of the RFV1 group. KTAS: the same
inputs with a TF-IDF of the free-text complaint (at most 150 uni- and bigrams, to keep boosting
fast) instead of a coded group, out-of-fold on the same folds as every other KTAS model. These use
arrival by ambulance, which the robot cannot report: yardsticks, not candidates for shipping.
"""

from typing import Any

import numpy as np
import pandas as pd
from scipy import sparse
from sklearn.ensemble import HistGradientBoostingClassifier
from sklearn.feature_extraction.text import TfidfVectorizer
from sklearn.impute import SimpleImputer
from sklearn.linear_model import LogisticRegression
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler
from tqdm import tqdm

from artemis_triage.training import data
from artemis_triage.training.arrays import Array
from artemis_triage.training.experiments import KT, NH
from artemis_triage.training.store import Store

NUMERIC = (
    "age_years",
    "heart_rate_bpm",
    "resp_rate_per_min",
    "spo2_pct",
    "systolic_bp_mmhg",
    "diastolic_bp_mmhg",
    "temperature_c",
    "pain_0_10",
    "injury",
    "arrived_by_ambulance",
)


def _numeric(frame: pd.DataFrame) -> Array:
    sex = (frame["sex"] == "male").astype(float).where(frame["sex"].notna())
    out: Array = np.column_stack([frame[list(NUMERIC)].to_numpy(dtype=float), sex.to_numpy(dtype=float)])
    return out


def _groups(frame: pd.DataFrame, vocabulary: Array) -> Array:
    groups: Array = np.asarray(frame["rfv1_group"])
    out: Array = (groups[:, None] == vocabulary[None, :]).astype(float)
    return out


def _group_codes(train: pd.DataFrame, *frames: pd.DataFrame, column: str = "rfv1_group") -> list[Array]:
    """The complaint as one categorical column for gradient boosting: the 254 most frequent training
    values keep their own code, the rest share one (the model's limit is 255 categories)."""
    top = train[column].value_counts().index[:254]
    lookup = {group: i for i, group in enumerate(top)}
    return [np.asarray(f[column].map(lookup).fillna(254), dtype=float)[:, None] for f in (train, *frames)]


def _boosting(x: Array, y: Array, x_test: Array) -> Array:
    model = HistGradientBoostingClassifier(categorical_features=[x.shape[1] - 1], random_state=data.SEED)
    out: Array = model.fit(x, y).predict_proba(x_test)
    return out


def nhamcs(store: Store, split: data.YearSplit) -> None:
    train = pd.concat([split.train, split.validation], ignore_index=True)
    y = data.labels(train)
    numeric, numeric_test = _numeric(train), _numeric(split.test)
    vocabulary = np.unique(train["rfv1_group"])
    lr = make_pipeline(
        SimpleImputer(strategy="median"),
        StandardScaler(),
        LogisticRegression(max_iter=3000, class_weight="balanced"),
    )
    lr.fit(np.hstack([numeric, _groups(train, vocabulary)]), y)
    store.put(
        NH,
        "ref_logistic_regression_balanced",
        proba=lr.predict_proba(np.hstack([numeric_test, _groups(split.test, vocabulary)])),
    )
    groups = _group_codes(train, split.test)
    categories = _group_codes(train, split.test, column="complaint_category")
    # The ablation behind the shipped model's inputs: with and without ambulance arrival, which a
    # robot cannot report, and the RFV1 group against the 49 categories the robot's free-text
    # complaint maps to.
    no_amb = [i for i in range(numeric.shape[1]) if i != NUMERIC.index("arrived_by_ambulance")]
    for name, cols, (codes, codes_test) in (
        ("ref_gradient_boosting", list(range(numeric.shape[1])), groups),
        ("ref_gradient_boosting_no_ambulance", no_amb, groups),
        ("ref_gradient_boosting_robot_inputs", no_amb, categories),
    ):
        proba = _boosting(
            np.hstack([numeric[:, cols], codes]), y, np.hstack([numeric_test[:, cols], codes_test])
        )
        store.put(NH, name, proba=proba)


def _text(frame: pd.DataFrame) -> pd.Series:
    return frame["chief_complaint"].fillna("").str.lower()


def _ktas_design(train: pd.DataFrame, test: pd.DataFrame) -> tuple[Any, Any]:
    """Scaled numeric inputs beside a TF-IDF of the complaint (word uni- and bigrams), fitted on train."""
    tfidf = TfidfVectorizer(ngram_range=(1, 2), min_df=2, max_features=150).fit(_text(train))
    impute = make_pipeline(SimpleImputer(strategy="median"), StandardScaler()).fit(_numeric(train))

    def build(frame: pd.DataFrame) -> Any:
        return sparse.hstack([impute.transform(_numeric(frame)), tfidf.transform(_text(frame))]).tocsr()

    return build(train), build(test)


def ktas(store: Store, k: pd.DataFrame) -> None:
    y = data.labels(k)
    names = ("ref_tfidf_logistic_regression", "ref_tfidf_gradient_boosting")
    oof = {name: np.zeros((data.KTAS_REPEATS, len(k), 5)) for name in names}
    for fold in tqdm(list(data.ktas_folds(y)), desc="reference (KTAS)", leave=False):
        x, x_test = _ktas_design(k.iloc[fold.train], k.iloc[fold.test])
        lr = LogisticRegression(max_iter=3000).fit(x, y[fold.train])
        gb = HistGradientBoostingClassifier(random_state=data.SEED).fit(x.toarray(), y[fold.train])
        oof[names[0]][fold.repeat, fold.test] = lr.predict_proba(x_test)
        oof[names[1]][fold.repeat, fold.test] = gb.predict_proba(x_test.toarray())
    for name, proba in oof.items():
        store.put(KT, name, proba=proba)
