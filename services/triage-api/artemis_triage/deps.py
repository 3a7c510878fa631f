"""Typed FastAPI dependencies."""

from typing import Annotated

from fastapi import Depends, HTTPException, Request

from artemis_triage.model.registry import ModelState, Predictor


def get_model_state(request: Request) -> ModelState:
    state: ModelState = request.app.state.model
    return state


def get_predictor(request: Request) -> Predictor:
    state = get_model_state(request)
    if state.predictor is None:
        raise HTTPException(status_code=503, detail=state.reason)
    return state.predictor


ModelStateDep = Annotated[ModelState, Depends(get_model_state)]
PredictorDep = Annotated[Predictor, Depends(get_predictor)]
