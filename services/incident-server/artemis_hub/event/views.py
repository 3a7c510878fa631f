"""The change stream: a websocket that replays from a sequence number, then pushes live changes.

Protocol: connect to /api/v1/stream?after=<seq>&token=<token> (browsers cannot set headers on a
websocket). The server first sends {"kind": "hello", "last_seq": N, "log_id": L}; then every event
with seq > after as {"seq", "kind", "at", "payload"}, in order, forever. A client that reconnects
with the last seq it processed misses nothing; one that starts fresh loads the REST state, then
follows. The hub's database was replaced when log_id differs from the one the client last heard
(None: no event yet) or its `after` exceeds last_seq; the latter gets the events after last_seq.
Either should reload the REST state.
"""

import asyncio
from typing import Annotated

from fastapi import APIRouter, Query, WebSocket, WebSocketDisconnect, status
from sqlalchemy.orm import Session, sessionmaker
from starlette.concurrency import run_in_threadpool

from artemis_hub.auth.models import READERS
from artemis_hub.auth.service import identify
from artemis_hub.config import HubSettings
from artemis_hub.database.core import transaction
from artemis_hub.deps import Reader, SessionDep, SettingsDep
from artemis_hub.event.models import EventRead
from artemis_hub.event.service import audit, events_after, last_event_id, log_id
from artemis_hub.event.signal import ChangeSignal

router = APIRouter(tags=["stream"])
MAX_SEQ = 2**63 - 1  # event ids are 64-bit


@router.get("/events", response_model=list[EventRead])
def read_events(
    session: SessionDep,
    settings: SettingsDep,
    _who: Reader,
    after: Annotated[int, Query(ge=0, le=MAX_SEQ, description="the last seq already seen")] = 0,
    limit: Annotated[int, Query(ge=1, le=1000)] = 500,
) -> list[EventRead]:
    return [EventRead.model_validate(e) for e in events_after(session, settings.incident_id, after, limit)]


def _batch(factory: sessionmaker[Session], incident_id: str, after: int) -> list[dict[str, object]]:
    with factory() as session:
        return [
            EventRead.model_validate(e).model_dump(mode="json") | {"seq": e.id}
            for e in events_after(session, incident_id, after)
        ]


def _hello(
    factory: sessionmaker[Session], settings: HubSettings, who: str, role: str
) -> tuple[int, str | None]:
    with transaction(factory) as session:
        audit(
            session, actor=who, role=role, action="read", method="WS", path="/api/v1/stream", status_code=101
        )
        return last_event_id(session, settings.incident_id), log_id(session, settings.incident_id)


@router.websocket("/stream")
async def stream(
    websocket: WebSocket,
    after: Annotated[int | None, Query(ge=0, le=MAX_SEQ)] = None,
    token: Annotated[str | None, Query()] = None,
) -> None:
    app = websocket.app
    header = websocket.headers.get("authorization", "")
    who = identify(app.state.principals, token or header.removeprefix("Bearer ").strip() or None)
    if who is None or who.role not in READERS:
        await websocket.close(code=status.WS_1008_POLICY_VIOLATION, reason="a reader token is required")
        return
    await websocket.accept()
    settings: HubSettings = app.state.settings
    factory, signal = app.state.session_factory, app.state.change_signal
    last, log = await run_in_threadpool(_hello, factory, settings, who.name, who.role.value)
    await websocket.send_json({"kind": "hello", "last_seq": last, "log_id": log})
    # An `after` beyond the last seq is from a database since replaced: following from it would
    # hold back every new event until the seqs caught up, so that client follows from now on.
    start = last if after is None or after > last else after
    sender = asyncio.create_task(_follow(websocket, factory, settings, signal, start))
    listener = asyncio.create_task(_until_closed(websocket))
    _done, pending = await asyncio.wait({sender, listener}, return_when=asyncio.FIRST_COMPLETED)
    for task in pending:
        task.cancel()


async def _until_closed(websocket: WebSocket) -> None:
    """Clients send nothing; reading is how a closed connection is noticed while no events flow."""
    try:
        while (await websocket.receive())["type"] != "websocket.disconnect":
            pass
    except (WebSocketDisconnect, RuntimeError):
        return


async def _follow(
    websocket: WebSocket,
    factory: sessionmaker[Session],
    settings: HubSettings,
    signal: ChangeSignal,
    after: int,
) -> None:
    try:
        while True:
            events = await run_in_threadpool(_batch, factory, settings.incident_id, after)
            for event in events:
                await websocket.send_json(event)
                after = int(str(event["seq"]))
            if not events:
                await signal.wait(settings.stream_poll_s)
    except (WebSocketDisconnect, RuntimeError):
        return
