"""Validation-only comparison: knowledge distillation of the MLP + gradient-boosting blend into the
shipped architecture (five 4x50 MLPs), against the shipped recipe and the blend itself
(NHAMCS 2019 + KTAS inner validation parts).

    python explore_distill.py REPEAT        # REPEAT 0 = decision, 1 = confirmation
                                            # 2, 3: the fresh student_soft comparison (README)

Per fold of the given KTAS repeat, on the encoded rows and weights of joint.fit (NHAMCS 2016-2018 +
the KTAS training part, KTAS 20% of the weight, square-root class weights):

* ``base_mlp``: the shipped recipe, ``joint._members`` (five ``mlp.ARTEMIS`` nets, seeds 0-4).
* ``blend_gb_b`` (the teacher): 0.5 log-softmax(base_mlp logits) + 0.5 log-softmax(GB raw scores),
  GB = setting ``gb_b`` of ``explore_gb.py`` (lr 0.05, 15 leaves, 50 rows a leaf, L2 1.0, <= 1000
  rounds), stopped by scikit-learn's early stopping on the validation log-loss (patience 100,
  tol 0) and cut to its best round, exactly as the 2.0.0 patch's ``joint.fit_boosting`` does.
* ``student``: the same five nets, same seeds, same batches (same weighted sampling), same config
  (``mlp.ARTEMIS``: Adamax lr 0.002, 256 rows, <= 3000 steps, patience 600, checkpoint on the
  validation log-loss against the hard labels) but the loss is
  ``0.5 * soft CE(teacher) + 0.5 * class-weighted CE(hard label)``; the teacher distribution is
  softmax of the uncalibrated blend (temperature 1) on the training rows (the teacher was fitted on
  them). The soft term is a plain mean over the batch (the teacher already learnt the class
  weighting); the hard term is ``nn.CrossEntropyLoss(weight=class_weights)`` as in ``mlp.train``.
* ``student_soft`` (secondary, reported only, not a ship candidate): the same with soft share 1.0.

Every variant is then calibrated (temperature + bias on the validation rows) and given decision
thresholds on the KTAS validation part, exactly like joint.fit. Scored on NHAMCS 2019 and the
pooled KTAS validation parts only: never the out-of-fold test rows, never NHAMCS 2020. Per-fold
arrays are cached in $DSX (default /tmp/distill); results append to $DSX/results.jsonl.
"""

import copy
import json
import os
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import torch
from sklearn.ensemble import HistGradientBoostingClassifier
from sklearn.model_selection import RepeatedStratifiedKFold
from threadpoolctl import threadpool_limits
from torch import nn
from tqdm import tqdm

from artemis_triage.training import calibration, data, decision, joint, ktas, metrics, mlp, nhamcs

OUT = Path(os.environ.get("DSX", "/tmp/distill"))
OUT.mkdir(parents=True, exist_ok=True)
GB_B = dict(learning_rate=0.05, max_leaf_nodes=15, min_samples_leaf=50, l2_regularization=1.0)
GB_MAX_ROUNDS = 1000
GB_PATIENCE = 100
BLEND_W = 0.5  # the teacher's MLP share, as in explore_gb.py
SOFT_SHARE = 0.5  # the student's soft-target share of the loss: fixed in advance, not tuned
STUDENTS = {"student": SOFT_SHARE, "student_soft": 1.0}


def log_softmax(z: np.ndarray) -> np.ndarray:
    z = z - z.max(axis=1, keepdims=True)
    return z - np.log(np.exp(z).sum(axis=1, keepdims=True))


def fit_boosting(x, y, x_val, y_val, sample_w, val_w):
    """The 2.0.0 patch's joint.fit_boosting, with patience 100."""
    weights = sample_w * joint.class_weights(y, sample_w)[y - 1]
    weights = weights / weights.mean()  # min_hessian_to_split is absolute: weights of mean 1
    model = HistGradientBoostingClassifier(
        **GB_B,
        max_iter=GB_MAX_ROUNDS,
        early_stopping=True,
        scoring="loss",
        n_iter_no_change=GB_PATIENCE,
        tol=0.0,
        validation_fraction=None,
        random_state=0,
    )
    with threadpool_limits(1):
        model.fit(x, y, sample_weight=weights, X_val=x_val, y_val=y_val, sample_weight_val=val_w)
    best = int(np.argmax(model.validation_score_[1:])) + 1
    model._predictors = model._predictors[:best]
    return model, best, len(model.validation_score_) - 1


def gb_scores(model, x):
    with threadpool_limits(1):
        return np.asarray(model.decision_function(x), dtype=np.float64)


def train_student(x, y, x_val, y_val, teacher_p, soft_share, config, sample_w, class_w, val_w, desc):
    """mlp.train line for line, with the loss mixed with the soft cross-entropy to the teacher."""
    torch.manual_seed(config.seed)
    net = mlp.build(x.shape[1], config)
    optimiser = torch.optim.Adamax(
        net.parameters(), lr=config.lr, weight_decay=config.weight_decay, foreach=False
    )
    loss_fn = nn.CrossEntropyLoss(weight=torch.tensor(class_w, dtype=torch.float32))
    xt, yt = torch.from_numpy(x.astype(np.float32)), torch.from_numpy(y.astype(np.int64) - 1)
    pt = torch.from_numpy(teacher_p.astype(np.float32))
    xv, yv = torch.from_numpy(x_val.astype(np.float32)), torch.from_numpy(y_val.astype(np.int64) - 1)
    wv = torch.tensor(val_w, dtype=torch.float32)
    best = mlp.Fitted(net, 0, -np.inf)
    best_state = copy.deepcopy(net.state_dict())
    batches = torch.from_numpy(mlp._batches(len(xt), config, sample_w))
    for step, idx in enumerate(tqdm(batches, desc=desc, leave=False, mininterval=1.0), 1):
        optimiser.zero_grad()
        z = net(xt[idx])
        soft = -(pt[idx] * torch.log_softmax(z, dim=1)).sum(dim=1).mean()
        loss = soft if soft_share == 1.0 else soft_share * soft + (1 - soft_share) * loss_fn(z, yt[idx])
        loss.backward()
        optimiser.step()
        if step % config.eval_every == 0:
            with torch.no_grad():
                score = mlp._score(net(xv), yv, wv, config.select_on)
            if score > best.best_score:
                best.best_score, best.best_step = score, step
                best_state = copy.deepcopy(net.state_dict())
            elif config.patience is not None and step - best.best_step >= config.patience:
                break
    net.load_state_dict(best_state)
    net.eval()
    return best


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
    tag = f"r{fold.repeat}f{fold.fold}"
    t = time.time()
    net, steps = joint._members(x, y, x_val, y_val, sample_w, val_w, f"mlp {tag}")
    out["mlp"] = mlp.logits(net, x_val)
    mlp_train = mlp.logits(net, x)
    out["steps_mlp"] = np.array(steps)
    out["sec_mlp"] = np.array(time.time() - t)
    t = time.time()
    gb, best, grown = fit_boosting(x, y, x_val, y_val, sample_w, val_w)
    out["gb"] = gb_scores(gb, x_val)
    teacher_train = BLEND_W * log_softmax(mlp_train) + (1 - BLEND_W) * log_softmax(gb_scores(gb, x))
    teacher_p = np.exp(log_softmax(teacher_train))
    out["iters_gb"], out["grown_gb"] = np.array(best), np.array(grown)
    out["sec_gb"] = np.array(time.time() - t)
    print(tag, "gb best round", best, "of", grown, f"{time.time() - t:.0f} s", flush=True)
    class_w = joint.class_weights(y, sample_w)
    for name, share in STUDENTS.items():
        t = time.time()
        nets, st = [], []
        for seed in joint.ENSEMBLE_SEEDS:
            config = replace(mlp.ARTEMIS, seed=seed)
            fitted = train_student(
                x,
                y,
                x_val,
                y_val,
                teacher_p,
                share,
                config,
                sample_w,
                class_w,
                val_w,
                f"{name} {tag} #{seed}",
            )
            nets.append(fitted.net)
            st.append(fitted.best_step)
        ens = mlp.Ensemble(nets)
        ens.eval()
        out[name] = mlp.logits(ens, x_val)
        out[f"steps_{name}"] = np.array(st)
        out[f"sec_{name}"] = np.array(time.time() - t)
        print(tag, name, "steps", st, f"{time.time() - t:.0f} s", flush=True)
    np.savez(path, **out)
    return out


def ktas_folds(y: np.ndarray, repeat: int) -> list[data.Fold]:
    """The folds of one KTAS repeat. Repeats 0-1 are data.ktas_folds' (make train's outer folds);
    later repeats continue the same RepeatedStratifiedKFold (same random_state, more repeats):
    scikit-learn draws the repeats one after another from one RandomState, so the first
    KTAS_REPEATS are unchanged (asserted)."""
    n = max(repeat + 1, data.KTAS_REPEATS)
    splitter = RepeatedStratifiedKFold(n_splits=data.KTAS_FOLDS, n_repeats=n, random_state=data.SEED)
    folds = [
        data.Fold(i // data.KTAS_FOLDS, i % data.KTAS_FOLDS, train, test)
        for i, (train, test) in enumerate(splitter.split(np.zeros(len(y)), y))
    ]
    for old, new in zip(data.ktas_folds(y), folds, strict=False):
        assert (old.repeat, old.fold) == (new.repeat, new.fold)
        assert np.array_equal(old.train, new.train) and np.array_equal(old.test, new.test)
    return [f for f in folds if f.repeat == repeat]


def variants(a: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    return {
        "base_mlp": a["mlp"],
        "blend_gb_b": BLEND_W * log_softmax(a["mlp"]) + (1 - BLEND_W) * log_softmax(a["gb"]),
        **{name: a[name] for name in STUDENTS},
    }


def main() -> None:
    repeat = int(sys.argv[1])
    nh, k = nhamcs.load(), ktas.load()
    split = data.by_year(nh)
    folds = ktas_folds(data.labels(k), repeat)
    per = {}
    info = {"gb_best_rounds": [], "gb_grown_rounds": [], "steps": {}, "sec": {}}
    for fold in folds:
        a = fold_arrays(split, k, fold)
        info["gb_best_rounds"].append(int(a["iters_gb"]))
        info["gb_grown_rounds"].append(int(a["grown_gb"]))
        for name in ("mlp", *STUDENTS):
            info["steps"].setdefault(name, []).append([int(s) for s in a[f"steps_{name}"]])
        for key in ("mlp", "gb", *STUDENTS):
            info["sec"].setdefault(key, []).append(round(float(a[f"sec_{key}"])))
        n_nh, y_val, val_w = int(a["n_nh"]), a["y_val"], a["val_w"]
        v = variants(a)
        teacher_lp = log_softmax(v["blend_gb_b"])
        for name, z in v.items():
            t, b = calibration.fit(z, y_val, val_w)
            p = calibration.apply(z, t, b)
            p_nh, p_k, y_k = p[:n_nh], p[n_nh:], y_val[n_nh:]
            chosen = decision.choose(p_k, y_k, joint.MAX_UNDER_TRIAGE, joint.MAX_OVER_TRIAGE)
            s = metrics.summary(y_val[:n_nh], p_nh.argmax(1) + 1, p_nh)
            # uncalibrated KL(teacher || variant) on the validation rows: how close the mimicry is
            lp = log_softmax(z)
            kl = (np.exp(teacher_lp) * (teacher_lp - lp)).sum(1)
            d = per.setdefault(name, {"nh": [], "ky": [], "kp": [], "kd": [], "kl_nh": [], "kl_k": []})
            d["nh"].append(
                {
                    "macro_f1": s["macro_f1"],
                    "kappa": s["quadratic_kappa"],
                    "acc": s["accuracy"],
                    "ece": s["ece"],
                }
            )
            d["kl_nh"].append(float(kl[:n_nh].mean()))
            d["kl_k"].append(kl[n_nh:])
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
                "soft_share": STUDENTS.get(name),
                "gb_params": GB_B,
                "gb_patience": GB_PATIENCE,
                "nh2019": {m: round(float(np.mean([r[m] for r in d["nh"]])), 4) for m in d["nh"][0]},
                "ktas_val": {
                    "macro_f1": round(ks["macro_f1"], 4),
                    "kappa": round(ks["quadratic_kappa"], 4),
                    "acc": round(ks["accuracy"], 4),
                    "ece": round(ks["ece"], 4),
                    "n": len(ky),
                },
                "ktas_val_decision_insample": {m: round(v, 4) for m, v in decision.rates(ky, kd).items()},
                "kl_from_teacher_val": {
                    "nh2019": round(float(np.mean(d["kl_nh"])), 4),
                    "ktas_val": round(float(np.concatenate(d["kl_k"]).mean()), 4),
                },
                **info,
            }
            print(json.dumps(row), flush=True)
            f.write(json.dumps(row) + "\n")


if __name__ == "__main__":
    main()
