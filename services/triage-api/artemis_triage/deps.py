"""Typed FastAPI dependencies.

``async def`` although nothing here awaits: FastAPI runs a plain ``def`` dependency in a worker
thread, and those thread hops were most of a triage request's CPU time.
"""

from typing import Annotated

from fastapi import Depends, HTTPException, Request

from artemis_triage.metrics import TriageMetrics
from artemis_triage.model.inference import OnnxModel
from artemis_triage.model.registry import ModelState


async def get_model_state(request: Request) -> ModelState:
    state: ModelState = request.app.state.model
    return state


async def get_model(request: Request) -> OnnxModel:
    """The verified model, or 503 with the reason (the hub reads 503 as "no model yet")."""
    state: ModelState = request.app.state.model
    if state.model is None:
        raise HTTPException(status_code=503, detail=state.reason)
    return state.model


async def get_metrics(request: Request) -> TriageMetrics:
    metrics: TriageMetrics = request.app.state.metrics
    return metrics


ModelStateDep = Annotated[ModelState, Depends(get_model_state)]
ModelDep = Annotated[OnnxModel, Depends(get_model)]
MetricsDep = Annotated[TriageMetrics, Depends(get_metrics)]
