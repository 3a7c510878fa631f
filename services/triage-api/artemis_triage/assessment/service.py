"""One patient or a batch in, acuity out: model probabilities, then the safety rules, then START.

The probabilities in the answer are the model's own; ``acuity`` is the model's level after the
rules (``rules.apply``), which can only make it more urgent. Answers are plain dicts; the views
validate them against the shared response contract before sending.
"""

from collections.abc import Sequence
from typing import Any

from artemis_shared.triage import TriageRequest
from artemis_triage import rules
from artemis_triage.model.encoding import encode_batch, encode_one
from artemis_triage.model.inference import OnnxModel
from artemis_triage.model.metadata import LEVELS
from artemis_triage.model.registry import model_ref


def _answer(ruled: rules.RuledAnswer, probabilities: list[float]) -> dict[str, Any]:
    return {
        "acuity": ruled.acuity,
        "probabilities": dict(zip(LEVELS, probabilities, strict=True)),
        "mci_category": ruled.mci_category,
        "rules_fired": ruled.rules_fired,
    }


def assess_one(request: TriageRequest, model: OnnxModel) -> dict[str, Any]:
    """TriageResponse fields for one patient (encoded by ``features.encode`` itself)."""
    probabilities = model.probabilities(encode_one(request, model.metadata.preprocessing))
    (level,) = model.levels(probabilities).tolist()
    return {**_answer(rules.apply(request, level), probabilities[0].tolist()), "model": model_ref(model)}


def assess_batch(requests: Sequence[TriageRequest], model: OnnxModel) -> dict[str, Any]:
    """TriageBatchResponse fields: one answer per request, in order, each naming the model.

    Column-wise throughout (``encode_batch``, one onnxruntime call, ``rules.apply_batch``); the tests
    check it answers exactly what ``assess_one`` answers for each request.
    """
    ref = model_ref(model)
    probabilities = model.probabilities(encode_batch(requests, model.metadata.preprocessing))
    ruled = rules.apply_batch(requests, model.levels(probabilities).tolist())
    results = [{**_answer(r, p), "model": ref} for r, p in zip(ruled, probabilities.tolist(), strict=True)]
    return {"results": results, "model": ref}
