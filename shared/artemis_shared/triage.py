"""The triage request/response schema shared by triage-api, the hub and any EMS client.

Field names are fixed by the project (issue #2); units are in the names. Every input is optional,
because a robot at a victim's side rarely gets every vital sign, but a request must carry at least
one usable field.
"""

from enum import StrEnum
from typing import Annotated, Final, Self

from pydantic import Field, StringConstraints, model_validator

from artemis_shared.limits import AGE_LIMIT, PAIN_LIMIT, NotBoolean, PossibleVital
from artemis_shared.messages import Contract, MentalStatus, NulFree

# triage-api reads a missing age as this one where that gives the more urgent level: the model's
# urgency rises with age, and an unknown age must not be the milder reading. The robot's interview
# confirms an age it heard below it, since a misheard one (95 heard as 25) would be milder than none.
UNKNOWN_AGE_READ_AS_YEARS: Final = 90.0


class Sex(StrEnum):
    FEMALE = "female"
    MALE = "male"
    UNKNOWN = "unknown"


class MciCategory(StrEnum):
    """START / JumpSTART colours, with their NEMSIS v3.5 eScene.08 codes in ``NEMSIS_ESCENE_08``."""

    IMMEDIATE = "immediate"  # red
    DELAYED = "delayed"  # yellow
    MINOR = "minor"  # green
    EXPECTANT = "expectant"  # black


NEMSIS_ESCENE_08 = {
    MciCategory.IMMEDIATE: "2708001",
    MciCategory.DELAYED: "2708003",
    MciCategory.MINOR: "2708005",
    MciCategory.EXPECTANT: "2708007",
}
NEMSIS_ESCENE_08_DECEASED = "2708009"  # Black - Deceased: a responder's mark, not a START colour

Acuity = Annotated[int, Field(ge=1, le=5, description="ESI-like level, 1 = most urgent")]


class TriageRequest(Contract):
    age_years: Annotated[float, Field(ge=AGE_LIMIT.low, le=AGE_LIMIT.high), NotBoolean] | None = None
    sex: Sex | None = None
    heart_rate_bpm: Annotated[float, PossibleVital("heart_rate_bpm"), NotBoolean] | None = None
    resp_rate_per_min: Annotated[float, PossibleVital("resp_rate_per_min"), NotBoolean] | None = None
    spo2_pct: Annotated[float, PossibleVital("spo2_pct"), NotBoolean] | None = None
    systolic_bp_mmhg: Annotated[float, PossibleVital("systolic_bp_mmhg"), NotBoolean] | None = None
    diastolic_bp_mmhg: Annotated[float, PossibleVital("diastolic_bp_mmhg"), NotBoolean] | None = None
    temperature_c: Annotated[float, PossibleVital("temperature_c"), NotBoolean] | None = None
    pain_0_10: Annotated[int, Field(ge=PAIN_LIMIT.low, le=PAIN_LIMIT.high), NotBoolean] | None = None
    mental_status: MentalStatus | None = None
    # No NulFree here: triage-api stores nothing, and its fast decoder checks what the JSON schema says.
    chief_complaint: Annotated[str, StringConstraints(max_length=2000)] | None = None
    injury: bool | None = None
    ambulatory: bool | None = Field(
        default=None, description="START's first question: can the person walk? Unknown if absent."
    )

    # The cross-field checks pydantic-core cannot do. They run once per item of a batch, so they
    # read the instance dict directly and stop at the first known field (usually the first one).
    @model_validator(mode="after")
    def _consistent(self) -> Self:
        values = self.__dict__
        for value in values.values():
            if value is not None:
                break
        else:
            raise ValueError("the request has no usable field: give at least one vital, age or complaint")
        systolic, diastolic = values["systolic_bp_mmhg"], values["diastolic_bp_mmhg"]
        if systolic is not None and diastolic is not None and diastolic > systolic:
            raise ValueError("diastolic_bp_mmhg must not exceed systolic_bp_mmhg")
        return self


class ModelRef(Contract):
    name: Annotated[str, StringConstraints(min_length=1, max_length=100), NulFree]  # the hub keeps 100
    version: Annotated[str, StringConstraints(min_length=1, max_length=100), NulFree]
    sha256: Annotated[str, StringConstraints(pattern=r"^[0-9a-f]{64}$")]


class TriageResponse(Contract):
    acuity: Acuity
    probabilities: dict[Acuity, Annotated[float, Field(ge=0, le=1)]]
    mci_category: MciCategory
    rules_fired: list[str]
    model: ModelRef

    @model_validator(mode="after")
    def _a_distribution_over_all_levels(self) -> Self:
        if set(self.probabilities) != {1, 2, 3, 4, 5}:
            raise ValueError("probabilities must give every level 1-5")
        if abs(sum(self.probabilities.values()) - 1.0) > 1e-3:
            raise ValueError("probabilities must sum to 1")
        return self


# A batch is for EMS back-ends re-scoring a roster; the bound keeps one request's work (and its
# JSON body) small enough that it never stalls the single-patient calls sharing the process.
MAX_BATCH_ITEMS = 1000


class TriageBatchRequest(Contract):
    """Up to ``MAX_BATCH_ITEMS`` patients, scored independently; results keep the input order."""

    items: Annotated[list[TriageRequest], Field(min_length=1, max_length=MAX_BATCH_ITEMS)]


class TriageBatchResponse(Contract):
    results: list[TriageResponse]
    model: ModelRef
