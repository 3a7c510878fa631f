"""The 422 answer every ARTEMIS service gives alike, whatever web framework raised it.

FastAPI's body is kept (``detail`` is a list of ``{type, loc, msg}``) so generic clients still read
it; each entry also gets ``field``, the dotted path inside the body (``items.3.spo2_pct``), and loses
``input`` and ``ctx``: they echo the request back (for one message too many, the whole batch) and
may not be JSON.
"""

from collections.abc import Iterable, Mapping
from typing import Any


def field_path(error: Mapping[str, Any]) -> str:
    loc = tuple(error.get("loc", ()))
    if error.get("type") == "json_invalid":  # its loc holds a character position, not a field
        return "body"
    path = loc[1:] if loc and loc[0] == "body" else loc
    return ".".join(str(part) for part in path) or "body"


def validation_detail(errors: Iterable[Mapping[str, Any]]) -> list[dict[str, Any]]:
    return [
        {"type": e.get("type"), "loc": list(e.get("loc", ())), "msg": e.get("msg"), "field": field_path(e)}
        for e in errors
    ]
