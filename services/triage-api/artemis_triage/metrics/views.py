"""GET /metrics: Prometheus text exposition."""

from fastapi import APIRouter, Response

from artemis_triage.deps import MetricsDep, ModelStateDep
from artemis_triage.metrics import CONTENT_TYPE_LATEST

router = APIRouter(tags=["health"])


@router.get("/metrics", response_class=Response, responses={200: {"content": {CONTENT_TYPE_LATEST: {}}}})
async def metrics(metrics: MetricsDep, state: ModelStateDep) -> Response:
    metrics.model_ready.set(1 if state.ready else 0)
    return Response(content=metrics.render(), media_type=CONTENT_TYPE_LATEST)
