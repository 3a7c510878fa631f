"""Static files plus a same-origin relay of /api/* to the hub, so tablets need one address only."""

from collections.abc import AsyncIterator
from contextlib import asynccontextmanager

import httpx
from fastapi import FastAPI, Request, Response
from fastapi.staticfiles import StaticFiles

from artemis_web.config import WebSettings

_HOP_BY_HOP = {"connection", "keep-alive", "transfer-encoding", "content-length", "content-encoding", "host"}


def create_app(settings: WebSettings | None = None) -> FastAPI:
    settings = settings or WebSettings()

    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        async with httpx.AsyncClient(base_url=settings.hub_url, timeout=10.0) as client:
            app.state.hub = client
            yield

    app = FastAPI(title="ARTEMIS web-ui", lifespan=lifespan, docs_url=None, redoc_url=None)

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

    app.mount("/", StaticFiles(directory=settings.static_dir, html=True), name="static")
    return app
