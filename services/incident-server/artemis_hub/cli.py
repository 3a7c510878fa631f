"""`artemis-hub`: run the incident server."""

import argparse
import gc
import logging

import uvicorn
from pydantic import ValidationError

from artemis_hub.config import HubSettings
from artemis_hub.main import create_app
from artemis_shared.logs import serve


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(
        prog="artemis-hub",
        description="ARTEMIS incident server: Zenoh ingest, REST API. Settings: ARTEMIS_* variables.",
    )
    parser.add_argument("--host", help="bind address (ARTEMIS_HOST, default 127.0.0.1)")
    parser.add_argument("--port", type=int, help="HTTP port (ARTEMIS_PORT, default 8000)")
    parser.add_argument("--database-url", help="SQLAlchemy URL (DATABASE_URL, default sqlite:///var/hub.db)")
    args = parser.parse_args(argv)
    overrides = {k: v for k, v in vars(args).items() if v is not None}
    try:
        settings = HubSettings(**overrides)
    except ValidationError as exc:
        problems = "; ".join(
            f"{'.'.join(map(str, e['loc'])) or 'settings'}: {e['msg']}" for e in exc.errors()
        )
        raise SystemExit(
            f"artemis-hub: bad settings: {problems} (tokens: ARTEMIS_TOKENS='role:name:token,…')"
        ) from None
    logging.basicConfig(level=logging.INFO, format="%(asctime)s hub %(levelname)s %(name)s: %(message)s")
    app = create_app(settings)
    gc.collect()
    gc.freeze()  # the app and its caches live for the process: keep full collections short
    # A 1,000-message ingest batch keeps tens of thousands of objects alive until it commits; at
    # the default threshold (700) the collector ran ~800 times per 20,000 messages, re-scanning
    # them, 15-20% of the writer's CPU. Nearly all of it is freed by reference counting when the
    # batch ends, so collect young objects every 50,000 net allocations instead.
    gc.set_threshold(50_000, 10, 10)
    serve(uvicorn.Config(app, host=settings.host, port=settings.port, log_level="info"))
