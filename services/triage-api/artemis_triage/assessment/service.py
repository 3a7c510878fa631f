"""One patient or a batch in, acuity out: model probabilities, then the safety rules, then START.

The probabilities in the answer are the model's own; ``acuity`` is the model's level after the
rules (``rules.apply``), which can only make it more urgent. Answers are built as plain dicts and
validated once as a whole by the caller's response type, which keeps a 1,000-row batch cheap.
"""

from collections.abc import Sequence
from typing import Any

import numpy.typing as npt

from artemis_shared.triage import TriageRequest
from artemis_triage import rules
from artemis_triage.model.encoding import encode_batch, encode_one
from artemis_triage.model.inference import OnnxModel
from artemis_triage.model.metadata import LEVELS
from artemis_triage.model.registry import model_ref


def _answer(request: TriageRequest, model_level: int, probabilities: npt.NDArray[Any]) -> dict[str, Any]:
    ruled = rules.apply(request, model_level)
    return {
        "acuity": ruled.acuity,
        "probabilities": dict(zip(LEVELS, probabilities.tolist(), strict=True)),
        "mci_category": ruled.mci_category,
        "rules_fired": ruled.rules_fired,
    }


def _assess(
    requests: Sequence[TriageRequest], matrix: npt.NDArray[Any], model: OnnxModel
) -> list[dict[str, Any]]:
    probabilities = model.probabilities(matrix)
    levels = model.levels(probabilities).tolist()
    return [_answer(r, level, p) for r, level, p in zip(requests, levels, probabilities, strict=True)]


def assess_one(request: TriageRequest, model: OnnxModel) -> dict[str, Any]:
    """TriageResponse fields for one patient (encoded by ``features.encode`` itself)."""
    (answer,) = _assess([request], encode_one(request, model.metadata.preprocessing), model)
    return {**answer, "model": model_ref(model)}


def assess_batch(requests: Sequence[TriageRequest], model: OnnxModel) -> dict[str, Any]:
    """TriageBatchResponse fields: one answer per request, in order, each naming the model."""
    ref = model_ref(model)
    answers = _assess(requests, encode_batch(requests, model.metadata.preprocessing), model)
    return {"results": [{**answer, "model": ref} for answer in answers], "model": ref}
