"""Static files plus a same-origin relay of /api/* (HTTP and the websocket stream) to the hub.

Tablets then need one address only, and the app's Content-Security-Policy can forbid every other
origin: a page served here cannot fetch a CDN, a web font or a map tile even by mistake.
"""

import asyncio
import contextlib
import logging
from collections.abc import AsyncIterator, Awaitable, Callable
from contextlib import asynccontextmanager
from email.utils import formatdate
from urllib.parse import urlencode

import httpx
import websockets
from fastapi import FastAPI, Request, Response, WebSocket, WebSocketDisconnect
from fastapi.staticfiles import StaticFiles
from websockets.asyncio.client import ClientConnection, connect
from websockets.exceptions import ConnectionClosed, InvalidStatus

from artemis_web.config import WebSettings

log = logging.getLogger(__name__)

# Headers that describe one hop, or that uvicorn writes itself. Not Date: the tablet reckons ages
# ("found 3 min ago") on the hub's clock, estimated from the Date of the hub's answers, and this
# server's clock may be off the hub's. uvicorn's own Date is off (cli.py), one header only.
_HOP_BY_HOP = {
    "connection",
    "keep-alive",
    "transfer-encoding",
    "content-length",
    "content-encoding",
    "host",
    "server",
    "upgrade",
}

# 'self' only: no CDN, font or tile server can be reached from the app. blob: is for snapshots,
# which are fetched with the bearer header and shown through object URLs.
CONTENT_SECURITY_POLICY = (
    "default-src 'self'; script-src 'self'; style-src 'self'; img-src 'self' blob: data:; "
    "connect-src 'self'; font-src 'none'; object-src 'none'; frame-ancestors 'none'; base-uri 'none'; "
    "form-action 'self'"
)

# Close codes the tablet understands (RFC 6455 / IANA registry).
WS_POLICY_VIOLATION = 1008  # the hub refused the token
WS_TRY_AGAIN_LATER = 1013  # the hub is unreachable: reconnect with back-off
WS_INTERNAL_ERROR = 1011


def hub_ws_url(hub_url: str, path: str) -> str:
    """http://hub:8000 -> ws://hub:8000/<path> (https -> wss)."""
    base = hub_url.rstrip("/")
    if base.startswith("https://"):
        return "wss://" + base.removeprefix("https://") + path
    return "ws://" + base.removeprefix("http://") + path


def create_app(settings: WebSettings | None = None) -> FastAPI:
    settings = settings or WebSettings()

    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        # trust_env=False: a proxy set in the environment must never see patient data bound for the hub.
        async with httpx.AsyncClient(base_url=settings.hub_url, timeout=10.0, trust_env=False) as client:
            app.state.hub = client
            yield

    app = FastAPI(title="ARTEMIS web-ui", lifespan=lifespan, docs_url=None, redoc_url=None)

    @app.middleware("http")
    async def security_headers(
        request: Request, call_next: Callable[[Request], Awaitable[Response]]
    ) -> Response:
        response = await call_next(request)
        if not request.url.path.startswith("/api/"):
            # This server's own answers are dated by it; the API's by the hub, or not at all (a 502).
            response.headers.setdefault("Date", formatdate(usegmt=True))
            response.headers["Content-Security-Policy"] = CONTENT_SECURITY_POLICY
            # A tablet must pick up a fixed app after a reload, not a cached broken one.
            response.headers["Cache-Control"] = "no-cache"
        response.headers["X-Content-Type-Options"] = "nosniff"
        response.headers["Referrer-Policy"] = "no-referrer"
        return response

    @app.websocket("/api/{path:path}")
    async def relay_ws(websocket: WebSocket, path: str) -> None:
        # Browsers cannot set headers on a websocket, so the app sends ?token=; the hop to the hub
        # carries it as a header instead, which keeps it out of the hub's access log.
        params = [(k, v) for k, v in websocket.query_params.multi_items() if k != "token"]
        token = websocket.query_params.get("token")
        authorization = f"Bearer {token}" if token else websocket.headers.get("authorization")
        query = urlencode(params)
        upstream_url = hub_ws_url(settings.hub_url, f"/api/{path}" + (f"?{query}" if query else ""))
        await _relay_websocket(websocket, upstream_url, authorization)

    @app.api_route(
        "/api/{path:path}", methods=["GET", "POST", "PUT", "PATCH", "DELETE"], include_in_schema=False
    )
    async def relay(path: str, request: Request) -> Response:
        client: httpx.AsyncClient = request.app.state.hub
        headers = {k: v for k, v in request.headers.items() if k.lower() not in _HOP_BY_HOP}
        try:
            upstream = await client.request(
                request.method,
                f"/api/{path}",
                params=request.query_params,
                headers=headers,
                content=await request.body(),
            )
        except httpx.HTTPError as exc:
            return Response(
                f'{{"detail": "hub unreachable: {type(exc).__name__}"}}', 502, media_type="application/json"
            )
        out_headers = {k: v for k, v in upstream.headers.items() if k.lower() not in _HOP_BY_HOP}
        return Response(upstream.content, upstream.status_code, headers=out_headers)

    @app.get("/healthz", include_in_schema=False)
    def healthz() -> dict[str, str]:
        return {"status": "ok"}

    app.mount("/", StaticFiles(directory=settings.static_dir, html=True), name="static")
    return app


async def _relay_websocket(websocket: WebSocket, upstream_url: str, authorization: str | None) -> None:
    """Pipe text frames both ways; the hub's refusal or absence becomes a close code the app can act on.

    The browser's handshake is accepted first so that it always receives a close code with a
    reason (a refused handshake reaches JavaScript only as an anonymous 1006).
    """
    await websocket.accept()
    headers = {"Authorization": authorization} if authorization else None
    try:
        upstream = await connect(
            upstream_url,
            additional_headers=headers,
            proxy=None,  # never through an environment proxy (see the HTTP relay)
            open_timeout=5,
            max_size=16 * 1024 * 1024,  # a long track batch is larger than the 1 MiB default
            compression=None,
        )
    except InvalidStatus as exc:
        code = WS_POLICY_VIOLATION if exc.response.status_code in (401, 403) else WS_TRY_AGAIN_LATER
        await websocket.close(code=code, reason=f"hub refused the stream ({exc.response.status_code})")
        return
    except (OSError, TimeoutError, websockets.exceptions.WebSocketException) as exc:
        await websocket.close(code=WS_TRY_AGAIN_LATER, reason=f"hub unreachable: {type(exc).__name__}")
        return
    async with upstream:
        await _pipe_both_ways(websocket, upstream)


async def _pipe_both_ways(websocket: WebSocket, upstream: ClientConnection) -> None:
    async def down() -> None:
        async for message in upstream:
            if isinstance(message, bytes):
                await websocket.send_bytes(message)
            else:
                await websocket.send_text(message)

    async def up() -> None:
        while True:
            message = await websocket.receive()
            if message["type"] == "websocket.disconnect":
                return
            if message.get("text") is not None:
                await upstream.send(message["text"])
            elif message.get("bytes") is not None:
                await upstream.send(message["bytes"])

    tasks = {asyncio.create_task(down()), asyncio.create_task(up())}
    done, pending = await asyncio.wait(tasks, return_when=asyncio.FIRST_COMPLETED)
    for task in pending:
        task.cancel()
    for task in pending:
        with contextlib.suppress(asyncio.CancelledError, ConnectionClosed, WebSocketDisconnect, RuntimeError):
            await task
    for task in done:
        if (exc := task.exception()) is not None and not isinstance(
            exc, ConnectionClosed | WebSocketDisconnect | RuntimeError
        ):
            log.warning("stream relay ended: %r", exc)
    # The hub went away (restart, crash) or closed normally: tell the tablet why, so it reconnects.
    close_code = upstream.close_code
    if close_code == WS_POLICY_VIOLATION:
        code, reason = WS_POLICY_VIOLATION, upstream.close_reason or "token refused"
    elif close_code in (None, 1000, 1001, 1005, 1006, 1011, 1012):
        code, reason = WS_TRY_AGAIN_LATER, "hub closed the stream"
    else:
        code, reason = WS_TRY_AGAIN_LATER, upstream.close_reason or "hub closed the stream"
    with contextlib.suppress(RuntimeError, WebSocketDisconnect):
        await websocket.close(code=code, reason=reason)
