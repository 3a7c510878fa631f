"""Logging shared by the HTTP services: bearer tokens never reach a log file."""

import logging
import re

import uvicorn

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


def serve(config: uvicorn.Config) -> None:
    """Run uvicorn with tokens redacted (its Config has set up its loggers by now)."""
    server = uvicorn.Server(config)
    for name in ("uvicorn.access", "uvicorn.error"):
        logging.getLogger(name).addFilter(RedactTokens())
    server.run()
