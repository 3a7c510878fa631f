"""One patient or a batch in, acuity out: model probabilities, then the safety rules, then START.

The probabilities in the answer are the model's own; ``acuity`` is the model's level after the
rules (``rules.apply``), which can only make it more urgent. Answers are typed dicts with the
fields of the shared ``TriageResponse`` / ``TriageBatchResponse``, in the same order, and
``wire.encode`` serialises them to exactly the JSON those contracts would (tested).
"""

from collections.abc import Sequence
from typing import TypedDict

import numpy as np
import numpy.typing as npt

from artemis_shared.triage import UNKNOWN_AGE_READ_AS_YEARS, MciCategory, TriageRequest
from artemis_triage import rules
from artemis_triage.columns import Batch
from artemis_triage.model.encoding import encode_columns, encode_one
from artemis_triage.model.inference import ModelFields, OnnxModel
from artemis_triage.model.metadata import LEVELS

# The contract keys probabilities by level (int); the answers carry the keys as the JSON text they
# become, because converting 5,000 int keys was a quarter of serialising a 1,000-item batch.
LEVEL_KEYS = tuple(str(level) for level in LEVELS)
if LEVEL_KEYS != ("1", "2", "3", "4", "5"):  # ``assess_columns`` spells them out
    raise RuntimeError(f"levels {LEVEL_KEYS}: assess_columns writes 1-5")


class Answer(TypedDict):
    """``TriageResponse``'s fields."""

    acuity: int
    probabilities: dict[str, float]  # keyed "1".."5", the JSON's text: see ``LEVEL_KEYS``
    mci_category: MciCategory
    rules_fired: list[str]
    model: ModelFields


class BatchAnswer(TypedDict):
    """``TriageBatchResponse``'s fields."""

    results: list[Answer]
    model: ModelFields


# Answers are serialised (``wire.encode``), not validated: the service built every field itself
# (levels 1-5 from ``features.decide`` and the rules, probabilities that ``OnnxModel.probabilities``
# checked are a distribution), and re-validating 1,000 answers through the contract cost more than
# computing them. The tests validate them through the contract.


def _answer(
    acuity: int, category: MciCategory, fired: list[str], probabilities: list[float], ref: ModelFields
) -> Answer:
    return {
        "acuity": acuity,
        "probabilities": dict(zip(LEVEL_KEYS, probabilities, strict=True)),
        "mci_category": category,
        "rules_fired": fired,
        "model": ref,
    }


def assess_one(request: TriageRequest, model: OnnxModel) -> Answer:
    """The answer for one patient (encoded by ``features.encode`` itself); a missing age is read as
    ``UNKNOWN_AGE_READ_AS_YEARS`` where that gives the more urgent level (see ``_older_reading``)."""
    preprocessing = model.metadata.preprocessing
    probabilities = model.probabilities(encode_one(request, preprocessing))
    (level,) = model.levels(probabilities).tolist()
    fired = []
    if request.age_years is None:
        older = model.probabilities(encode_one(_read_as_old(request), preprocessing))
        (older_level,) = model.levels(older).tolist()
        if older_level < level:
            probabilities, level, fired = older, older_level, [rules.UNKNOWN_AGE_READ_AS_OLD]
    return _answer(*rules.apply(request, level, fired), probabilities[0].tolist(), model.fields)


def _read_as_old(request: TriageRequest) -> TriageRequest:
    """The model's urgency rises with age, so leaving the age out must not be the milder reading: with
    the same vitals a broken leg was level 4 with no age and level 2 at 88; on 300 synthetic alert
    adults a missing age was less urgent than some age in 68 (the most urgent age was 90-100 in
    288-300 of them). The ESI rules already read a missing age with the adult limits, the lowest."""
    return request.model_copy(update={"age_years": UNKNOWN_AGE_READ_AS_YEARS})


def assess_columns(batch: Batch, model: OnnxModel) -> BatchAnswer:
    """One answer per row, in order, each naming the model.

    Column-wise throughout (``encode_columns``, one onnxruntime call, ``rules.apply_columns``);
    the tests check it answers exactly what ``assess_one`` answers for each request.
    """
    ref = model.fields
    probabilities = model.probabilities(encode_columns(batch, model.metadata.preprocessing))
    levels = model.levels(probabilities)
    read_as_old = _older_reading(batch, model, probabilities, levels)
    ruled = rules.apply_columns(batch, levels.tolist(), read_as_old)
    # Inline comprehensions, not ``_answer`` per row: the call and keyword overhead was a tenth of
    # the whole batch. The same fields in the same order (``Answer``); a dict display is 3x faster
    # than ``dict(zip(LEVEL_KEYS, row))`` (``LEVEL_KEYS`` is checked to be exactly these keys).
    distributions = [{"1": a, "2": b, "3": c, "4": d, "5": e} for a, b, c, d, e in probabilities.tolist()]
    results: list[Answer] = [
        {"acuity": a, "probabilities": p, "mci_category": c, "rules_fired": f, "model": ref}
        for a, c, f, p in zip(*ruled, distributions, strict=True)
    ]
    return {"results": results, "model": ref}


def _older_reading(
    batch: Batch, model: OnnxModel, probabilities: npt.NDArray[np.float64], levels: npt.NDArray[np.int64]
) -> list[int]:
    """``_read_as_old`` for the rows without an age, in place: where the older reading is more
    urgent its probabilities and level replace the model's own. The rows it decided."""
    missing = np.flatnonzero(np.isnan(batch.numbers["age_years"]))
    if missing.size == 0:
        return []
    numbers = {name: column[missing] for name, column in batch.numbers.items()}
    numbers["age_years"] = np.full(missing.size, UNKNOWN_AGE_READ_AS_YEARS)
    rows = missing.tolist()
    older = Batch(
        missing.size,
        numbers,
        [batch.sex[r] for r in rows],
        [batch.mental_status[r] for r in rows],
        [batch.chief_complaint[r] for r in rows],
    )
    older_probabilities = model.probabilities(encode_columns(older, model.metadata.preprocessing))
    older_levels = model.levels(older_probabilities)
    urgent = older_levels < levels[missing]
    decided = missing[urgent]
    probabilities[decided], levels[decided] = older_probabilities[urgent], older_levels[urgent]
    return [int(row) for row in decided]


def assess_batch(requests: Sequence[TriageRequest], model: OnnxModel) -> BatchAnswer:
    """``assess_columns`` of validated requests."""
    return assess_columns(Batch.of_requests(requests), model)
