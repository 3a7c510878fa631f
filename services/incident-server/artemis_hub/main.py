"""The hub's FastAPI application: REST + websocket for responders and EMS, Zenoh ingest behind them."""

import asyncio
import logging
import re
from collections.abc import AsyncIterator, Awaitable, Callable, Sequence
from contextlib import asynccontextmanager
from typing import Any

from fastapi import APIRouter, FastAPI, Request, Response
from fastapi.exceptions import RequestValidationError
from sqlalchemy import text

from artemis_hub.config import HubSettings
from artemis_hub.database.core import make_engine, make_session_factory, transaction
from artemis_hub.database.migrate import upgrade
from artemis_hub.deps import MAX_ID
from artemis_hub.errors import validation_error
from artemis_hub.event.service import audit
from artemis_hub.event.signal import ChangeSignal
from artemis_hub.event.views import router as event_router
from artemis_hub.incident.service import ensure_incident
from artemis_hub.incident.views import current_router as current_incident_router
from artemis_hub.incident.views import router as incident_router
from artemis_hub.ingest.service import EncounterMessage
from artemis_hub.ingest.views import router as ingest_router
from artemis_hub.ingest.worker import IngestWorker
from artemis_hub.robot.views import router as robot_router
from artemis_hub.triage.client import TriageClient
from artemis_hub.triage.leader import TriageLeadership
from artemis_hub.triage.worker import TriageWorker
from artemis_hub.victim.views import router as victim_router
from artemis_shared.messages import RobotMessage
from artemis_shared.zenoh_session import close_session, open_session

log = logging.getLogger(__name__)


def _workers(app: FastAPI, zenoh_session: Any) -> tuple[IngestWorker, TriageWorker]:
    settings: HubSettings = app.state.settings
    signal: ChangeSignal = app.state.change_signal
    client = TriageClient(settings.triage_url, settings.triage_timeout_s)
    triage = TriageWorker(
        app.state.session_factory,
        client,
        settings.incident_id,
        settings.triage_retry_s,
        on_change=signal.notify_threadsafe,
        leadership=TriageLeadership(app.state.engine, settings.incident_id),
    )

    def on_stored(messages: Sequence[RobotMessage]) -> None:
        signal.notify_threadsafe()
        # Any message about a person may flag a victim for triage: a detection too, by the automatic
        # merge it causes (the survivor's inputs are then both robots'). Statuses and tracks never do.
        if any(isinstance(m, EncounterMessage) for m in messages):
            triage.poke()

    app.state.after_store = on_stored  # the HTTP ingest's too: its reports are triaged at once as well
    ingest = IngestWorker(
        zenoh_session,
        app.state.session_factory,
        settings.incident_id,
        settings.hub_id,
        batch_max=settings.ingest_batch_max,
        batch_wait_s=settings.ingest_batch_wait_s,
        policy=settings.merge_policy(),
        on_stored=on_stored,
    )
    return ingest, triage


@asynccontextmanager
async def lifespan(app: FastAPI) -> AsyncIterator[None]:
    settings: HubSettings = app.state.settings
    app.state.change_signal.bind(asyncio.get_running_loop())
    zenoh_session = open_session(settings.zenoh)
    ingest, triage = _workers(app, zenoh_session)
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


# ASCII digits only (str.isdigit takes "²", which int() refuses), and few enough for int() at all
_ROW_ID = re.compile(r"[0-9]{1,10}")


def _victim_id(path: str) -> int | None:
    """The victim a path names, if it is an id a victim may have (the audit column is 32-bit)."""
    parts = path.split("/")
    if len(parts) > 4 and parts[3] == "victims" and _ROW_ID.fullmatch(parts[4]):
        victim_id = int(parts[4])
        return victim_id if victim_id <= MAX_ID else None
    return None


async def audit_requests(request: Request, call_next: Callable[[Request], Awaitable[Response]]) -> Response:
    """Every API call that reads patient data or writes anything lands in the audit log."""
    response = await call_next(request)
    path = request.url.path
    if not path.startswith("/api/v1/") or path == "/api/v1/stream":
        return response
    principal = getattr(request.state, "principal", None)
    action = (
        "denied" if response.status_code in (401, 403) else ("read" if request.method == "GET" else "write")
    )
    await asyncio.to_thread(
        _write_audit, request.app, principal, action, request.method, path, response.status_code
    )
    return response


def _write_audit(app: FastAPI, principal: Any, action: str, method: str, path: str, status: int) -> None:
    with transaction(app.state.session_factory) as session:
        audit(
            session,
            actor=principal.name if principal else "anonymous",
            role=principal.role.value if principal else "none",
            action=action,
            method=method,
            path=path,
            status_code=status,
            victim_id=_victim_id(path),
        )


def create_app(settings: HubSettings | None = None) -> FastAPI:
    settings = settings or HubSettings()  # tokens come from the environment
    if (path := settings.sqlite_path()) is not None:
        path.parent.mkdir(parents=True, exist_ok=True)
    engine = make_engine(settings.database_url)
    upgrade(engine)
    factory = make_session_factory(engine)
    with transaction(factory) as session:
        ensure_incident(session, settings.incident_id, settings.incident_name)
    app = FastAPI(title="ARTEMIS incident server", version="0.2.0", lifespan=lifespan)
    app.state.settings, app.state.session_factory, app.state.engine = settings, factory, engine
    app.state.principals, app.state.change_signal = settings.principals(), ChangeSignal()
    app.state.after_store = lambda _fresh: app.state.change_signal.notify_threadsafe()  # until triage runs
    api = APIRouter(prefix="/api/v1")
    for router in (
        victim_router,
        robot_router,
        current_incident_router,
        incident_router,
        event_router,
        ingest_router,
    ):
        api.include_router(router)
    app.include_router(api)
    app.add_exception_handler(RequestValidationError, validation_error)
    app.middleware("http")(audit_requests)
    _health_routes(app)
    return app


def _health_routes(app: FastAPI) -> None:
    @app.get("/healthz", tags=["health"])
    def healthz() -> dict[str, str]:
        return {"status": "ok"}

    @app.get("/readyz", tags=["health"])
    def readyz(request: Request, response: Response) -> dict[str, object]:
        try:
            with request.app.state.session_factory() as session:
                session.execute(text("SELECT 1"))
        except Exception as exc:
            response.status_code = 503
            return {"ready": False, "database": f"unreachable: {type(exc).__name__}"}
        return {"ready": True, "database": "ok"}
