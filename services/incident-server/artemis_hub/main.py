"""The hub's FastAPI application: REST for responders and EMS, Zenoh ingest in the background."""

import logging
from collections.abc import AsyncIterator, Sequence
from contextlib import asynccontextmanager
from typing import Any

from fastapi import APIRouter, FastAPI, Request

from artemis_hub.config import HubSettings
from artemis_hub.database.core import Base, make_engine, make_session_factory
from artemis_hub.ingest.worker import IngestWorker
from artemis_hub.robot.views import router as robot_router
from artemis_hub.triage.client import TriageClient
from artemis_hub.triage.worker import TriageWorker
from artemis_hub.victim.views import router as victim_router
from artemis_shared.messages import RobotMessage, VictimReport
from artemis_shared.zenoh_session import close_session, open_session

log = logging.getLogger(__name__)


def _prepare_storage(settings: HubSettings) -> None:
    path = settings.sqlite_path()
    if path is not None:
        path.parent.mkdir(parents=True, exist_ok=True)


@asynccontextmanager
async def lifespan(app: FastAPI) -> AsyncIterator[None]:
    settings: HubSettings = app.state.settings
    zenoh_session = open_session(settings.zenoh)
    triage = TriageWorker(
        app.state.session_factory,
        TriageClient(settings.triage_url, settings.triage_timeout_s),
        settings.incident_id,
        settings.triage_retry_s,
    )

    def on_stored(messages: Sequence[RobotMessage]) -> None:
        if any(isinstance(m, VictimReport) for m in messages):
            triage.poke()

    ingest = IngestWorker(
        zenoh_session,
        app.state.session_factory,
        settings.incident_id,
        settings.hub_id,
        batch_max=settings.ingest_batch_max,
        batch_wait_s=settings.ingest_batch_wait_s,
        on_stored=on_stored,
    )
    app.state.ingest = ingest
    triage.start()
    ingest.start()
    log.info("hub %s ingesting incident %s", settings.hub_id, settings.incident_id)
    try:
        yield
    finally:
        ingest.stop()
        triage.stop()
        close_session(zenoh_session)


def create_app(settings: HubSettings | None = None) -> FastAPI:
    settings = settings or HubSettings()
    _prepare_storage(settings)
    engine = make_engine(settings.database_url)
    Base.metadata.create_all(engine)
    app = FastAPI(title="ARTEMIS incident server", version="0.1.0", lifespan=lifespan)
    app.state.settings = settings
    app.state.session_factory = make_session_factory(engine)
    api = APIRouter(prefix="/api/v1")
    api.include_router(victim_router)
    api.include_router(robot_router)
    app.include_router(api)

    @app.get("/healthz", tags=["health"])
    def healthz(request: Request) -> dict[str, Any]:
        ingest: IngestWorker | None = getattr(request.app.state, "ingest", None)
        return {"status": "ok", "ingest": ingest.stats.snapshot() if ingest else None}

    return app
