"""POST /v1/triage: one patient in, one acuity out."""

from fastapi import APIRouter

from artemis_shared.triage import TriageRequest, TriageResponse
from artemis_triage.deps import PredictorDep

router = APIRouter(prefix="/v1", tags=["triage"])


@router.post(
    "/triage",
    response_model=TriageResponse,
    responses={503: {"description": "no model loaded"}, 422: {"description": "impossible or no input"}},
)
def triage(request: TriageRequest, predictor: PredictorDep) -> TriageResponse:
    return predictor.predict(request)
