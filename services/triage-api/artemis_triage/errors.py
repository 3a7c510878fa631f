"""Error answers: 422 names the field, 413 for oversize batches and bodies; never a bare 500.

FastAPI's 422 body is kept (``detail`` is a list of ``{type, loc, msg}``) so generic clients still
read it; each entry also gets ``field``, the dotted path inside the body (``items.3.spo2_pct``), and
loses ``input`` and ``ctx``, which echo the request back and may not be JSON.
"""

from typing import Any

from fastapi import Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse

from artemis_shared.triage import MAX_BATCH_ITEMS

OVERSIZE_BATCH = f"a batch holds at most {MAX_BATCH_ITEMS} items"


def _field(error: dict[str, Any]) -> str:
    loc = tuple(error.get("loc", ()))
    if error.get("type") == "json_invalid":  # its loc holds a character position, not a field
        return "body"
    path = loc[1:] if loc and loc[0] == "body" else loc
    return ".".join(str(part) for part in path) or "body"


def _is_oversize_batch(error: dict[str, Any]) -> bool:
    return error.get("type") == "too_long" and tuple(error.get("loc", ())) == ("body", "items")


async def validation_error(_: Request, exc: Exception) -> JSONResponse:
    assert isinstance(exc, RequestValidationError)
    errors = list(exc.errors())
    if any(_is_oversize_batch(e) for e in errors):
        return JSONResponse(status_code=413, content={"detail": OVERSIZE_BATCH})
    detail = [
        {
            "type": e.get("type"),
            "loc": list(e.get("loc", ())),
            "msg": e.get("msg"),
            "field": _field(e),
        }
        for e in errors
    ]
    return JSONResponse(status_code=422, content={"detail": detail})
