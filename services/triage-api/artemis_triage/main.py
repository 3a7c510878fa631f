"""triage-api application factory."""

from fastapi import FastAPI, Response
from fastapi.exceptions import RequestValidationError
from prometheus_client import disable_created_metrics

from artemis_triage.assessment.views import router as triage_router
from artemis_triage.config import TriageSettings
from artemis_triage.deps import ModelStateDep
from artemis_triage.errors import validation_error
from artemis_triage.limits import BodyLimitMiddleware
from artemis_triage.metrics import MetricsMiddleware, TriageMetrics
from artemis_triage.metrics.views import router as metrics_router
from artemis_triage.model.registry import load_model
from artemis_triage.model.views import router as model_router

DESCRIPTION = """Acuity (ESI-like level 1 = most urgent … 5) and START/JumpSTART colour from vitals,
age and complaint. The model's answer is only ever made more urgent by the safety rules listed in
`GET /v1/model`; `rules_fired` names every rule applied. Stateless: nothing is stored."""


def create_app(settings: TriageSettings | None = None) -> FastAPI:
    settings = settings or TriageSettings()
    disable_created_metrics()  # type: ignore[no-untyped-call]  # *_created series only double the size
    app = FastAPI(title="ARTEMIS triage-api", version="0.2.0", description=DESCRIPTION)
    app.state.settings = settings
    app.state.model = load_model(settings.model_dir)
    app.state.metrics = metrics = TriageMetrics()
    metrics.model_ready.set(1 if app.state.model.ready else 0)
    app.add_exception_handler(RequestValidationError, validation_error)
    app.add_middleware(BodyLimitMiddleware, max_bytes=settings.max_body_bytes)
    app.add_middleware(MetricsMiddleware, metrics=metrics)  # outermost: counts the 413s too
    app.include_router(triage_router)
    app.include_router(model_router)
    app.include_router(metrics_router)

    @app.get("/healthz", tags=["health"])
    async def healthz() -> dict[str, str]:
        return {"status": "ok"}

    @app.get("/readyz", tags=["health"], responses={503: {"description": "no verified model; says why"}})
    async def readyz(model: ModelStateDep, response: Response) -> dict[str, str | bool]:
        if not model.ready:
            response.status_code = 503
        return {"ready": model.ready, "model": model.reason}

    return app
