"""The headline of model.json's ``metrics``: its scalar figures, flattened two levels deep.

model.json may carry confusion matrices and reliability curves; ``/v1/model`` shows the numbers a
person or a dashboard reads at a glance ("test.accuracy": 0.71) and leaves the arrays in the file.
"""

from collections.abc import Mapping
from typing import Any

MAX_DEPTH = 2


def metrics_summary(metrics: Mapping[str, Any], prefix: str = "", depth: int = 0) -> dict[str, Any]:
    summary: dict[str, Any] = {}
    for key, value in metrics.items():
        name = f"{prefix}{key}"
        if isinstance(value, bool | int | float | str):
            summary[name] = value
        elif isinstance(value, Mapping) and depth < MAX_DEPTH:
            summary.update(metrics_summary(value, f"{name}.", depth + 1))
    return summary
