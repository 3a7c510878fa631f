"""CLI: ``python -m artemis_triage.training {train,evaluate,augment}``.

``train`` runs every experiment, writes the predictions to the cache and exports the shipped
model; ``evaluate`` scores the stored predictions (training first if the cache holds none),
re-runs the exported ONNX file, and writes ``reports/triage``; ``augment`` exports the
SMOTE-augmented training sets to the cache.
"""

import argparse
import os
import sys
import time

from artemis_triage.training import (
    augment,
    data,
    experiments,
    export,
    ktas,
    nhamcs,
    reference,
    report,
    reproducible,
)
from artemis_triage.training.store import Store, run_dir


def train() -> None:
    start, cpu = time.perf_counter(), experiments.cpu_seconds()
    store = Store()
    store.facts["build_environment"] = env = reproducible.build_environment()
    store.facts["code"] = export.git_commit()  # the run's own commit, whichever model.json is kept
    if env["cpus_available"] != 2:  # scikit-learn's OpenMP threads follow the CPU affinity
        print(
            f"make train: {env['cpus_available']} CPU(s) available; "
            "model 1.2.0's SMOTE baselines were computed with 2"
        )
    nh_all, k = nhamcs.load(), ktas.load()
    split = data.by_year(nh_all)
    steps = [
        ("nhamcs_honest", lambda: experiments.nhamcs_honest(store, split)),
        ("ktas_honest", lambda: experiments.ktas_honest(store, k)),
        ("leaky", lambda: experiments.leaky(store, nh_all, k)),
        ("reference_nhamcs", lambda: reference.nhamcs(store, split)),
        ("reference_ktas", lambda: reference.ktas(store, k)),
    ]
    shipped = experiments.run_then_joint(store, split, k, steps)
    export.export(shipped, report.headline(store))
    store.facts["seconds"]["total"] = round(time.perf_counter() - start, 1)
    store.facts["cpu_seconds"]["total"] = round(experiments.cpu_seconds() - cpu, 1)
    print(f"run stored in {store.save()}; total {store.facts['seconds']['total']} s")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m artemis_triage.training")
    parser.add_argument("command", choices=["train", "evaluate", "augment"])
    args = parser.parse_args(argv)
    # OpenBLAS picks its kernels when it loads, so the environment that makes training reproduce
    # across machines (reproducible.blas_environment) needs a fresh process: re-execute once.
    env = reproducible.blas_environment(dict(os.environ), reproducible.cpu_flags())
    if args.command == "train" and env is not None:
        print(f"make train: re-executing with OPENBLAS_CORETYPE={env['OPENBLAS_CORETYPE']}", flush=True)
        os.execve(sys.executable, [sys.executable, "-m", "artemis_triage.training", "train"], env)
    if args.command == "train":
        train()
    elif args.command == "evaluate":
        if not (run_dir() / "predictions.npz").exists():
            print("no stored run in the cache: running `train` first", flush=True)
            train()
        report.write(Store.load())
    else:
        augment.export_all()
    return 0


if __name__ == "__main__":
    sys.exit(main())
