"""The smallest units of `make train` that show whether a rebuild reproduces model 1.2.0.

    python quick_unit.py teacher REPEAT FOLD SEED   # one hard-label teacher net of a KTAS outer fold
    python quick_unit.py final                      # the shipped fit alone (no KTAS outer folds)
    python quick_unit.py smote                      # NHAMCS SMOTE rows: Gaussian NB, paper MLP

``teacher``: builds exactly the rows of ``experiments._joint_fold`` for that fold and trains the
net ``joint._members`` trains for that seed (no GB, no soft targets); prints its best step (to
compare with ``ktas_fold_decisions[..]["teacher_best_steps"]`` in reports/triage/report.json, the
1.2.0 build) and a digest of its weights (to compare two environments with each other).
``final``: ``experiments._joint_final``'s ``joint.fit``, then every weight of the five student nets
against the initializers of services/triage-api/models/model.onnx (the shipped file), plus the
steps, GB rounds and calibration against model.json.

Environment (set outside, before Python starts): e.g. ATEN_CPU_CAPABILITY, MKL_ENABLE_INSTRUCTIONS,
ONEDNN_MAX_CPU_ISA, MKL_CBWR, and ARTEMIS_MKL_VENDOR_DISPATCH=1 (MKL's own vendor-based kernel
choice, as before ``training/reproducible.py``). Prints torch's CPU capability, MKL's code path and
the GEMM fingerprint, so a run says what it ran with. Run with ``nice -n 10`` (and
``taskset -c 1`` on a shared machine).
"""

import hashlib
import json
import os
import sys
import time
from dataclasses import replace

import numpy as np

# isort: off
# In make train's order (__main__: augment, data, experiments, ...): scikit-learn's OpenMP runtime
# loads before torch's, so torch.set_num_threads(1) (mlp) does not cap SMOTE's neighbour search at
# one thread. Imported the other way round, SMOTE gives other rows (REPRODUCIBILITY.md).
from artemis_triage.training import augment, data, experiments, joint, ktas, mlp, nhamcs, reproducible  # noqa: F401
from artemis_triage.training.paths import models_dir, reports_dir

import torch  # after the training modules, see above

# isort: on


def digest(net: "torch.nn.Module") -> str:
    h = hashlib.sha256()
    for name, value in net.state_dict().items():
        h.update(name.encode())
        h.update(value.detach().numpy().tobytes())
    return h.hexdigest()[:16]


def _env() -> dict[str, object]:
    env = reproducible.build_environment()
    keys = ("torch_cpu_capability", "mkl_dispatch", "mkl_cpu_type", "gemm_fingerprint")
    return {k: env[k] for k in keys}


def fold_rows(repeat: int, fold: int):  # type: ignore[no-untyped-def]
    split, k = data.by_year(nhamcs.load()), ktas.load()
    folds = {(f.repeat, f.fold): f for f in data.ktas_folds(data.labels(k))}
    f = folds[(repeat, fold)]
    return split, *data.inner_split(k.iloc[f.train], seed=f.repeat * 100 + f.fold)


def encoded(split, k_train, k_val):  # type: ignore[no-untyped-def]
    import pandas as pd

    train = pd.concat([split.train, k_train], ignore_index=True)
    val = pd.concat([split.validation, k_val], ignore_index=True)
    _, (x, x_val) = data.fit_encode(train, val)
    y, y_val = data.labels(train), data.labels(val)
    sample_w = joint._domain_weights(len(split.train), len(k_train), joint.KTAS_BATCH_SHARE)
    val_w = joint._domain_weights(len(split.validation), len(k_val), 0.5)
    return x, y, x_val, y_val, sample_w, val_w


def teacher(repeat: int, fold: int, seed: int) -> None:
    x, y, x_val, y_val, sample_w, val_w = encoded(*fold_rows(repeat, fold))
    start = time.perf_counter()
    fitted = mlp.train(
        x,
        y,
        x_val,
        y_val,
        replace(mlp.ARTEMIS, seed=seed),
        sample_weight=sample_w,
        class_weight=joint.class_weights(y, sample_w),
        val_weight=val_w,
        desc="teacher",
    )
    recorded = json.loads((reports_dir() / "report.json").read_text())["run"]["ktas_fold_decisions"]
    shipped = next(r for r in recorded if (r["repeat"], r["fold"]) == (repeat, fold))["teacher_best_steps"]
    print(
        json.dumps(
            {
                "unit": f"teacher {repeat}.{fold} seed {seed}",
                **_env(),
                "best_step": fitted.best_step,
                "best_step_1_2_0": shipped[seed],
                "best_score": fitted.best_score,
                "digest": digest(fitted.net),
                "seconds": round(time.perf_counter() - start, 1),
            }
        )
    )


def final() -> None:
    import onnx
    from onnx import numpy_helper

    split, k = data.by_year(nhamcs.load()), ktas.load()
    k_train, k_val = data.inner_split(k, seed=data.SEED)
    start = time.perf_counter()
    model = joint.fit(split.train, split.validation, k_train, k_val, desc="final")
    meta = json.loads((models_dir() / "model.json").read_text())
    # REF_ONNX: compare with another build's file instead of the shipped one (e.g. a re-run's)
    ref = os.environ.get("REF_ONNX", str(models_dir() / "model.onnx"))
    shipped = {t.name: numpy_helper.to_array(t) for t in onnx.load(ref).graph.initializer}
    ours = {f"net.{n}": v.numpy() for n, v in model.network.state_dict().items()}
    per_member = [0.0] * len(joint.ENSEMBLE_SEEDS)
    exact = True
    for name, value in ours.items():
        a, b = value, shipped[name]
        exact &= bool(np.array_equal(a, b))
        member = int(name.split(".")[2])
        per_member[member] = max(per_member[member], float(np.abs(a - b).max()))
    v = meta["decision"]["validation"]
    print(
        json.dumps(
            {
                "unit": "final",
                **_env(),
                "teacher_best_steps": model.validation["teacher_best_steps"],
                "teacher_best_steps_1_2_0": v["teacher_best_steps"],
                "teacher_gb_rounds": model.validation["teacher_gb_rounds"],
                "teacher_gb_rounds_1_2_0": v["teacher_gb_rounds"],
                "best_steps": model.validation["best_steps"],
                "best_steps_1_2_0": v["best_steps"],
                "temperature": model.temperature,
                "temperature_1_2_0": meta["calibration"]["temperature"],
                "compared_with": ref,
                "weights_identical": exact,
                "max_abs_weight_diff_per_net": per_member,
                "student_digests": [digest(m) for m in model.network.members],
                "seconds": round(time.perf_counter() - start, 1),
            }
        )
    )


def smote() -> None:
    """``experiments.nhamcs_honest``'s SMOTE rows: Gaussian NB's ECE on NHAMCS 2020 (exact float in
    reports/triage/report.json) and the paper MLP's best step (``run.best_step`` there)."""
    import pandas as pd

    from artemis_triage.training import baselines, metrics

    split = data.by_year(nhamcs.load())
    train_val = pd.concat([split.train, split.validation], ignore_index=True)
    _, (x_tv, x_test) = data.fit_encode(train_val, split.test)
    xs, ys = data.smote(x_tv, data.labels(train_val))
    nb = baselines.fit_predict_proba("gaussian_nb", xs, ys, x_test)
    report = json.loads((reports_dir() / "report.json").read_text())
    _, (x_tr, x_val, _x_te) = data.fit_encode(split.train, split.validation, split.test)
    fitted = experiments.paper_mlp(
        x_tr, data.labels(split.train), x_val, data.labels(split.validation), "paper MLP"
    )
    env = reproducible.build_environment()
    print(
        json.dumps(
            {
                "unit": "smote",
                **_env(),
                "cpus_available": env["cpus_available"],
                "blas": [(b["kernels"], b["threads"]) for b in env["blas"]],
                "nb_ece": metrics.expected_calibration_error(nb, data.labels(split.test)),
                "nb_ece_1_2_0": report["results"]["nhamcs_2020"]["gaussian_nb"]["argmax"]["ece"],
                "paper_mlp_best_step": fitted.best_step,
                "paper_mlp_best_step_1_2_0": report["run"]["best_step"]["nhamcs/paper_mlp"],
            }
        )
    )


if __name__ == "__main__":
    if sys.argv[1] == "teacher":
        teacher(*(int(a) for a in sys.argv[2:5]))
    elif sys.argv[1] == "smote":
        smote()
    else:
        final()
