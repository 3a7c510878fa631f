"""Record the oracle bound of ``training/feasibility.py`` for a run store that is not the shipped build's.

``make evaluate`` writes the same section into ``reports/triage/README.md`` from the run store of
the build it reports on. When that store is missing and ``make train`` does not reproduce it bit
for bit, this writes the bound of another run to its own folder, beside how far that run's figures
are from the committed report's, instead of regenerating (and so changing) the whole report.

    PYTHONPATH=shared:services/triage-api ARTEMIS_CACHE_DIR=DIR nice -n 10 .venv/bin/python \\
        scripts/triage-feasibility/record.py OUT_DIR "where the run store came from"
"""

import json
import sys
from pathlib import Path
from typing import Any

from artemis_triage.training import evaluation, markdown
from artemis_triage.training.evaluation import LABELS
from artemis_triage.training.experiments import KT
from artemis_triage.training.paths import reports_dir
from artemis_triage.training.store import Store

KEYS = ("accuracy", "under_triage", "over_triage", "recall_levels_1_2")


def comparison(results: dict[str, Any], committed: dict[str, Any]) -> str:
    """KTAS out-of-fold figures of this run next to the committed report's, model by model."""
    rows = []
    for model, result in results.items():
        for kind in ("argmax", "decision"):
            if kind not in result:
                continue
            before = committed["results"][KT][model][kind]
            rows.append(
                [f"{LABELS.get(model, model)} ({kind})"]
                + [f"{markdown.pct(before[k])} / {markdown.pct(result[kind][k])}" for k in KEYS]
            )
    header = ["model (committed report / this run)", "exact", "under", "over", "recall L1-2"]
    return markdown._table(header, rows)


def main(out: Path, provenance: str) -> None:
    store = Store.load()
    committed = json.loads((reports_dir() / "report.json").read_text())
    results = {m: evaluation.model_result(store, KT, m) for m in committed["results"][KT]}
    bounds = evaluation.feasibility_bounds(store)
    report = {"feasibility": bounds, "results": {KT: results}}
    text = [
        "# Oracle bound on the operating-point goal, on a re-run of `make train` (issue #3)",
        "",
        f"Run store: {provenance}. It is **not** model 1.2.0's own: the figures below are those of "
        "the same recipe trained again, and differ from the committed report (`reports/triage/README.md`) "
        "by run-to-run noise, as this table shows (KTAS out-of-fold, mean of the two repeats):",
        "",
        comparison(results, committed),
        "",
        markdown.feasibility(report),
        "",
    ]
    out.mkdir(parents=True, exist_ok=True)
    (out / "README.md").write_text("\n".join(text))
    (out / "results.json").write_text(
        json.dumps({"provenance": provenance, "feasibility": bounds}, indent=1) + "\n"
    )
    print(f"written to {out}")


if __name__ == "__main__":
    main(Path(sys.argv[1]), sys.argv[2])
