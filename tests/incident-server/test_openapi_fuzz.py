"""Schemathesis over the hub's OpenAPI spec, in process: no generated request gets a 5xx.

Bounded: 20 cases per operation, as an admin (every route reachable), on a seeded SQLite database and
on the real PostgreSQL, which unlike SQLite enforces column lengths and refuses NUL characters.
"""

import schemathesis
from fastapi.testclient import TestClient
from helpers.hub import ADMIN, TOKENS, bearer, detection, report, vitals
from helpers.processes import free_port
from hypothesis import HealthCheck, given, settings
from schemathesis.checks import not_a_server_error

from artemis_hub.config import HubSettings
from artemis_hub.main import create_app
from artemis_shared.zenoh_session import ZenohSettings


def _seeded_app(database_url: str) -> object:
    hub_settings = HubSettings(
        database_url=database_url,
        tokens=TOKENS,
        incident_id="inc",
        triage_url=f"http://127.0.0.1:{free_port()}",
        zenoh=ZenohSettings(listen=[f"tcp/127.0.0.1:{free_port()}"]),
    )
    app = create_app(hub_settings)
    messages = [
        detection("r1", "a", 1, 2, 2),
        vitals("r1", "a", 2, heart_rate_bpm=100),
        report("r1", "a", 3, 2, 2),
    ]
    body = "[" + ",".join(m.model_dump_json() for m in messages) + "]"
    TestClient(app).post(
        "/api/v1/ingest", content=body, headers=bearer(ADMIN) | {"content-type": "application/json"}
    )
    return app


def test_no_generated_request_gets_a_server_error(database_url: str) -> None:
    schema = schemathesis.openapi.from_asgi("/openapi.json", _seeded_app(database_url))
    covered = []
    for result in schema.get_all_operations():
        operation = result.ok()

        # schemathesis' pytest decorator breaks on this pytest; drive its strategy with hypothesis.
        @given(case=operation.as_strategy())
        @settings(max_examples=20, deadline=None, suppress_health_check=list(HealthCheck))
        def check(case: schemathesis.Case) -> None:
            case.call_and_validate(headers=bearer(ADMIN), checks=[not_a_server_error])

        check()
        covered.append(f"{operation.method.upper()} {operation.path}")
    assert {
        "GET /api/v1/victims",
        "POST /api/v1/victims/{victim_id}/override",
        "POST /api/v1/ingest",
        "GET /api/v1/incidents/{incident_id}/route",
    } <= set(covered)
