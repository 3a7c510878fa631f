"""`artemis-web`: serve the tablet app."""

import argparse
import logging
import re

import uvicorn

from artemis_web.config import WebSettings
from artemis_web.main import create_app

# Browsers cannot set headers on a websocket, so the stream carries the token in its query string;
# it must not end up in the access log.
_TOKEN_IN_QUERY = re.compile(r"(token=)[^&\s\"']+")


class RedactTokens(logging.Filter):
    def filter(self, record: logging.LogRecord) -> bool:
        if record.args:
            record.args = tuple(
                _TOKEN_IN_QUERY.sub(r"\1***", a) if isinstance(a, str) else a for a in record.args
            )
        record.msg = _TOKEN_IN_QUERY.sub(r"\1***", str(record.msg))
        return True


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
    config = uvicorn.Config(create_app(settings), host=settings.host, port=settings.port, log_level="info")
    server = uvicorn.Server(config)  # the Config call above set up uvicorn's loggers: filter them now
    for name in ("uvicorn.access", "uvicorn.error"):
        logging.getLogger(name).addFilter(RedactTokens())
    server.run()
