"""HTTP client for triage-api. The hub knows it only through the shared triage contract."""

from typing import Protocol

import httpx
from pydantic import ValidationError

from artemis_shared.triage import TriageRequest, TriageResponse


class TriageUnavailableError(Exception):
    """triage-api gave no acuity: unreachable, or up without a model (``no_model``), or it refused
    this one request (``this_request_only``: the next victim's may well succeed)."""

    def __init__(self, reason: str, *, no_model: bool = False, this_request_only: bool = False) -> None:
        super().__init__(reason)
        self.no_model = no_model
        self.this_request_only = this_request_only


# A proxy's word that triage-api behind it is unreachable: it is down for every victim, not only for
# this one's request (taken so, each pass asked it once per victim waiting).
_GATEWAY_DOWN = (502, 504)


class Assessor(Protocol):
    def assess(self, request: TriageRequest) -> TriageResponse: ...


class TriageClient:
    def __init__(self, base_url: str, timeout_s: float, transport: httpx.BaseTransport | None = None) -> None:
        self._http = httpx.Client(base_url=base_url, timeout=timeout_s, transport=transport)

    def assess(self, request: TriageRequest) -> TriageResponse:
        try:
            response = self._http.post(
                "/v1/triage",
                content=request.model_dump_json(exclude_none=True),
                headers={"content-type": "application/json"},
            )
        except httpx.HTTPError as exc:
            raise TriageUnavailableError(f"triage-api unreachable: {exc.__class__.__name__}") from exc
        if response.status_code == 503:
            raise TriageUnavailableError(f"triage-api: {response.text[:200]}", no_model=True)
        if response.status_code in _GATEWAY_DOWN:
            raise TriageUnavailableError(f"triage-api unreachable behind a proxy: {response.status_code}")
        if response.status_code != 200:
            raise TriageUnavailableError(
                f"triage-api answered {response.status_code}: {response.text[:200]}", this_request_only=True
            )
        try:
            return TriageResponse.model_validate_json(response.content)
        except ValidationError as exc:  # another contract version, say: no acuity, and the victim says why
            first = exc.errors()[0]
            where = ".".join(str(part) for part in first["loc"]) or "body"
            raise TriageUnavailableError(
                f"triage-api's answer is unreadable here: {where}: {first['msg']}"
            ) from exc

    def close(self) -> None:
        self._http.close()
