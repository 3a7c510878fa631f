"""POST /v1/triage (one patient) and POST /v1/triage/batch (up to 1,000), answering TriageResponse."""

from fastapi import APIRouter, Response

from artemis_shared.triage import (
    MAX_BATCH_ITEMS,
    TriageBatchRequest,
    TriageBatchResponse,
    TriageRequest,
    TriageResponse,
)
from artemis_triage.assessment.service import assess_batch, assess_one
from artemis_triage.deps import MetricsDep, ModelDep

router = APIRouter(prefix="/v1", tags=["triage"])

ERRORS: dict[int | str, dict[str, str]] = {
    422: {
        "description": "an impossible value (the field and its allowed range are named) or no usable field"
    },
    503: {"description": "no verified model is loaded; the detail says why"},
}


def _json(body: bytes) -> Response:
    return Response(content=body, media_type="application/json")


# Plain ``def`` would hop to a worker thread for each call; one patient is ~100 us of CPU, less
# than that hop, so it runs on the event loop. A batch can take tens of milliseconds and uses a thread.
@router.post("/triage", response_model=TriageResponse, responses=ERRORS)
async def triage(request: TriageRequest, model: ModelDep, metrics: MetricsDep) -> Response:
    answer = assess_one(request, model)
    body = TriageResponse.model_validate(answer).model_dump_json().encode()
    metrics.observe_answers([answer])
    return _json(body)


@router.post(
    "/triage/batch",
    response_model=TriageBatchResponse,
    responses={**ERRORS, 413: {"description": f"more than {MAX_BATCH_ITEMS} items, or a body too large"}},
)
def triage_batch(batch: TriageBatchRequest, model: ModelDep, metrics: MetricsDep) -> Response:
    answer = assess_batch(batch.items, model)
    body = TriageBatchResponse.model_validate(answer).model_dump_json().encode()
    metrics.observe_answers(answer["results"])
    return _json(body)
