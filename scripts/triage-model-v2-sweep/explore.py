"""Validation-only comparison of joint-recipe variants (NHAMCS 2019 + KTAS inner validation parts)."""
import json, sys, time
import numpy as np, pandas as pd
from artemis_triage import features
from artemis_triage.training import data, decision, joint, ktas, metrics, mlp, nhamcs

name = sys.argv[1]
cfg = json.loads(sys.argv[2]) if len(sys.argv) > 2 else {}
if "min_token_rows" in cfg:
    features.MIN_TOKEN_ROWS = cfg["min_token_rows"]  # joint reads features.MIN_TOKEN_ROWS at call
if "vocab" in cfg:
    sys.path.insert(0, "/tmp/x"); import vocab_patch; vocab_patch.install(*cfg["vocab"])
for key in ("KTAS_BATCH_SHARE",):
    if key in cfg:
        setattr(joint, key, cfg[key])
if "mlp" in cfg:
    from dataclasses import replace
    mlp.ARTEMIS = replace(mlp.ARTEMIS, **cfg["mlp"])
if "seeds" in cfg:
    joint.ENSEMBLE_SEEDS = tuple(range(cfg["seeds"]))

if cfg.get("ktas_words_off"):
    _orig_fe, _orig_members, _state = data.fit_encode, joint._members, {}
    def fit_encode(*a, **kw):
        spec, xs = _orig_fe(*a, **kw); _state["spec"] = spec; return spec, xs
    def members(x, y, x_val, y_val, sample_w, val_w, desc):
        names = _state["spec"]["feature_names"]
        words = np.array([n.startswith("word_") for n in names])
        ktas_rows = x[:, names.index("missing_mental_status")] == 0
        x = x.copy(); x[np.ix_(ktas_rows, words)] = 0.0
        return _orig_members(x, y, x_val, y_val, sample_w, val_w, desc)
    data.fit_encode, joint._members = fit_encode, members
nh = nhamcs.load(); k = ktas.load(); split = data.by_year(nh)
y = data.labels(k)
nh_rows, kv_y, kv_p, kv_dec = [], [], [], []
start = time.time()
for fold in data.ktas_folds(y):
    if fold.repeat > 0:
        break
    k_train, k_val = data.inner_split(k.iloc[fold.train], seed=fold.repeat * 100 + fold.fold)
    model = joint.fit(split.train, split.validation, k_train, k_val, desc=f"{name} fold {fold.fold}")
    p_nh = model.proba(split.validation)
    yv = data.labels(split.validation)
    s = metrics.summary(yv, p_nh.argmax(1) + 1, p_nh)
    nh_rows.append({"macro_f1": s["macro_f1"], "kappa": s["quadratic_kappa"], "acc": s["accuracy"], "ece": s["ece"]})
    pk = model.proba(k_val)
    kv_y.append(data.labels(k_val)); kv_p.append(pk); kv_dec.append(decision.decide(pk, model.decision))
ky, kp, kd = np.concatenate(kv_y), np.concatenate(kv_p), np.concatenate(kv_dec)
ks = metrics.summary(ky, kp.argmax(1) + 1, kp)
kr = decision.rates(ky, kd)
out = {
    "name": name, "cfg": cfg, "n_features": len(model.spec["feature_names"]), "seconds": round(time.time() - start),
    "nh2019": {k2: round(float(np.mean([r[k2] for r in nh_rows])), 4) for k2 in nh_rows[0]},
    "ktas_val": {"macro_f1": round(ks["macro_f1"], 4), "kappa": round(ks["quadratic_kappa"], 4), "acc": round(ks["accuracy"], 4), "ece": round(ks["ece"], 4)},
    "ktas_val_decision_insample": {k2: round(v, 4) for k2, v in kr.items()},
}
print(json.dumps(out))
with open("/tmp/x/results.jsonl", "a") as f:
    f.write(json.dumps(out) + "\n")
