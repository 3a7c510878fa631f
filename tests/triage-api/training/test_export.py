"""ONNX export: onnxruntime gives the PyTorch model's output on real rows; the committed model is whole."""

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import onnx
import onnxruntime as ort
import pandas as pd
import pytest
import torch

from artemis_triage import features
from artemis_triage.training import data, decision, export, joint, mlp
from artemis_triage.training.paths import models_dir, sha256_of


@pytest.fixture(scope="module")
def rows(ktas_frame: pd.DataFrame, nhamcs_2020: pd.DataFrame) -> pd.DataFrame:
    return pd.concat([ktas_frame, nhamcs_2020.head(2000)], ignore_index=True)


def small_model(rows: pd.DataFrame) -> joint.JointModel:
    torch.manual_seed(0)
    spec, (x,) = data.fit_encode(rows)
    config = mlp.MlpConfig(steps=100, eval_every=50)
    nets = [
        mlp.train(x, data.labels(rows), x[:200], data.labels(rows)[:200], replace(config, seed=s)).net
        for s in (0, 1)
    ]
    bias = np.array([0.3, -0.1, 0.0, 0.2, -0.4])
    return joint.JointModel(spec, mlp.Ensemble(nets), 1.7, bias, decision.Decision(0.3, 0.2), {})


def test_onnx_equals_pytorch_on_real_rows(tmp_path: Path, rows: pd.DataFrame) -> None:
    model = small_model(rows)
    path = tmp_path / "model.onnx"
    export.write_onnx(model, path)
    x = data.encode(rows, model.spec)
    with torch.no_grad():
        expected = export.calibrated_module(model)(torch.from_numpy(x)).numpy()
    session = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])
    got = session.run([export.OUTPUT], {export.INPUT: x})[0]
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-6)
    np.testing.assert_allclose(got, model.proba(rows), rtol=0, atol=1e-5)  # = the training-side path
    assert onnx.load(str(path)).opset_import[0].version >= 17
    assert not list(tmp_path.glob("*.data"))  # single file, no external weights


def test_committed_model_is_consistent(rows: pd.DataFrame) -> None:
    meta = json.loads((models_dir() / "model.json").read_text())
    path = models_dir() / meta["onnx"]["file"]
    assert sha256_of(path) == meta["onnx"]["sha256"]
    spec = meta["preprocessing"]
    assert spec["feature_names"] == features.feature_names(spec)
    assert meta["onnx"]["n_features"] == len(spec["feature_names"])
    session = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])
    proba = session.run([meta["onnx"]["output"]], {meta["onnx"]["input"]: data.encode(rows, spec)})[0]
    np.testing.assert_allclose(proba.sum(axis=1), 1.0, atol=1e-5)
    levels = features.decide(proba, meta["decision"])
    assert set(np.unique(levels)) <= {1, 2, 3, 4, 5} and len(np.unique(levels)) >= 3
    assert set(meta["training"]["data_sha256"]) >= {"ktas/data_utf8.csv", "nhamcs_ed/ed2020_sas.zip"}


def test_model_json_records_the_build_environment(
    tmp_path: Path, rows: pd.DataFrame, monkeypatch: pytest.MonkeyPatch
) -> None:
    """What a build ran with goes into model.json (training.build_environment), and serving still reads it."""
    from artemis_triage.model.metadata import ModelMetadata
    from artemis_triage.training import ktas, nhamcs

    monkeypatch.setattr(nhamcs, "data_files", lambda: {})  # the data hashes are not under test here
    monkeypatch.setattr(ktas, "data_files", lambda: {})
    model = small_model(rows)
    path = tmp_path / "model.onnx"
    export.write_onnx(model, path)
    meta = export.metadata(model, path, {})
    env = meta["training"]["build_environment"]
    assert {"python", "packages", "cpu", "torch_cpu_capability", "mkl_cpu_type", "gemm_fingerprint"} <= set(
        env
    )
    ModelMetadata.model_validate(json.loads(json.dumps(meta, default=export._json_default)))
