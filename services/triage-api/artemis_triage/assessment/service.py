"""One patient or a batch in, acuity out: model probabilities, then the safety rules, then START.

The probabilities in the answer are the model's own; ``acuity`` is the model's level after the
rules (``rules.apply``), which can only make it more urgent. Answers are typed dicts with the
fields of the shared ``TriageResponse`` / ``TriageBatchResponse``, in the same order, and
``ANSWER_JSON`` / ``BATCH_JSON`` serialise them to exactly the JSON those contracts would (tested).
"""

from collections.abc import Sequence

from pydantic import TypeAdapter
from typing_extensions import TypedDict  # pydantic needs this one, not typing's, before 3.12

from artemis_shared.triage import MciCategory, ModelRef, TriageRequest
from artemis_triage import rules
from artemis_triage.columns import numeric_columns
from artemis_triage.model import encoding
from artemis_triage.model.encoding import encode_batch, encode_one
from artemis_triage.model.inference import OnnxModel
from artemis_triage.model.metadata import LEVELS
from artemis_triage.model.registry import model_ref

# The contract keys probabilities by level (int); the answers carry the keys as the JSON text they
# become, because converting 5,000 int keys was a quarter of serialising a 1,000-item batch.
LEVEL_KEYS = tuple(str(level) for level in LEVELS)

NUMERIC = tuple(dict.fromkeys((*encoding.NUMERIC, *rules.esi.NUMERIC)))  # both lists, once each


class Answer(TypedDict):
    """``TriageResponse``'s fields."""

    acuity: int
    probabilities: dict[str, float]  # keyed "1".."5", the JSON's text: see ``LEVEL_KEYS``
    mci_category: MciCategory
    rules_fired: list[str]
    model: ModelRef


class BatchAnswer(TypedDict):
    """``TriageBatchResponse``'s fields."""

    results: list[Answer]
    model: ModelRef


# Serialisation only, no validation: the service built every field itself (levels 1-5 from
# ``features.decide`` and the rules, probabilities that ``OnnxModel.probabilities`` checked are a
# distribution), and re-validating 1,000 answers through the contract cost more than computing them.
ANSWER_JSON = TypeAdapter(Answer)
BATCH_JSON = TypeAdapter(BatchAnswer)


def _answer(
    acuity: int, category: MciCategory, fired: list[str], probabilities: list[float], ref: ModelRef
) -> Answer:
    return {
        "acuity": acuity,
        "probabilities": dict(zip(LEVEL_KEYS, probabilities, strict=True)),
        "mci_category": category,
        "rules_fired": fired,
        "model": ref,
    }


def assess_one(request: TriageRequest, model: OnnxModel) -> Answer:
    """The answer for one patient (encoded by ``features.encode`` itself)."""
    probabilities = model.probabilities(encode_one(request, model.metadata.preprocessing))
    (level,) = model.levels(probabilities).tolist()
    return _answer(*rules.apply(request, level), probabilities[0].tolist(), model_ref(model))


def assess_batch(requests: Sequence[TriageRequest], model: OnnxModel) -> BatchAnswer:
    """One answer per request, in order, each naming the model.

    Column-wise throughout (``encode_batch``, one onnxruntime call, ``rules.apply_batch``); the tests
    check it answers exactly what ``assess_one`` answers for each request.
    """
    ref = model_ref(model)
    numbers = numeric_columns(requests, NUMERIC)  # read once, for the encoder and the rules
    probabilities = model.probabilities(encode_batch(requests, model.metadata.preprocessing, numbers))
    ruled = rules.apply_batch(requests, model.levels(probabilities).tolist(), numbers)
    # Inline comprehensions, not ``_answer`` per row: the call and keyword overhead was a tenth of
    # the whole batch. The same fields in the same order (``Answer``).
    distributions = [dict(zip(LEVEL_KEYS, row, strict=True)) for row in probabilities.tolist()]
    results: list[Answer] = [
        {"acuity": a, "probabilities": p, "mci_category": c, "rules_fired": f, "model": ref}
        for a, c, f, p in zip(*ruled, distributions, strict=True)
    ]
    return {"results": results, "model": ref}
