"""`artemis-web`: serve the tablet app."""

import argparse
import logging

import uvicorn

from artemis_shared.logs import serve
from artemis_web.config import WebSettings
from artemis_web.main import create_app


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(
        prog="artemis-web", description="ARTEMIS responders' web app. Settings: ARTEMIS_WEB_* variables."
    )
    parser.add_argument("--host", help="bind address (ARTEMIS_WEB_HOST, default 127.0.0.1)")
    parser.add_argument("--port", type=int, help="HTTP port (ARTEMIS_WEB_PORT, default 8080)")
    parser.add_argument("--hub-url", help="incident server URL (ARTEMIS_WEB_HUB_URL)")
    args = parser.parse_args(argv)
    settings = WebSettings(**{k: v for k, v in vars(args).items() if v is not None})
    logging.basicConfig(level=logging.INFO)
    # No Date of uvicorn's own: the relay passes on the hub's (main.py), which a second would spoil.
    config = uvicorn.Config(
        create_app(settings), host=settings.host, port=settings.port, log_level="info", date_header=False
    )
    serve(config)
