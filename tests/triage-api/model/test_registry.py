"""Readiness fails cleanly, with the reason, unless a verified model is on disk; never a fake answer."""

import json
import shutil
from pathlib import Path
from typing import Any

import pytest
from fastapi.testclient import TestClient

from artemis_triage import features
from artemis_triage.config import TriageSettings
from artemis_triage.main import create_app
from artemis_triage.model.registry import load_model


def copy_of(model_dir: Path, tmp_path: Path) -> Path:
    return Path(shutil.copytree(model_dir, tmp_path / "model"))


def edit_metadata(folder: Path, **changes: Any) -> None:
    path = folder / "model.json"
    path.write_text(json.dumps(json.loads(path.read_text()) | changes))


def assert_not_ready(folder: Path, *words: str) -> None:
    with TestClient(create_app(TriageSettings(model_dir=folder))) as client:
        ready = client.get("/readyz")
        assert ready.status_code == 503
        assert ready.json()["ready"] is False
        for word in words:
            assert word in ready.json()["model"]
        answer = client.post("/v1/triage", json={"heart_rate_bpm": 80})
        assert answer.status_code == 503  # the hub's "no model" signal, never a guessed acuity
        assert answer.json()["detail"].startswith("model not loaded")
        assert client.get("/v1/model").status_code == 503
        assert client.post("/v1/triage/batch", json={"items": [{"spo2_pct": 95}]}).status_code == 503
        assert "artemis_triage_model_ready 0.0" in client.get("/metrics").text
        assert client.get("/healthz").status_code == 200  # alive, just not ready


def test_a_verified_model_is_ready(model_dir: Path) -> None:
    state = load_model(model_dir)
    assert state.ready and state.reason.startswith("test-fixture-mlp 0.0-test")


@pytest.mark.parametrize("missing", ["model.onnx", "model.json"])
def test_missing_file(model_dir: Path, tmp_path: Path, missing: str) -> None:
    folder = copy_of(model_dir, tmp_path)
    (folder / missing).unlink()
    assert_not_ready(folder, missing, "missing")


def test_empty_folder(tmp_path: Path) -> None:
    assert_not_ready(tmp_path, "model.onnx, model.json missing")


def test_sha256_mismatch(model_dir: Path, tmp_path: Path) -> None:
    folder = copy_of(model_dir, tmp_path)
    with (folder / "model.onnx").open("ab") as handle:
        handle.write(b"\0")  # a truncated or tampered copy no longer matches its metadata
    assert_not_ready(folder, "sha256", "does not match")


def test_a_retrained_model_with_old_metadata_is_refused(
    model_dir: Path, tmp_path: Path, spec: dict, factory: Any
) -> None:
    folder = copy_of(model_dir, tmp_path)
    width = len(spec["feature_names"])
    (folder / "model.onnx").write_bytes(factory.onnx_mlp(factory.random_weights(width, seed=1), width))
    assert_not_ready(folder, "sha256")


def test_corrupt_onnx_with_matching_hash(tmp_path: Path, spec: dict, factory: Any) -> None:
    folder = factory.write_model(tmp_path / "m", b"not an onnx graph", spec)
    assert_not_ready(folder, "onnxruntime could not use")


@pytest.mark.parametrize(
    ("changes", "words"),
    [
        ({"classes": [0, 1, 2, 3, 4]}, ("classes must be",)),
        ({"decision": {"alpha": 1.5, "critical": 1.01}}, ("decision.alpha",)),
        ({"preprocessing": {"version": 1}}, ("preprocessing",)),
        ({"onnx": "x"}, ("onnx",)),
    ],
)
def test_invalid_metadata(model_dir: Path, tmp_path: Path, changes: dict, words: tuple[str, ...]) -> None:
    folder = copy_of(model_dir, tmp_path)
    edit_metadata(folder, **changes)
    assert_not_ready(folder, "not valid model metadata", *words)


def test_feature_list_that_this_code_does_not_build(model_dir: Path, tmp_path: Path, spec: dict) -> None:
    folder = copy_of(model_dir, tmp_path)
    edit_metadata(folder, preprocessing={**spec, "feature_names": spec["feature_names"][::-1]})
    assert_not_ready(folder, "feature_names differ")


@pytest.mark.parametrize(
    ("key", "changed"),
    [
        ("complaint_categories", lambda c: [*c[:-1], "no_such_category"]),
        ("danger_zone", lambda _zone: [[1.0, 1.0, 1.0], [None, 100.0, 20.0]]),
    ],
)
def test_a_vocabulary_this_code_does_not_encode_is_refused(
    model_dir: Path, tmp_path: Path, spec: dict, key: str, changed: Any
) -> None:
    """Feature names are built from the file's own categories: a renamed one slipped through."""
    folder = copy_of(model_dir, tmp_path)
    edited = {**spec, key: changed(spec[key])}
    edit_metadata(folder, preprocessing={**edited, "feature_names": features.feature_names(edited)})
    assert_not_ready(folder, "not valid model metadata", key)


def test_unreadable_metadata(model_dir: Path, tmp_path: Path) -> None:
    folder = copy_of(model_dir, tmp_path)
    (folder / "model.json").write_text("{not json")
    assert_not_ready(folder, "model.json is unreadable")


def test_graph_that_does_not_fit_the_metadata(tmp_path: Path, spec: dict, factory: Any) -> None:
    width = len(spec["feature_names"])
    narrow = factory.onnx_mlp(factory.random_weights(width - 1), width - 1)  # one feature short
    folder = factory.write_model(tmp_path / "m", narrow, spec)
    assert_not_ready(folder, "the graph takes")
    renamed = factory.write_model(
        tmp_path / "r", factory.onnx_mlp(factory.random_weights(width), width), spec
    )
    edit_metadata(renamed, onnx={**json.loads((renamed / "model.json").read_text())["onnx"], "input": "x"})
    assert_not_ready(renamed, "inputs")
