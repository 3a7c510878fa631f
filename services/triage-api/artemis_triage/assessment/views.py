"""POST /v1/triage (one patient) and POST /v1/triage/batch (up to 1,000), answering TriageResponse."""

from collections.abc import Callable, Coroutine
from typing import Any

from fastapi import APIRouter, Request, Response
from fastapi.concurrency import run_in_threadpool
from fastapi.routing import APIRoute
from pydantic import TypeAdapter, ValidationError

from artemis_shared.triage import (
    MAX_BATCH_ITEMS,
    TriageBatchRequest,
    TriageBatchResponse,
    TriageRequest,
    TriageResponse,
)
from artemis_triage.assessment.service import ANSWER_JSON, BATCH_JSON, assess_batch, assess_one
from artemis_triage.deps import MetricsDep, ModelDep
from artemis_triage.metrics import TriageMetrics
from artemis_triage.model.inference import OnnxModel

router = APIRouter(prefix="/v1", tags=["triage"])

ERRORS: dict[int | str, dict[str, str]] = {
    422: {
        "description": "an impossible value (the field and its allowed range are named) or no usable field"
    },
    503: {"description": "no verified model is loaded; the detail says why"},
}
BATCH_REQUEST = TypeAdapter(TriageBatchRequest)
Handler = Callable[[Request], Coroutine[Any, Any, Response]]


def _json(body: bytes) -> Response:
    return Response(content=body, media_type="application/json")


# Plain ``def`` would hop to a worker thread for each call; one patient is ~100 us of CPU, less
# than that hop, so it runs on the event loop. A batch can take tens of milliseconds and uses a thread.
@router.post("/triage", response_model=TriageResponse, responses=ERRORS)
async def triage(request: TriageRequest, model: ModelDep, metrics: MetricsDep) -> Response:
    answer = assess_one(request, model)
    body = ANSWER_JSON.dump_json(answer)
    metrics.observe_answers([answer])
    return _json(body)


def _batch(batch: TriageBatchRequest, model: OnnxModel, metrics: TriageMetrics) -> Response:
    answer = assess_batch(batch.items, model)
    body = BATCH_JSON.dump_json(answer)
    metrics.observe_answers(answer["results"])
    return _json(body)


def _raw_batch(body: bytes, model: OnnxModel, metrics: TriageMetrics) -> Response:
    return _batch(BATCH_REQUEST.validate_json(body), model, metrics)


class BatchRoute(APIRoute):
    """The batch route, with a fast path in front of FastAPI's own request handling.

    FastAPI decodes a JSON body with ``json.loads`` and then validates the Python objects; for a
    1,000-item batch pydantic-core validating the raw bytes itself saves about a millisecond (a
    tenth of the whole request). So a JSON body that validates, while a model is loaded, goes
    straight to ``BATCH_REQUEST.validate_json``. Everything else (another content type, a body
    that does not validate, no model) goes to FastAPI's handler, which re-reads the cached body:
    every refusal (422 and its wording, 413, 503) is FastAPI's own, and so is the OpenAPI entry,
    built from the endpoint's signature as for any route. Decoding the same bytes, the two paths
    accept the same bodies with the same values (pydantic in JSON and in Python mode).
    """

    def get_route_handler(self) -> Handler:
        framework = super().get_route_handler()

        async def handler(request: Request) -> Response:
            model: OnnxModel | None = request.app.state.model.model
            if request.headers.get("content-type") != "application/json" or model is None:
                return await framework(request)
            body = await request.body()
            try:
                return await run_in_threadpool(_raw_batch, body, model, request.app.state.metrics)
            except ValidationError:
                return await framework(request)

        return handler


def triage_batch(batch: TriageBatchRequest, model: ModelDep, metrics: MetricsDep) -> Response:
    return _batch(batch, model, metrics)


router.add_api_route(  # ``router.post`` cannot take a route class
    "/triage/batch",
    triage_batch,
    methods=["POST"],
    response_model=TriageBatchResponse,
    responses={**ERRORS, 413: {"description": f"more than {MAX_BATCH_ITEMS} items, or a body too large"}},
    route_class_override=BatchRoute,
)
