"""Validation-only comparison: gradient boosting on the joint schema, alone and averaged with the
shipped MLP ensemble, against the shipped recipe (NHAMCS 2019 + KTAS inner validation parts).

    python explore_gb.py REPEAT        # REPEAT 0 = selection, 1 = confirmation

Per fold of the given KTAS repeat: the shipped spec and the shipped 5-seed MLP ensemble
(joint.fit's own code), and HistGradientBoostingClassifier on the same encoded rows with the
same domain weights (KTAS 20% of the weight) times the same square-root class weights, its
number of iterations chosen by the validation log-loss (NHAMCS 2019 and the KTAS validation
part weighted equally, as the MLP checkpoint is). Every variant is then calibrated
(temperature + bias on those validation rows) and given thresholds on the KTAS validation part,
exactly like joint.fit. Scored on NHAMCS 2019 and the pooled KTAS validation parts only: never
the out-of-fold test rows, never NHAMCS 2020. Per-fold arrays are cached in $GBX (default
/tmp/gbx); results append to $GBX/results.jsonl.
"""

import json
import os
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
from sklearn.ensemble import HistGradientBoostingClassifier
from threadpoolctl import threadpool_limits

from artemis_triage.training import calibration, data, decision, joint, ktas, metrics, mlp, nhamcs

OUT = Path(os.environ.get("GBX", "/tmp/gbx"))
OUT.mkdir(parents=True, exist_ok=True)
GB = {
    # scikit-learn's defaults (lr 0.1, 31 leaves, 20 rows a leaf), up to 500 rounds
    "gb_a": dict(
        learning_rate=0.1, max_leaf_nodes=31, min_samples_leaf=20, l2_regularization=0.0, max_iter=500
    ),
    # slower and more regularised
    "gb_b": dict(
        learning_rate=0.05, max_leaf_nodes=15, min_samples_leaf=50, l2_regularization=1.0, max_iter=1000
    ),
}
BLEND_W = 0.5  # fixed in advance, not tuned


def log_softmax(z: np.ndarray) -> np.ndarray:
    z = z - z.max(axis=1, keepdims=True)
    return z - np.log(np.exp(z).sum(axis=1, keepdims=True))


def wlogloss(raw: np.ndarray, y: np.ndarray, w: np.ndarray) -> float:
    lp = log_softmax(raw)
    return float(-(lp[np.arange(len(y)), y - 1] * w).sum() / w.sum())


def fold_arrays(split, k, fold) -> dict[str, np.ndarray]:
    path = OUT / f"r{fold.repeat}f{fold.fold}.npz"
    if path.exists():
        return dict(np.load(path))
    k_train, k_val = data.inner_split(k.iloc[fold.train], seed=fold.repeat * 100 + fold.fold)
    train = pd.concat([split.train, k_train], ignore_index=True)
    val = pd.concat([split.validation, k_val], ignore_index=True)
    _, (x, x_val) = data.fit_encode(train, val)
    y, y_val = data.labels(train), data.labels(val)
    sample_w = joint._domain_weights(len(split.train), len(k_train), joint.KTAS_BATCH_SHARE)
    val_w = joint._domain_weights(len(split.validation), len(k_val), 0.5)
    out = {"y_val": y_val, "val_w": val_w, "n_nh": np.array(len(split.validation))}
    t = time.time()
    net, _ = joint._members(x, y, x_val, y_val, sample_w, val_w, f"mlp r{fold.repeat}f{fold.fold}")
    out["mlp"] = mlp.logits(net, x_val)
    out["sec_mlp"] = np.array(time.time() - t)
    gb_w = sample_w * joint.class_weights(y, sample_w)[y - 1]
    gb_w = gb_w / gb_w.mean()  # HGB's min_hessian_to_split is absolute: weights of mean 1
    for name, params in GB.items():
        t = time.time()
        model = HistGradientBoostingClassifier(early_stopping=False, random_state=0, **params)
        with threadpool_limits(1):
            model.fit(x, y, sample_weight=gb_w)
            losses, best, best_raw = [], None, None
            for raw in model.staged_decision_function(x_val):
                losses.append(wlogloss(raw, y_val, val_w))
                if best is None or losses[-1] < losses[best]:
                    best, best_raw = len(losses) - 1, raw.copy()
        out[name] = best_raw
        out[f"iters_{name}"] = np.array(best + 1)
        out[f"losses_{name}"] = np.array(losses)
        out[f"sec_{name}"] = np.array(time.time() - t)
        took = f"{time.time() - t:.0f} s"
        print(name, "best iteration", best + 1, "of", params["max_iter"], took, flush=True)
    np.savez(path, **out)
    return out


def variants(a: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    v = {"base_mlp": a["mlp"]}
    for name in GB:
        v[name] = a[name]
        v[f"blend_{name}"] = BLEND_W * log_softmax(a["mlp"]) + (1 - BLEND_W) * log_softmax(a[name])
    return v


def main() -> None:
    repeat = int(sys.argv[1])
    nh, k = nhamcs.load(), ktas.load()
    split = data.by_year(nh)
    folds = [f for f in data.ktas_folds(data.labels(k)) if f.repeat == repeat]
    per = {}  # variant -> lists
    iters = {name: [] for name in GB}
    secs = {}
    for fold in folds:
        a = fold_arrays(split, k, fold)
        for name in GB:
            iters[name].append(int(a[f"iters_{name}"]))
        for key in ("sec_mlp", *[f"sec_{n}" for n in GB]):
            secs.setdefault(key, []).append(round(float(a[key])))
        n_nh, y_val, val_w = int(a["n_nh"]), a["y_val"], a["val_w"]
        for name, z in variants(a).items():
            t, b = calibration.fit(z, y_val, val_w)
            p = calibration.apply(z, t, b)
            p_nh, p_k, y_k = p[:n_nh], p[n_nh:], y_val[n_nh:]
            chosen = decision.choose(p_k, y_k, joint.MAX_UNDER_TRIAGE, joint.MAX_OVER_TRIAGE)
            s = metrics.summary(y_val[:n_nh], p_nh.argmax(1) + 1, p_nh)
            d = per.setdefault(name, {"nh": [], "ky": [], "kp": [], "kd": []})
            d["nh"].append(
                {
                    "macro_f1": s["macro_f1"],
                    "kappa": s["quadratic_kappa"],
                    "acc": s["accuracy"],
                    "ece": s["ece"],
                }
            )
            d["ky"].append(y_k)
            d["kp"].append(p_k)
            d["kd"].append(decision.decide(p_k, chosen))
    with (OUT / "results.jsonl").open("a") as f:
        for name, d in per.items():
            ky, kp, kd = (np.concatenate(d[c]) for c in ("ky", "kp", "kd"))
            ks = metrics.summary(ky, kp.argmax(1) + 1, kp)
            row = {
                "name": name,
                "repeat": repeat,
                "blend_w": BLEND_W if name.startswith("blend") else None,
                "gb_params": GB.get(name.removeprefix("blend_")),
                "gb_best_iters": iters.get(name.removeprefix("blend_")),
                "nh2019": {m: round(float(np.mean([r[m] for r in d["nh"]])), 4) for m in d["nh"][0]},
                "ktas_val": {
                    "macro_f1": round(ks["macro_f1"], 4),
                    "kappa": round(ks["quadratic_kappa"], 4),
                    "acc": round(ks["accuracy"], 4),
                    "ece": round(ks["ece"], 4),
                    "n": len(ky),
                },
                "ktas_val_decision_insample": {m: round(v, 4) for m, v in decision.rates(ky, kd).items()},
                "fit_seconds_per_fold": secs,
            }
            print(json.dumps(row), flush=True)
            f.write(json.dumps(row) + "\n")


if __name__ == "__main__":
    main()
