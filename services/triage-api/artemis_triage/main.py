"""triage-api application factory."""

from fastapi import FastAPI, Response

from artemis_triage.assessment.views import router as triage_router
from artemis_triage.config import TriageSettings
from artemis_triage.deps import ModelStateDep
from artemis_triage.model.registry import load_model


def create_app(settings: TriageSettings | None = None) -> FastAPI:
    settings = settings or TriageSettings()
    app = FastAPI(title="ARTEMIS triage-api", version="0.1.0")
    app.state.settings = settings
    app.state.model = load_model(settings.model_dir)
    app.include_router(triage_router)

    @app.get("/healthz", tags=["health"])
    def healthz() -> dict[str, str]:
        return {"status": "ok"}

    @app.get("/readyz", tags=["health"])
    def readyz(model: ModelStateDep, response: Response) -> dict[str, str | bool]:
        if not model.ready:
            response.status_code = 503
        return {"ready": model.ready, "model": model.reason}

    return app
