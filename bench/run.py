"""`make bench`: run every bench_*.py here, print its figures and write them to bench-results/.

Each benchmark module has ``run() -> dict`` returning named figures; nothing here asserts a speed.
Select some with ``python bench/run.py NAME ...`` (e.g. ``contracts``).
"""

import importlib.util
import json
import platform
import sys
import time
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
RESULTS = HERE.parent / "bench-results"


def _load(path: Path) -> Any:
    spec = importlib.util.spec_from_file_location(path.stem, path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def main(names: list[str]) -> int:
    RESULTS.mkdir(exist_ok=True)
    selected = [
        p for p in sorted(HERE.glob("bench_*.py")) if not names or p.stem.removeprefix("bench_") in names
    ]
    for path in selected:
        name = path.stem.removeprefix("bench_")
        print(f"== {name}", flush=True)
        started = time.time()
        figures = _load(path).run()
        record = {
            "benchmark": name,
            "started_at": started,
            "duration_s": round(time.time() - started, 2),
            "machine": {
                "python": platform.python_version(),
                "cpu": platform.processor() or platform.machine(),
            },
            "figures": figures,
        }
        print(json.dumps(figures, indent=2))
        (RESULTS / f"{name}.json").write_text(json.dumps(record, indent=2))
    print(f"results written to {RESULTS}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
