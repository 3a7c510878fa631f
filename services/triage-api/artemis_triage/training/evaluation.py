"""Turn the run store into numbers: per model and data set, honest vs leaky, nurses, goals.

Every figure in the report comes from here, computed from the stored predictions of
``make train`` and (for the shipped model on NHAMCS 2020) from re-running the exported ONNX file.
"""

import json
from collections.abc import Callable
from functools import cache, partial
from typing import Any

import numpy as np
import onnxruntime as ort
import pandas as pd

from artemis_shared import complaints
from artemis_triage import features
from artemis_triage.training import balanced, data, decision, feasibility, ktas, metrics, nhamcs, served
from artemis_triage.training.arrays import Array
from artemis_triage.training.complaint_reference import REFERENCE
from artemis_triage.training.experiments import KT, KT_LEAKY, NH, NH_LEAKY
from artemis_triage.training.paths import models_dir
from artemis_triage.training.store import Store

SHIPPED = "artemis_joint_mlp"
LABELS = {
    SHIPPED: "ARTEMIS joint MLP, distilled (shipped)",
    "paper_mlp": "Paper MLP 4x50 + SMOTE",
    "random_forest": "Random forest + SMOTE",
    "gaussian_nb": "Gaussian NB + SMOTE",
    "svm_rbf_ovo": "SVM RBF OvO + SMOTE",
    "logistic_regression": "Logistic regression + SMOTE",
    "gradient_boosting": "Gradient boosting + SMOTE",
    "ref_gradient_boosting": "Ref: gradient boosting (+ambulance)",
    "ref_gradient_boosting_no_ambulance": "Ref: gradient boosting (no ambulance)",
    "ref_gradient_boosting_robot_inputs": "Ref: gradient boosting (no ambulance, 49 complaint categories)",
    "ref_logistic_regression_balanced": "Ref: balanced logistic regression (+ambulance)",
    "ref_tfidf_logistic_regression": "Ref: TF-IDF logistic regression",
    "ref_tfidf_gradient_boosting": "Ref: TF-IDF gradient boosting",
}
NURSE_KTAS = {"accuracy": 0.8532, "under_triage": 0.1034, "over_triage": 0.0434, "recall_level_1": 0.577}


def _argmax(proba: Array) -> Array:
    return np.asarray(proba.argmax(axis=-1) + 1, dtype=int)


def _score(y: Array, pred: Array, proba: Array | None) -> dict[str, Any]:
    """One prediction set, or the mean of repeats when the arrays carry a repeat axis."""
    if pred.ndim == 1:
        return metrics.summary(y, pred, proba)
    runs = [metrics.summary(y, pred[r], None if proba is None else proba[r]) for r in range(len(pred))]
    return metrics.mean_and_sd(runs)


def _curve(y: Array, proba: Array) -> list[dict[str, float]]:
    if proba.ndim == 2:
        return decision.curve(proba, y)
    per_repeat = [decision.curve(p, y) for p in proba]
    return [
        {k: float(np.mean([c[i][k] for c in per_repeat])) for k in per_repeat[0][i]}
        for i in range(len(per_repeat[0]))
    ]


def model_result(store: Store, dataset: str, model: str) -> dict[str, Any]:
    y = store.get(dataset, "_truth", "y")
    proba = store.get(dataset, model, "proba")
    pooled = proba.reshape(-1, 5)
    out: dict[str, Any] = {
        "label": LABELS.get(model, model),
        "argmax": _score(y, _argmax(proba), proba),
        "curve": _curve(y, proba),
        "reliability": metrics.reliability(pooled, np.tile(y, len(pooled) // len(y))),
    }
    if store.has(dataset, model, "decided"):
        out["decision"] = _score(y, store.get(dataset, model, "decided"), None)
    return out


def dataset_results(store: Store, dataset: str) -> dict[str, Any]:
    """Every model of one data set, the shipped one first."""
    models = sorted(store.models(dataset), key=lambda m: m != SHIPPED)
    return {model: model_result(store, dataset, model) for model in models}


# Fitted without resampling or class balancing, so their argmax follows the real level frequencies
# (the SMOTE baselines' argmax assumes equal ones; the balanced logistic regression's too).
UNBALANCED = (
    SHIPPED,
    "ref_gradient_boosting",
    "ref_gradient_boosting_no_ambulance",
    "ref_gradient_boosting_robot_inputs",
    "ref_tfidf_logistic_regression",
    "ref_tfidf_gradient_boosting",
)
Predict = Callable[[float], Array]


def _nhamcs_tempered(store: Store, models: list[str]) -> dict[str, Predict]:
    """The prior of the pre-test years, the rows every NHAMCS model learnt from."""
    level_prior = balanced.prior(data.labels(nhamcs.load((*nhamcs.TRAIN_YEARS, *nhamcs.VALIDATION_YEARS))))
    probas = {m: store.get(NH, m, "proba") for m in models}
    return {m: partial(balanced.tempered, p, level_prior) for m, p in probas.items()}


def _ktas_predict(y: Array, proba: Array, t_of_fold: Callable[[data.Fold], float]) -> Array:
    """Per outer fold, the prior of that fold's training rows (its validation part included)."""
    pred = np.zeros(proba.shape[:2], dtype=int)
    for fold in data.ktas_folds(y):
        prior = balanced.prior(y[fold.train])
        pred[fold.repeat, fold.test] = balanced.tempered(
            proba[fold.repeat, fold.test], prior, t_of_fold(fold)
        )
    return pred


def _ktas_tempered(y: Array, proba: Array) -> Predict:
    """One t for every fold."""
    return lambda t: _ktas_predict(y, proba, lambda _fold: t)


def _validated(store: Store, nh_shipped: Predict) -> dict[str, Any]:
    """The shipped model with t chosen on validation rows (``joint.fit``): a result, not a bound."""
    out: dict[str, Any] = {}
    nh_t = store.facts.get("shipped", {}).get("point_rule", {}).get("nhamcs_t")
    if nh_t is not None:
        out[NH] = {"t": nh_t, **metrics.summary(store.get(NH, "_truth", "y"), nh_shipped(nh_t))}
    folds = store.facts.get("ktas_fold_decisions", [])
    if folds and all("point_rule" in f for f in folds):
        per_fold = {(f["repeat"], f["fold"]): f["point_rule"]["ktas_t"] for f in folds}
        y = store.get(KT, "_truth", "y")
        pred = _ktas_predict(y, store.get(KT, SHIPPED, "proba"), lambda f: per_fold[(f.repeat, f.fold)])
        ts = sorted(per_fold.values())
        out[KT] = {"t": float(np.median(ts)), "t_min": ts[0], "t_max": ts[-1], **_score(y, pred, None)}
    return out


def _metric_at(scored: dict[float, dict[str, Any]], key: str, t: float) -> float:
    return float(scored[t][key])


def _prior_shift(y: Array, predict: Predict) -> dict[str, Any]:
    """Equal priors (nothing chosen), and the oracle t for macro-F1 and for kappa (scored rows)."""
    scored = {float(t): _score(y, predict(float(t)), None) for t in balanced.TEMPERINGS}
    out: dict[str, Any] = {"equal_priors": scored[1.0]}
    for key in ("macro_f1", "quadratic_kappa"):
        t, _ = balanced.best_tempering(partial(_metric_at, scored, key))
        out[f"best_{key}"] = {"t": t, **scored[t]}
    return out


def prior_shift(store: Store) -> dict[str, Any]:
    """The unresampled models under the SMOTE baselines' rule and in between (``balanced.py``)."""
    nh_models = [m for m in UNBALANCED if store.has(NH, m, "proba")]
    nh_y, kt_y = store.get(NH, "_truth", "y"), store.get(KT, "_truth", "y")
    nh_predict = _nhamcs_tempered(store, nh_models)
    return {
        NH: {m: _prior_shift(nh_y, f) for m, f in nh_predict.items()},
        KT: {
            m: _prior_shift(kt_y, _ktas_tempered(kt_y, store.get(KT, m, "proba")))
            for m in UNBALANCED
            if store.has(KT, m, "proba")
        },
        "validated": _validated(store, nh_predict[SHIPPED]),
    }


def nurses(store: Store) -> dict[str, Any]:
    y, nurse, site = (store.get(KT, "_truth", f) for f in ("y", "nurse", "site"))
    out = {"all": metrics.summary(y, nurse)}
    for s in (1, 2):
        out[f"site_{s}"] = metrics.summary(y[site == s], nurse[site == s])
    return out


def per_site(store: Store, models: list[str]) -> dict[str, Any]:
    y, site = store.get(KT, "_truth", "y"), store.get(KT, "_truth", "site")
    out: dict[str, Any] = {}
    for model in models:
        proba = store.get(KT, model, "proba")
        preds = {"argmax": _argmax(proba)}
        if store.has(KT, model, "decided"):
            preds["decision"] = store.get(KT, model, "decided")
        out[model] = {
            f"site_{s}": {kind: _score(y[site == s], p[:, site == s], None) for kind, p in preds.items()}
            for s in (1, 2)
        }
    return out


def feasibility_bounds(store: Store) -> dict[str, Any]:
    """The oracle bound of every KTAS model's out-of-fold probabilities (``feasibility.bound``:
    thresholds chosen on the rows they are scored on) and the nurses' single point."""
    y = store.get(KT, "_truth", "y")
    models = sorted(store.models(KT), key=lambda m: m != SHIPPED)
    return {
        "caps": feasibility.caps_json(),
        "models": {m: feasibility.bound(store.get(KT, m, "proba"), y) for m in models},
        "nurses": feasibility.single_point(y, store.get(KT, "_truth", "nurse")),
    }


def leakage(store: Store) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for leaky, honest in ((NH_LEAKY, NH), (KT_LEAKY, KT)):
        y, synthetic = store.get(leaky, "_truth", "y"), store.get(leaky, "_truth", "synthetic")
        for model in ("paper_mlp", "random_forest"):
            pred = _argmax(store.get(leaky, model, "proba"))
            honest_pred = _argmax(store.get(honest, model, "proba"))
            out[f"{leaky}/{model}"] = {
                "leaky_all_test_rows": metrics.summary(y, pred),
                "leaky_real_test_rows": metrics.summary(y[~synthetic], pred[~synthetic]),
                "honest": _score(store.get(honest, "_truth", "y"), honest_pred, None),
            }
    return out


def onnx_check(store: Store) -> dict[str, Any]:
    """Re-score NHAMCS 2020 with the exported files only (model.onnx + model.json + features.py)."""
    meta = json.loads((models_dir() / "model.json").read_text())
    test = _nhamcs_test()
    x = features.encode_rows(test.to_dict("records"), meta["preprocessing"])
    session = ort.InferenceSession(
        str(models_dir() / meta["onnx"]["file"]), providers=["CPUExecutionProvider"]
    )
    proba = session.run([meta["onnx"]["output"]], {meta["onnx"]["input"]: x})[0]
    decided = features.decide(proba, meta["decision"])
    stored = store.get(NH, SHIPPED, "proba")
    return {
        "rows": len(test),
        "max_abs_probability_difference": float(np.abs(proba - stored).max()),
        "decisions_identical": bool(np.array_equal(decided, store.get(NH, SHIPPED, "decided"))),
        "onnx_sha256": meta["onnx"]["sha256"],
    }


@cache
def _nhamcs_test() -> pd.DataFrame:
    return data.by_year(nhamcs.load(nhamcs.TEST_YEARS)).test


def _served_one(frame: pd.DataFrame, y: Array, decided: Array) -> dict[str, Any]:
    if not np.array_equal(data.labels(frame), y):
        raise ValueError("the data rows are not the stored rows: rerun make train")
    levels = decided if decided.ndim == 2 else decided[np.newaxis]
    acuity = np.stack([served.acuity(frame, repeat) for repeat in levels]).reshape(decided.shape)
    return {
        "decision": _score(y, decided, None),
        "served": _score(y, acuity, None),
        "raised_by_floors": float(np.mean(acuity != decided)),
        "floors": served.floors(frame),
    }


def served_acuity(store: Store) -> dict[str, Any]:
    """The shipped decision layer's levels as triage-api answers them, after its ESI floors:
    NHAMCS 2020 (the shipped weights) and KTAS out of fold (each fold's refit)."""
    frames = {NH: _nhamcs_test(), KT: ktas.load()}
    return {
        dataset: _served_one(frame, store.get(dataset, "_truth", "y"), store.get(dataset, SHIPPED, "decided"))
        for dataset, frame in frames.items()
    }


def survey_weighted(store: Store) -> dict[str, float]:
    """NHAMCS 2020 rates weighted by PATWT (visits represented), for national-level claims."""
    y, w = store.get(NH, "_truth", "y"), store.get(NH, "_truth", "weight")
    pred = store.get(NH, SHIPPED, "decided")
    argmax = _argmax(store.get(NH, SHIPPED, "proba"))
    return {
        "decision_accuracy": float(np.average(pred == y, weights=w)),
        "decision_under_triage": float(np.average(pred > y, weights=w)),
        "decision_over_triage": float(np.average(pred < y, weights=w)),
        "argmax_accuracy": float(np.average(argmax == y, weights=w)),
    }


def complaint_mapper() -> dict[str, Any]:
    codes = nhamcs.rfv_labels()
    agree = np.array([complaints.category_for_rfv(c) == complaints.primary(t) for c, t in codes.items()])
    train = nhamcs.load((*nhamcs.TRAIN_YEARS, *nhamcs.VALIDATION_YEARS))
    freq = train["rfv1"].value_counts()
    weights = np.array([freq.get(c, 0) for c in codes], dtype=float)
    text = ktas.load()["chief_complaint"].fillna("").str.strip().str.lower()
    mapped = text.map(complaints.primary)
    in_ref = text.isin(REFERENCE)
    expected = text[in_ref].map(lambda t: complaints.category_for_rfv(REFERENCE[t]))
    return {
        "rfv_code_labels": {
            "codes": len(codes),
            "agreement": float(agree.mean()),
            "agreement_weighted_by_nhamcs_2016_2019_rfv1": float(np.average(agree, weights=weights)),
        },
        "ktas": {
            "rows": len(text),
            "specific_category": float((~mapped.isin([complaints.OTHER, complaints.UNKNOWN])).mean()),
            "unknown_lost_text": float((mapped == complaints.UNKNOWN).mean()),
            "other_unrecognised": float((mapped == complaints.OTHER).mean()),
            "reference_strings": len(REFERENCE),
            "reference_rows": int(in_ref.sum()),
            "reference_agreement": float((mapped[in_ref] == expected).mean()),
            "disagreements": sorted(
                {
                    f"{t} -> {mapped[i]} (coded {expected[i]})"
                    for i, t in text[in_ref].items()
                    if mapped[i] != expected[i]
                }
            ),
        },
    }
