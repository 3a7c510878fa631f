"""The run store: every prediction ``make train`` made, so ``make evaluate`` can score them.

Arrays go to one ``.npz`` file, keyed ``dataset/model/field``; run facts (timings, chosen
thresholds, best steps) to a JSON file beside it. Both live in the cache folder, never in git.
"""

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from artemis_triage.training.arrays import Array
from artemis_triage.training.paths import cache_dir


def run_dir() -> Path:
    path = cache_dir() / "triage-run"
    path.mkdir(parents=True, exist_ok=True)
    return path


@dataclass
class Store:
    arrays: dict[str, Array] = field(default_factory=dict)
    facts: dict[str, Any] = field(default_factory=dict)

    def put(self, dataset: str, model: str, **arrays: Array) -> None:
        for name, value in arrays.items():
            self.arrays[f"{dataset}/{model}/{name}"] = np.asarray(value)

    def get(self, dataset: str, model: str, name: str) -> Array:
        return self.arrays[f"{dataset}/{model}/{name}"]

    def has(self, dataset: str, model: str, name: str) -> bool:
        return f"{dataset}/{model}/{name}" in self.arrays

    def models(self, dataset: str) -> list[str]:
        seen = dict.fromkeys(k.split("/")[1] for k in self.arrays if k.startswith(f"{dataset}/"))
        return [m for m in seen if m != "_truth"]

    def save(self, where: Path | None = None) -> Path:
        where = where or run_dir()
        np.savez_compressed(where / "predictions.npz", **self.arrays)
        (where / "run.json").write_text(json.dumps(self.facts, indent=2, default=float))
        return where

    @classmethod
    def load(cls, where: Path | None = None) -> "Store":
        where = where or run_dir()
        with np.load(where / "predictions.npz") as npz:
            arrays = {k: npz[k] for k in npz.files}
        return cls(arrays, json.loads((where / "run.json").read_text()))
