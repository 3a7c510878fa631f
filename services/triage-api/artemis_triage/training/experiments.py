"""Every experiment of the evaluation, each writing its predictions into the run store.

* ``nhamcs_honest``: train 2016-2019 (MLP: 2016-2018, checkpoint on 2019), SMOTE on the training
  rows only, test on 2020.
* ``ktas_honest``: 5-fold x 2-repeat stratified out-of-fold predictions, SMOTE inside each
  training fold only.
* ``leaky``: the paper's protocol once per data set (z-score and SMOTE on everything, then a
  random split), so the inflation it causes is measured rather than argued.
* ``start_joint`` / ``finish_joint``: the shipped model's recipe (``joint.py``); out-of-fold on
  KTAS, and the shipped weights on NHAMCS 2020, in worker processes after the other experiments.
"""

import multiprocessing
import os
import time
from collections.abc import Callable
from concurrent.futures import Executor, Future, ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd
from sklearn.model_selection import train_test_split
from tqdm import tqdm

from artemis_triage.training import baselines, data, decision, joint, mlp
from artemis_triage.training.arrays import Array
from artemis_triage.training.store import Store

BASELINES = tuple(baselines.FACTORIES)
NH, KT = "nhamcs_2020", "ktas_oof"
NH_LEAKY, KT_LEAKY = "nhamcs_leaky", "ktas_leaky"


def timed(store: Store, name: str, work: Callable[[], None]) -> None:
    """Wall and CPU seconds of one step (CPU: both cores, worker processes too; the machine may be shared)."""
    start, cpu = time.perf_counter(), cpu_seconds()
    work()
    store.facts.setdefault("seconds", {})[name] = round(time.perf_counter() - start, 1)
    store.facts.setdefault("cpu_seconds", {})[name] = round(cpu_seconds() - cpu, 1)


def cpu_seconds() -> float:
    """CPU time of this process and of its finished worker processes (both cores count)."""
    t = os.times()
    return t.user + t.system + t.children_user + t.children_system


def paper_mlp(x: Array, y: Array, x_val: Array, y_val: Array, desc: str) -> mlp.Fitted:
    """The paper's MLP on SMOTE-balanced training rows, checkpointed on untouched validation rows."""
    xs, ys = data.smote(x, y)
    return mlp.train(xs, ys, x_val, y_val, mlp.PAPER, desc=desc)


def nhamcs_honest(store: Store, split: data.YearSplit) -> None:
    train_val = pd.concat([split.train, split.validation], ignore_index=True)
    _, (x_tv, x_test) = data.fit_encode(train_val, split.test)
    y_tv, y_test = data.labels(train_val), data.labels(split.test)
    store.put(NH, "_truth", y=y_test, weight=split.test["weight"].to_numpy())
    xs, ys = data.smote(x_tv, y_tv)
    for name in tqdm(BASELINES, desc="NHAMCS baselines", leave=False):
        start = time.perf_counter()
        store.put(NH, name, proba=baselines.fit_predict_proba(name, xs, ys, x_test))
        store.facts.setdefault("model_seconds", {})[f"{NH}/{name}"] = round(time.perf_counter() - start, 1)
    _, (x_tr, x_val, x_te) = data.fit_encode(split.train, split.validation, split.test)
    fitted = paper_mlp(x_tr, data.labels(split.train), x_val, data.labels(split.validation), "paper MLP")
    store.put(NH, "paper_mlp", proba=mlp.proba(fitted.net, x_te))
    store.facts.setdefault("best_step", {})["nhamcs/paper_mlp"] = fitted.best_step


def _ktas_fold(k: pd.DataFrame, fold: data.Fold) -> dict[str, Array]:
    train, test = k.iloc[fold.train].reset_index(drop=True), k.iloc[fold.test]
    _, (x, x_test) = data.fit_encode(train, test)
    xs, ys = data.smote(x, data.labels(train))
    out = {name: baselines.fit_predict_proba(name, xs, ys, x_test) for name in BASELINES}
    inner_train, inner_val = data.inner_split(train, seed=fold.repeat * 100 + fold.fold)
    _, (xi, xv, xt) = data.fit_encode(inner_train, inner_val, test)
    fitted = paper_mlp(xi, data.labels(inner_train), xv, data.labels(inner_val), "paper MLP (KTAS)")
    out["paper_mlp"] = mlp.proba(fitted.net, xt)
    return out


def ktas_honest(store: Store, k: pd.DataFrame) -> None:
    y = data.labels(k)
    folds = list(data.ktas_folds(y))
    oof = {name: np.zeros((data.KTAS_REPEATS, len(k), 5)) for name in (*BASELINES, "paper_mlp")}
    for fold in tqdm(folds, desc="KTAS folds (baselines)", leave=False):
        for name, proba in _ktas_fold(k, fold).items():
            oof[name][fold.repeat, fold.test] = proba
    store.put(KT, "_truth", y=y, nurse=k["nurse_level"].to_numpy(), site=k["site"].to_numpy())
    for name, proba in oof.items():
        store.put(KT, name, proba=proba)


def _leaky_split(x: Array, y: Array, n_real: int) -> dict[str, Array]:
    """The paper's protocol after SMOTE on everything: a random 70/10/20 split of real+synthetic rows."""
    idx = np.arange(len(y))
    rest, test = train_test_split(idx, test_size=0.2, stratify=y, random_state=data.SEED)
    train, val = train_test_split(rest, test_size=0.125, stratify=y[rest], random_state=data.SEED)
    return {"train": train, "val": val, "test": test, "synthetic": test >= n_real}


def _leaky_one(store: Store, dataset: str, frame: pd.DataFrame) -> None:
    _, (x_all,) = data.fit_encode(frame)  # z-score from every row, test rows included
    xs, ys = data.smote(x_all, data.labels(frame))  # SMOTE before the split: the leak
    part = _leaky_split(xs, ys, len(frame))
    fitted = mlp.train(
        xs[part["train"]],
        ys[part["train"]],
        xs[part["val"]],
        ys[part["val"]],
        mlp.PAPER,
        desc=f"paper MLP leaky ({dataset})",
    )
    train_val = np.concatenate([part["train"], part["val"]])
    rf = baselines.fit_predict_proba("random_forest", xs[train_val], ys[train_val], xs[part["test"]])
    store.put(dataset, "_truth", y=ys[part["test"]], synthetic=part["synthetic"])
    store.put(dataset, "paper_mlp", proba=mlp.proba(fitted.net, xs[part["test"]]))
    store.put(dataset, "random_forest", proba=rf)


def leaky(store: Store, nh_all: pd.DataFrame, k: pd.DataFrame) -> None:
    for dataset, frame in ((NH_LEAKY, nh_all), (KT_LEAKY, k)):
        _leaky_one(store, dataset, frame)


JOINT_WORKERS = 2  # the shipped recipe's jobs (KTAS outer folds, the shipped fit) run in this many processes
FoldResult = tuple[data.Fold, Array, Array, dict[str, Any]]
FinalResult = tuple[joint.JointModel, Array, dict[str, float]]


def _joint_fold(split: data.YearSplit, k: pd.DataFrame, fold: data.Fold) -> FoldResult:
    """The shipped recipe refitted on one outer fold; its test rows' probabilities and decisions."""
    k_train, k_val = data.inner_split(k.iloc[fold.train], seed=fold.repeat * 100 + fold.fold)
    model = joint.fit(
        split.train,
        split.validation,
        k_train,
        k_val,
        desc=f"joint MLP, distilled (fold {fold.repeat}.{fold.fold})",
    )
    p = model.proba(k.iloc[fold.test])
    info = {
        **model.decision.to_json(),
        **model.validation,
        "repeat": fold.repeat,
        "fold": fold.fold,
        "temperature": model.temperature,
        "point_rule": model.point_rule,
    }
    return fold, p, decision.decide(p, model.decision), info


def _joint_final(split: data.YearSplit, k: pd.DataFrame) -> FinalResult:
    """The shipped model: NHAMCS 2016-2018 + 80% of KTAS; checkpoint, calibration, thresholds on
    NHAMCS 2019 + the other 20% of KTAS. NHAMCS 2020 is scored once, here, with these weights."""
    start, cpu = time.perf_counter(), time.process_time()
    k_train, k_val = data.inner_split(k, seed=data.SEED)
    model = joint.fit(split.train, split.validation, k_train, k_val, desc="joint MLP, distilled (shipped)")
    seconds = {"wall": time.perf_counter() - start, "cpu": time.process_time() - cpu}
    return model, model.proba(split.test), seconds


@dataclass
class JointJobs:
    """The shipped recipe's jobs, running in worker processes."""

    final: "Future[FinalResult]"
    folds: "list[Future[FoldResult]]"


def start_joint(pool: Executor, split: data.YearSplit, k: pd.DataFrame) -> JointJobs:
    """The shipped fit first (as long as the longest fold), then every KTAS outer fold. Each job is
    independent (own spec, seeds, teacher) and single-threaded: a serial run gives the same bits."""
    final = pool.submit(_joint_final, split, k)
    return JointJobs(final, [pool.submit(_joint_fold, split, k, f) for f in data.ktas_folds(data.labels(k))])


def finish_joint(store: Store, jobs: JointJobs, k: pd.DataFrame) -> FinalResult:
    """Wait for the jobs and store what they computed; the shipped model (for the export), its
    NHAMCS 2020 probabilities and the shipped fit's own seconds."""
    proba = np.zeros((data.KTAS_REPEATS, len(k), 5))
    decided = np.zeros((data.KTAS_REPEATS, len(k)), dtype=int)
    decisions = []
    for job in tqdm(
        as_completed(jobs.folds), total=len(jobs.folds), desc="KTAS folds (shipped recipe)", leave=False
    ):
        fold, p, d, info = job.result()
        proba[fold.repeat, fold.test] = p
        decided[fold.repeat, fold.test] = d
        decisions.append(info)
    decisions.sort(key=lambda r: (r["repeat"], r["fold"]))
    store.put(KT, "artemis_joint_mlp", proba=proba, decided=decided)
    store.facts["ktas_fold_decisions"] = decisions
    model, p, seconds = jobs.final.result()
    store.put(NH, "artemis_joint_mlp", proba=p, decided=decision.decide(p, model.decision))
    store.facts["shipped"] = {
        **model.decision.to_json(),
        **model.validation,
        "temperature": model.temperature,
        "bias": model.bias.tolist(),
        "point_rule": model.point_rule,
    }
    return model, p, seconds


def run_then_joint(
    store: Store, split: data.YearSplit, k: pd.DataFrame, steps: list[tuple[str, Callable[[], None]]]
) -> joint.JointModel:
    """Every step in this process, then the shipped recipe's jobs (the shipped fit and the KTAS
    folds) in ``JOINT_WORKERS`` spawned processes; the shipped model for the export.

    Not side by side: the steps' two-thread OpenMP and BLAS loops spin while they wait, and beside
    one busy process a step took 3.7x its wall time and 2.4x its CPU (2026-12-20, REPRODUCIBILITY.md)."""
    for name, work in tqdm(steps, desc="make train"):
        timed(store, name, work)
    start, cpu = time.perf_counter(), _children_cpu_seconds()
    with ProcessPoolExecutor(JOINT_WORKERS, mp_context=multiprocessing.get_context("spawn")) as pool:
        try:
            model, _, seconds = finish_joint(store, start_joint(pool, split, k), k)
        except BaseException:  # a failed job or Ctrl-C: don't leave ten minutes of folds to run out
            pool.shutdown(wait=False, cancel_futures=True)
            raise
    name = "shipped recipe: shipped fit + KTAS folds (workers)"
    store.facts["seconds"][name] = round(time.perf_counter() - start, 1)
    store.facts["cpu_seconds"][name] = round(_children_cpu_seconds() - cpu, 1)
    of_which = "of which the shipped fit (one worker)"
    store.facts["seconds"][of_which] = round(seconds["wall"], 1)
    store.facts["cpu_seconds"][of_which] = round(seconds["cpu"], 1)
    return model


def _children_cpu_seconds() -> float:
    t = os.times()  # finished (waited-for) children only: the pool's workers once it has shut down
    return t.children_user + t.children_system
