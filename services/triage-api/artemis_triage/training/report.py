"""``make evaluate``: write reports/triage/{report.json, README.md, *.png} from the run store."""

import json
from pathlib import Path
from typing import Any

import numpy as np

from artemis_triage.training import evaluation, markdown, plots
from artemis_triage.training.evaluation import LABELS, SHIPPED
from artemis_triage.training.experiments import KT, NH
from artemis_triage.training.export import git_commit
from artemis_triage.training.paths import models_dir, reports_dir
from artemis_triage.training.store import Store

COMPETITORS = (
    "paper_mlp",
    "random_forest",
    "gaussian_nb",
    "svm_rbf_ovo",
    "logistic_regression",
    "gradient_boosting",
)
REFERENCES = {
    NH: ("ref_gradient_boosting", "ref_logistic_regression_balanced"),
    KT: ("ref_tfidf_logistic_regression", "ref_tfidf_gradient_boosting"),
}


def headline(store: Store) -> dict[str, Any]:
    """The shipped model's key figures, for model.json (same code as the full report)."""
    keys = (
        "accuracy",
        "macro_f1",
        "quadratic_kappa",
        "under_triage",
        "over_triage",
        "recall_levels_1_2",
        "ece",
    )
    out: dict[str, Any] = {}
    served = evaluation.served_acuity(store)
    for dataset in (NH, KT):
        result = {**evaluation.model_result(store, dataset, SHIPPED), "served": served[dataset]["served"]}
        out[dataset] = {
            kind: {k: result[kind][k] for k in keys if k in result[kind]}
            for kind in ("argmax", "decision", "served")
        }
    return out


def _best(results: dict[str, Any], dataset: str, key: str) -> tuple[str, float]:
    pool = [m for m in (*COMPETITORS, *REFERENCES[dataset]) if m in results]
    best = max(pool, key=lambda m: results[m]["argmax"][key])
    return best, float(results[best]["argmax"][key])


# The figures the issue quotes for its reference baselines (re-measured here as the "ref_" rows).
ISSUE_FIGURES = {NH: {"macro_f1": 0.33, "quadratic_kappa": 0.40}, KT: {"macro_f1": 0.59}}


def _beats(dataset: str, key: str, results: dict[str, Any]) -> list[dict[str, Any]]:
    rival, value = _best(results, dataset, key)
    rows = []
    for kind in ("argmax", "decision"):
        ours = results[SHIPPED][kind][key]
        rows.append(
            {
                "goal": f"{dataset} {key} ({kind}) above every baseline (best: {LABELS[rival]})",
                "target": f"> {value:.3f}",
                "measured": ours,
                "met": ours > value,
            }
        )
    if key in ISSUE_FIGURES[dataset]:
        quoted, ours = ISSUE_FIGURES[dataset][key], results[SHIPPED]["argmax"][key]
        rows.append(
            {
                "goal": f"{dataset} {key} (argmax) above the issue's quoted reference",
                "target": f"> {quoted:.2f}",
                "measured": ours,
                "met": ours > quoted,
            }
        )
    return rows


def _reachable(bounds: dict[str, Any]) -> dict[str, Any]:
    """Goal row: could any rule of the richer family reach the recall target within both caps?"""
    point = bounds["models"][SHIPPED]["urgent_first"]["max_recall"]
    recall = None if point is None else point["recall_levels_1_2"]
    return {
        "goal": "ktas operating point reachable by any decision layer: oracle bound of recall_levels_1_2 "
        "within both caps (urgent-first rule, thresholds chosen on the scored rows)",
        "target": ">= 0.95",
        "measured": recall,
        "met": recall is not None and recall >= 0.95,
    }


def goals(results: dict[str, dict[str, Any]], seconds: float, bounds: dict[str, Any]) -> list[dict[str, Any]]:
    rows: list[dict[str, Any]] = []
    for dataset in (NH, KT):
        for key in ("macro_f1", "quadratic_kappa"):
            rows += _beats(dataset, key, results[dataset])
        ece = results[dataset][SHIPPED]["argmax"]["ece"]
        rows.append({"goal": f"{dataset} ECE", "target": "< 0.05", "measured": ece, "met": ece < 0.05})
    op = results[KT][SHIPPED]["decision"]
    for key, target, ok in (
        ("under_triage", "<= 0.103 (nurses)", op["under_triage"] <= 0.1034),
        ("over_triage", "<= 0.25", op["over_triage"] <= 0.25),
        ("recall_levels_1_2", ">= 0.95", op["recall_levels_1_2"] >= 0.95),
        ("accuracy", ">= 0.70 (moonshot)", op["accuracy"] >= 0.70),
    ):
        rows.append({"goal": f"ktas operating point {key}", "target": target, "measured": op[key], "met": ok})
    rows.append(_reachable(bounds))
    rows.append(
        {"goal": "make train wall time (s)", "target": "< 1200", "measured": seconds, "met": seconds < 1200}
    )
    return rows


def macro_f1_gap(results: dict[str, Any], dataset: str) -> dict[str, Any]:
    """Where the shipped model's argmax macro-F1 differs from the best baseline's, level by level.

    Macro-F1 is the plain mean of the five per-level F1s, so each level's F1 difference over 5 is
    its exact share of the macro-F1 difference: the shares add up to it.
    """
    rival, _ = _best(results, dataset, "macro_f1")
    ours, theirs = (results[model]["argmax"] for model in (SHIPPED, rival))
    levels = [
        {
            "level": mine["level"],
            "f1_difference": mine["f1"] - other["f1"],
            "share_of_macro_f1_difference": (mine["f1"] - other["f1"]) / len(ours["per_level"]),
            "recall": mine["recall"],
            "rival_recall": other["recall"],
        }
        for mine, other in zip(ours["per_level"], theirs["per_level"], strict=True)
    ]
    return {"rival": rival, "macro_f1_difference": ours["macro_f1"] - theirs["macro_f1"], "levels": levels}


def build(store: Store) -> dict[str, Any]:
    results = {NH: evaluation.dataset_results(store, NH), KT: evaluation.dataset_results(store, KT)}
    bounds = evaluation.feasibility_bounds(store)
    return {
        "code": git_commit(),
        "run": store.facts,
        "results": results,
        "nurses": evaluation.nurses(store),
        "per_site": evaluation.per_site(
            store, [SHIPPED, "paper_mlp", "gradient_boosting", "ref_tfidf_logistic_regression"]
        ),
        "leakage": evaluation.leakage(store),
        "onnx_check": evaluation.onnx_check(store),
        "served": evaluation.served_acuity(store),
        "survey_weighted_nhamcs_2020": evaluation.survey_weighted(store),
        "complaint_mapper": evaluation.complaint_mapper(),
        "feasibility": bounds,
        "goals": goals(results, float(store.facts["seconds"]["total"]), bounds),
        "macro_f1_gap": {dataset: macro_f1_gap(results[dataset], dataset) for dataset in (NH, KT)},
        "prior_shift": evaluation.prior_shift(store),
        "model_metadata": json.loads((models_dir() / "model.json").read_text()),
    }


def write(store: Store, where: Path | None = None) -> Path:
    where = where or reports_dir()
    where.mkdir(parents=True, exist_ok=True)
    report = build(store)
    (where / "report.json").write_text(json.dumps(_strip(report), indent=1, default=_default) + "\n")
    plots.write_all(report, where)
    (where / "README.md").write_text(markdown.render(report))
    print(f"report written to {where}")
    return where


def _strip(report: dict[str, Any]) -> dict[str, Any]:
    """The JSON keeps every number but not the bulky curve points and reliability bins twice."""
    slim: dict[str, Any] = json.loads(json.dumps(report, default=_default))
    for dataset in slim["results"].values():
        for model in dataset.values():
            model["curve"] = model["curve"][::2]
    return slim


def _default(value: object) -> object:
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"not JSON serialisable: {type(value)}")
