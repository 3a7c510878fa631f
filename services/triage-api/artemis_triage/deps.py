"""Typed FastAPI dependencies."""

from typing import Annotated

from fastapi import Depends, HTTPException, Request

from artemis_triage.metrics import TriageMetrics
from artemis_triage.model.inference import OnnxModel
from artemis_triage.model.registry import ModelState


def get_model_state(request: Request) -> ModelState:
    state: ModelState = request.app.state.model
    return state


def get_model(request: Request) -> OnnxModel:
    """The verified model, or 503 with the reason (the hub reads 503 as "no model yet")."""
    state = get_model_state(request)
    if state.model is None:
        raise HTTPException(status_code=503, detail=state.reason)
    return state.model


def get_metrics(request: Request) -> TriageMetrics:
    metrics: TriageMetrics = request.app.state.metrics
    return metrics


ModelStateDep = Annotated[ModelState, Depends(get_model_state)]
ModelDep = Annotated[OnnxModel, Depends(get_model)]
MetricsDep = Annotated[TriageMetrics, Depends(get_metrics)]
