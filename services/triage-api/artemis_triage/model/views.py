"""GET /v1/model: which model answers, its inputs and its measured quality."""

from fastapi import APIRouter

from artemis_triage.deps import ModelDep
from artemis_triage.model.models import ModelInfo
from artemis_triage.model.registry import model_ref
from artemis_triage.model.summary import metrics_summary
from artemis_triage.rules import ALL_RULE_NAMES

router = APIRouter(prefix="/v1", tags=["model"])


@router.get(
    "/model", response_model=ModelInfo, responses={503: {"description": "no verified model is loaded"}}
)
async def model_info(model: ModelDep) -> ModelInfo:
    return ModelInfo(
        model=model_ref(model),
        classes=model.metadata.classes,
        features=model.metadata.feature_names,
        metrics=metrics_summary(model.metadata.metrics),
        rules=list(ALL_RULE_NAMES),
    )
