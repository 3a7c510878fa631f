"""Error answers: 422 names the field (``artemis_shared.http_errors``), 413 for oversize batches and
bodies; never a bare 500."""

from typing import Any

from fastapi import Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse

from artemis_shared.http_errors import validation_detail
from artemis_shared.triage import MAX_BATCH_ITEMS

OVERSIZE_BATCH = f"a batch holds at most {MAX_BATCH_ITEMS} items"


def _is_oversize_batch(error: dict[str, Any]) -> bool:
    return error.get("type") == "too_long" and tuple(error.get("loc", ())) == ("body", "items")


async def validation_error(_: Request, exc: Exception) -> JSONResponse:
    assert isinstance(exc, RequestValidationError)
    errors = list(exc.errors())
    if any(_is_oversize_batch(e) for e in errors):
        return JSONResponse(status_code=413, content={"detail": OVERSIZE_BATCH})
    return JSONResponse(status_code=422, content={"detail": validation_detail(errors)})
