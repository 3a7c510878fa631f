"""The hub's triage-api client: what it makes of answers it cannot use."""

import httpx
import pytest

from artemis_hub.triage.client import TriageClient, TriageUnavailableError
from artemis_shared.triage import TriageRequest

REQUEST = TriageRequest(age_years=40, heart_rate_bpm=120)


def _answering(status: int, body: bytes) -> TriageClient:
    transport = httpx.MockTransport(lambda request: httpx.Response(status, content=body))
    return TriageClient("http://127.0.0.1:1", timeout_s=1.0, transport=transport)


def test_an_answer_in_another_form_is_an_unavailable_triage_naming_the_field() -> None:
    client = _answering(200, b'{"acuity": 7, "probabilities": {}, "mci_category": "immediate"}')
    with pytest.raises(TriageUnavailableError, match="unreadable here: acuity"):
        client.assess(REQUEST)


def test_an_answer_that_is_not_json_is_an_unavailable_triage() -> None:
    with pytest.raises(TriageUnavailableError, match="unreadable here"):
        _answering(200, b"<html>proxy error</html>").assess(REQUEST)


def test_a_refused_request_holds_back_only_itself() -> None:
    with pytest.raises(TriageUnavailableError) as refused:
        _answering(422, b'{"detail": "age_years"}').assess(REQUEST)
    assert refused.value.this_request_only and not refused.value.no_model


@pytest.mark.parametrize("status", [502, 504])
def test_a_proxy_that_cannot_reach_triage_api_means_it_is_down_for_everyone(status: int) -> None:
    with pytest.raises(TriageUnavailableError) as down:
        _answering(status, b"<html>Bad Gateway</html>").assess(REQUEST)
    assert not down.value.this_request_only and not down.value.no_model
