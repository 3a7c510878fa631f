"""The paper's Table 1 baselines and the Table 2 families, as scikit-learn estimators.

Paper settings: random forest with 100 trees, bootstrap, Gini; Gaussian naive Bayes; one-vs-one
RBF SVM with C = 1 and gamma = 1 / (n_features * variance) (scikit-learn's ``gamma="scale"``).
Logistic regression and gradient boosting stand for the Table 2 families. The SVM's kernel
matrix grows with the square of the rows, so it sees at most ``SVM_ROW_CAP`` training rows
(a stratified sample, after resampling); on 2 cores a larger cap would dominate ``make train``.
"""

from collections.abc import Callable

import numpy as np
from sklearn.base import ClassifierMixin
from sklearn.calibration import CalibratedClassifierCV
from sklearn.ensemble import HistGradientBoostingClassifier, RandomForestClassifier
from sklearn.linear_model import LogisticRegression
from sklearn.naive_bayes import GaussianNB
from sklearn.svm import SVC

from artemis_triage.training.arrays import Array

SEED = 0
SVM_ROW_CAP = 6000

FACTORIES: dict[str, Callable[[], ClassifierMixin]] = {
    "random_forest": lambda: RandomForestClassifier(
        n_estimators=100, criterion="gini", bootstrap=True, n_jobs=2, random_state=SEED
    ),
    "gaussian_nb": GaussianNB,
    # SVC trains one-vs-one internally; its scores become probabilities by Platt scaling
    # (cross-validated sigmoid), which the trade-off curves and calibration figures need.
    "svm_rbf_ovo": lambda: CalibratedClassifierCV(
        SVC(C=1.0, kernel="rbf", gamma="scale", random_state=SEED), method="sigmoid", cv=5, ensemble=False
    ),
    "logistic_regression": lambda: LogisticRegression(max_iter=500, C=1.0),
    "gradient_boosting": lambda: HistGradientBoostingClassifier(random_state=SEED),
}


def cap_rows(x: Array, y: Array, cap: int, seed: int = SEED) -> tuple[Array, Array]:
    """A stratified random subset of at most ``cap`` rows (all rows when fewer)."""
    if len(y) <= cap:
        return x, y
    rng = np.random.default_rng(seed)
    keep = np.concatenate(
        [
            rng.choice(
                np.flatnonzero(y == level), size=max(1, round(cap * np.mean(y == level))), replace=False
            )
            for level in np.unique(y)
        ]
    )
    return x[np.sort(keep)], y[np.sort(keep)]


def fit_predict_proba(name: str, x: Array, y: Array, x_eval: Array) -> Array:
    """Fit one baseline and return its (n, 5) level probabilities on ``x_eval``."""
    if name == "svm_rbf_ovo":
        x, y = cap_rows(x, y, SVM_ROW_CAP)
    model = FACTORIES[name]()
    model.fit(x, y)
    proba = np.zeros((len(x_eval), 5))
    proba[:, np.asarray(model.classes_, dtype=int) - 1] = model.predict_proba(x_eval)
    return proba
