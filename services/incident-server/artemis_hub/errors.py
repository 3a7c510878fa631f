"""The hub's 422: each error names its ``field`` and echoes nothing back (``artemis_shared.http_errors``);
a robot batch over the ingest limit is the 413 the API documents."""

from fastapi import Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse

from artemis_hub.ingest.views import MAX_HTTP_BATCH
from artemis_shared.http_errors import validation_detail

OVERSIZE_BATCH = f"a request holds at most {MAX_HTTP_BATCH} messages"


async def validation_error(request: Request, exc: Exception) -> JSONResponse:
    assert isinstance(exc, RequestValidationError)
    errors = list(exc.errors())
    # The ingest body is the one list body: its too_long error's input is the whole batch.
    if any(e.get("type") == "too_long" and tuple(e.get("loc", ())) == ("body",) for e in errors):
        return JSONResponse(status_code=413, content={"detail": OVERSIZE_BATCH})
    return JSONResponse(status_code=422, content={"detail": validation_detail(errors)})
