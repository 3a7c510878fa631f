"""Safety rules on top of the model: ESI floors (``esi``) and the MCI colour (``mci``)."""

from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from artemis_shared.triage import MciCategory, TriageRequest
from artemis_triage.columns import Batch
from artemis_triage.rules import esi, mci

ACUITY_1_IS_IMMEDIATE = "mci_acuity_1_is_immediate"
# The model's level for a missing age is the more urgent of its own (an imputed age) and the level
# at ``UNKNOWN_AGE_READ_AS_YEARS`` (``assessment.service``); named when the older reading decided.
UNKNOWN_AGE_READ_AS_OLD = "age_unknown_read_as_old"


class RuledAnswer(NamedTuple):
    acuity: int
    mci_category: MciCategory
    rules_fired: list[str]


class RuledBatch(NamedTuple):
    """``RuledAnswer`` for every request of a batch, field by field (one list per field)."""

    acuity: list[int]
    mci_category: list[MciCategory]
    rules_fired: list[list[str]]


def _with_colour(request: TriageRequest, acuity: int, fired: list[str]) -> RuledAnswer:
    category, step = mci.colour(request)
    if step is not None:
        fired.append(step)
    if acuity == 1 and category is not MciCategory.IMMEDIATE:
        category = MciCategory.IMMEDIATE
        fired.append(ACUITY_1_IS_IMMEDIATE)
    return RuledAnswer(acuity, category, fired)


def apply(request: TriageRequest, model_acuity: int, fired: Sequence[str] = ()) -> RuledAnswer:
    """The model's level, made more urgent wherever a rule demands it, and the START/JumpSTART colour.

    Every rule only lowers the level number: the result is ``min(model, every fired cap)``. A person
    at level 1 (needs a life-saving intervention now) is coloured Immediate even when START alone
    would say Delayed or Minor, so the tablet never shows a level-1 victim in yellow or green.
    """
    cap, floors = esi.floor(request)
    return _with_colour(request, min(model_acuity, cap), [*fired, *floors])


_CATEGORIES = np.array([step.category for step in mci.DECISIONS], dtype=object)
_STEP_NAMES = [step.name for step in mci.DECISIONS]


def apply_columns(batch: Batch, model_acuities: Sequence[int], read_as_old: Sequence[int] = ()) -> RuledBatch:
    """``apply`` for each row of a batch, on whole columns: the ESI floors, the colour and the
    level-1 rule. ``read_as_old``: the rows whose level the older reading of a missing age decided."""
    reading = esi.Reading.of_columns(batch)
    caps, fired = esi.floors(reading)
    for row in read_as_old:
        fired[row].insert(0, UNKNOWN_AGE_READ_AS_OLD)
    acuities = np.minimum(np.asarray(model_acuities, dtype=np.int64), caps)
    decisions = mci.colour_batch(reading)
    for row in np.flatnonzero(decisions != len(mci.DECISIONS) - 1).tolist():  # a step decided
        fired[row].append(_STEP_NAMES[decisions[row]])
    categories = _CATEGORIES[decisions]
    raised = (acuities == 1) & (categories != MciCategory.IMMEDIATE)
    categories[raised] = MciCategory.IMMEDIATE
    for row in np.flatnonzero(raised).tolist():
        fired[row].append(ACUITY_1_IS_IMMEDIATE)
    return RuledBatch(acuities.tolist(), categories.tolist(), fired)


def apply_batch(requests: Sequence[TriageRequest], model_acuities: Sequence[int]) -> RuledBatch:
    """``apply_columns`` of validated requests."""
    return apply_columns(Batch.of_requests(requests), model_acuities)


ALL_RULE_NAMES: tuple[str, ...] = (
    UNKNOWN_AGE_READ_AS_OLD,
    *esi.RULE_NAMES,
    *mci.STEP_NAMES,
    ACUITY_1_IS_IMMEDIATE,
)
__all__ = [
    "ALL_RULE_NAMES",
    "RuledAnswer",
    "RuledBatch",
    "apply",
    "apply_batch",
    "apply_columns",
    "esi",
    "mci",
]
