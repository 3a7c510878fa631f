"""Write the shipped model: ONNX graph, metadata JSON and model card, under services/triage-api/models.

The ONNX graph maps the feature vector (``features.encode``) to calibrated level probabilities
(temperature and bias are inside the graph). The decision thresholds, the preprocessing spec and
everything needed to audit the model (data sha256s, training commit, headline metrics) go to
``model.json``.
"""

import json
import subprocess
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import torch

from artemis_triage.training import joint, ktas, mlp, nhamcs, reproducible
from artemis_triage.training.paths import REPO_ROOT, models_dir, sha256_of

OPSET = 18
MODEL_NAME = "artemis-triage-joint-mlp"
MODEL_VERSION = "1.2.0"
INPUT, OUTPUT = "features", "probabilities"


def calibrated_module(model: joint.JointModel) -> mlp.Calibrated:
    module = mlp.Calibrated(model.network, model.temperature, model.bias)
    module.eval()
    return module


def write_onnx(model: joint.JointModel, path: Path) -> None:
    module = calibrated_module(model)
    example = torch.zeros(2, len(model.spec["feature_names"]))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the exporter's deprecation chatter, not our problem
        # The TorchScript exporter: one self-contained file, and ~1 s where the dynamo exporter
        # takes 15-25 s on these machines for a graph this small.
        torch.onnx.export(
            module,
            (example,),
            str(path),
            dynamo=False,
            opset_version=OPSET,
            input_names=[INPUT],
            output_names=[OUTPUT],
            dynamic_axes={INPUT: {0: "batch"}, OUTPUT: {0: "batch"}},
        )


def git_commit() -> dict[str, Any]:
    def git(*args: str) -> str:
        return subprocess.run(["git", *args], cwd=REPO_ROOT, capture_output=True, text=True).stdout.strip()

    dirty = git("status", "--porcelain", "--", "services/triage-api/artemis_triage", "shared")
    return {"commit": git("rev-parse", "HEAD"), "code_dirty": bool(dirty)}


def metadata(model: joint.JointModel, onnx_path: Path, metrics: dict[str, Any]) -> dict[str, Any]:
    return {
        "name": MODEL_NAME,
        "version": MODEL_VERSION,
        "classes": [1, 2, 3, 4, 5],
        "onnx": {
            "file": onnx_path.name,
            "sha256": sha256_of(onnx_path),
            "opset": OPSET,
            "input": INPUT,
            "output": OUTPUT,
            "n_features": len(model.spec["feature_names"]),
            "output_is": "calibrated probabilities of levels 1..5 (columns in 'classes' order)",
        },
        "preprocessing": model.spec,
        "calibration": {"temperature": model.temperature, "bias": model.bias.tolist(), "inside_onnx": True},
        "decision": {
            **model.decision.to_json(),
            "rule": "artemis_triage.features.decide: least urgent level k with "
            "P(level < k) <= alpha; if P(level <= 2) >= critical, level <= 2",
            "chosen_on": "KTAS validation part of the training data",
            "validation": model.validation,
        },
        "inputs_not_used": {
            "arrived_by_ambulance": "not in TriageRequest; every robot-found victim would carry the "
            "same value, so it cannot inform the model (ablation in the report)",
            "ambulatory": "no training data set records it; triage-api's rules may use it",
        },
        "training": {
            **git_commit(),
            # What it was built with: a rebuild agrees bit for bit only where this matches
            # (reports/triage/REPRODUCIBILITY.md). model.json's reader ignores it (metadata.py).
            "build_environment": reproducible.build_environment(),
            "mlp": mlp.ARTEMIS.__dict__,
            "ktas_batch_share": joint.KTAS_BATCH_SHARE,
            "ensemble_seeds": list(joint.ENSEMBLE_SEEDS),
            "distillation": {
                "soft_share": joint.DISTILL_SOFT_SHARE,
                "teacher": "blend of the same five-MLP recipe trained on the hard labels and a "
                "HistGradientBoostingClassifier (mean log-probabilities, MLP weight "
                f"{joint.BLEND_MLP_WEIGHT}); fitted at training time only, not in model.onnx",
                "teacher_gradient_boosting": {
                    **joint.GB_PARAMS,
                    "max_rounds": joint.GB_MAX_ROUNDS,
                    "patience": joint.GB_PATIENCE,
                    "rounds": model.validation.get("teacher_gb_rounds"),
                },
            },
            "data_sha256": {**nhamcs.data_files(), **ktas.data_files()},
            "splits": {
                "train": "NHAMCS 2016-2018 + 80% of KTAS (stratified, seed 0)",
                "validation": "NHAMCS 2019 + the other 20% of KTAS",
                "test": "NHAMCS 2020 (never used in fitting or selection); KTAS "
                "scored out-of-fold with the same recipe",
            },
        },
        "metrics": metrics,
    }


def export(model: joint.JointModel, metrics: dict[str, Any]) -> Path:
    out = models_dir()
    out.mkdir(parents=True, exist_ok=True)
    onnx_path = out / "model.onnx"
    write_onnx(model, onnx_path)
    meta = metadata(model, onnx_path, metrics)
    (out / "model.json").write_text(json.dumps(meta, indent=2, default=_json_default) + "\n")
    (out / "MODEL_CARD.md").write_text(model_card(meta))
    return onnx_path


def _json_default(value: object) -> object:
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"not JSON serialisable: {type(value)}")


def _rates(m: dict[str, Any]) -> str:
    parts = [f"exact {100 * m['accuracy']:.1f}%"]
    if "macro_f1" in m:
        parts += [f"macro-F1 {m['macro_f1']:.3f}", f"quadratic kappa {m['quadratic_kappa']:.3f}"]
    parts += [
        f"under-triage {100 * m['under_triage']:.1f}%",
        f"over-triage {100 * m['over_triage']:.1f}%",
        f"levels-1-2 recall {100 * m['recall_levels_1_2']:.1f}%",
    ]
    if "ece" in m:
        parts.append(f"ECE {m['ece']:.3f}")
    return ", ".join(parts)


def model_card(meta: dict[str, Any]) -> str:
    m, d = meta["metrics"], meta["decision"]
    return CARD.format(
        name=meta["name"],
        version=meta["version"],
        commit=meta["training"]["commit"][:12],
        n_features=meta["onnx"]["n_features"],
        n_categories=len(meta["preprocessing"]["complaint_categories"]),
        alpha=d["alpha"],
        critical=d["critical"],
        nh_argmax=_rates(m["nhamcs_2020"]["argmax"]),
        nh_decision=_rates(m["nhamcs_2020"]["decision"]),
        kt_argmax=_rates(m["ktas_oof"]["argmax"]),
        kt_decision=_rates(m["ktas_oof"]["decision"]),
        nh_served=_rates(m["nhamcs_2020"]["served"]),
        kt_served=_rates(m["ktas_oof"]["served"]),
    )


CARD = """\
# Model card: {name} {version}

Generated by `make train` (`artemis_triage.training.export`) at commit `{commit}`; the full
evaluation is in `reports/triage/README.md`.

## What it is
Five copies of the seed paper's multi-layer perceptron (4 hidden layers x 50 ReLU, softmax over
levels 1-5), trained from seeds 0-4 and averaged as logits, followed by a temperature and a
per-level bias (calibration). Since 1.1.0 the five nets are distilled, and since 1.2.0 their whole
training loss is the cross-entropy to the probabilities of a teacher (the same five-MLP recipe
averaged with gradient boosting) that exists at training time only (1.1.0: half of it, the rest
the hard labels); the graph and its cost are those of 1.0.0.
One ONNX graph, `model.onnx`, opset 18: input `features`
(n x {n_features} float32, built by `artemis_triage.features.encode` from `model.json`'s
`preprocessing`), output `probabilities` (n x 5, calibrated). The acuity level is
`features.decide(probabilities, model.json["decision"])`: the least urgent level k with
P(level < k) <= alpha = {alpha}, capped at level 2 when P(level <= 2) >= {critical}. triage-api
then applies its ESI safety floors (`artemis_triage.rules`), which can only make the level more
urgent. alpha and the guard are chosen for the model's level alone, so that it is safe where a
vital sign was not measured and no floor can fire; the served acuity over-triages more (below).
A request without an age is also read at age 90, and the more urgent level of the two is served
(rule `age_unknown_read_as_old`): the model's urgency rises with age, so a missing age must not be
the milder reading. Both datasets always carry an age, so none of the figures below involve it.

## Data
* NHAMCS ED public-use files (CDC/NCHS), survey years 2016-2018 for training, 2019 for validation;
  2020 is the untouched test year. Label: the ED's own triage level `IMMEDR`.
* KTAS records of two Korean EDs (Moon et al., PLOS ONE 2019): 80% for training, 20% for validation;
  label `KTAS_expert` (expert panel). Evaluated out-of-fold with the same recipe.
* Files are read in place; their sha256s are in `model.json` (`training.data_sha256`).

## Inputs (all optional; exactly the `TriageRequest` fields)
Age, heart rate, respiratory rate, SpO2, systolic and diastolic blood pressure, temperature, pain
0-10, AVPU mental status, injury, sex, and the chief complaint (free text, mapped to one of
{n_categories} categories by `artemis_shared.complaints`). Missing values are imputed with training
medians and flagged. `ambulatory` and arrival by ambulance are not used (see `model.json`,
`inputs_not_used`).

## Performance (measured; see the report for every model, per level and per site)
* NHAMCS 2020, most likely level: {nh_argmax}.
* NHAMCS 2020, shipped decision: {nh_decision}.
* KTAS out-of-fold, most likely level: {kt_argmax}.
* KTAS out-of-fold, shipped decision: {kt_decision}.
* NHAMCS 2020, served (decision, then the ESI floors): {nh_served}.
* KTAS out-of-fold, served (decision, then the ESI floors): {kt_served}.
* The KTAS triage nurses on the same rows: exact 85.3%, under-triage 10.3%, over-triage 4.3%.

## Intended use
A first, provisional acuity for a victim found by a robot at a mass-casualty incident, shown to
responders next to the vitals and the complaint it came from, so scarce responders can decide whom
to reach first. Responders confirm or override it; it is never the only triage.

## Limits
* Not validated at any mass-casualty incident: both data sets are emergency-department visits, with
  vitals taken by staff, not by a robot's sensors.
* Far below the nurses on KTAS. Under-triage of levels 1-2 still happens (see the recall above):
  hard rules in triage-api (START / JumpSTART: apnoea, no pulse, unresponsive, respiratory rate > 30)
  must override the model, and its inputs were never arrest-range (they are clipped).
* KTAS is adults only; children are represented only by NHAMCS, where AVPU is never recorded.
* NHAMCS labels are hospital triage decisions, not expert re-triage; 2020 is a COVID year.
* Probabilities are calibrated on the validation mix (NHAMCS 2019 and KTAS weighted equally); on
  another population they may not be.
"""
