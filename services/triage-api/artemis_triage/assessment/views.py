"""POST /v1/triage (one patient) and POST /v1/triage/batch (up to 1,000), answering TriageResponse."""

from collections.abc import Callable, Coroutine
from typing import Any

from fastapi import APIRouter, Request, Response
from fastapi.concurrency import run_in_threadpool
from fastapi.routing import APIRoute

from artemis_shared.triage import (
    MAX_BATCH_ITEMS,
    TriageBatchRequest,
    TriageBatchResponse,
    TriageRequest,
    TriageResponse,
)
from artemis_triage.assessment import wire
from artemis_triage.assessment.service import BatchAnswer, assess_batch, assess_columns, assess_one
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
Handler = Callable[[Request], Coroutine[Any, Any, Response]]


def _json(body: bytes) -> Response:
    return Response(content=body, media_type="application/json")


# Plain ``def`` would hop to a worker thread for each call; one patient is ~100 us of CPU, less
# than that hop, so it runs on the event loop. A batch can take tens of milliseconds and uses a thread.
@router.post("/triage", response_model=TriageResponse, responses=ERRORS)
async def triage(request: TriageRequest, model: ModelDep, metrics: MetricsDep) -> Response:
    answer = assess_one(request, model)
    metrics.observe_answers([answer])
    return _json(wire.encode(answer))


def _answered(answer: BatchAnswer, metrics: TriageMetrics) -> Response:
    metrics.observe_answers(answer["results"])
    return _json(wire.encode(answer))


def _fast_batch(body: bytes, model: OnnxModel, metrics: TriageMetrics) -> Response | None:
    batch = wire.decode_batch(body)
    return None if batch is None else _answered(assess_columns(batch, model), metrics)


class BatchRoute(APIRoute):
    """The batch route, with a fast path in front of FastAPI's own request handling.

    FastAPI decodes a JSON body with ``json.loads`` and then validates the Python objects, one
    ``TriageRequest`` per item: for a 1,000-item batch that was a third of the request. So a JSON
    body, while a model is loaded, first goes to ``wire.decode_batch``, which turns the bytes into
    columns directly and accepts only what the contract would accept, with the same values. Anything
    it does not accept (another content type, a body that does not validate, no model) goes to
    FastAPI's handler, which re-reads the cached body: every refusal (422 and its wording, 413, 503)
    is FastAPI's own, and so is the OpenAPI entry, built from the endpoint's signature as for any
    route.
    """

    def get_route_handler(self) -> Handler:
        framework = super().get_route_handler()

        async def handler(request: Request) -> Response:
            model: OnnxModel | None = request.app.state.model.model
            if request.headers.get("content-type") != "application/json" or model is None:
                return await framework(request)
            body = await request.body()
            answered = await run_in_threadpool(_fast_batch, body, model, request.app.state.metrics)
            return answered if answered is not None else await framework(request)

        return handler


def triage_batch(batch: TriageBatchRequest, model: ModelDep, metrics: MetricsDep) -> Response:
    return _answered(assess_batch(batch.items, model), metrics)


router.add_api_route(  # ``router.post`` cannot take a route class
    "/triage/batch",
    triage_batch,
    methods=["POST"],
    response_model=TriageBatchResponse,
    responses={**ERRORS, 413: {"description": f"more than {MAX_BATCH_ITEMS} items, or a body too large"}},
    route_class_override=BatchRoute,
)
