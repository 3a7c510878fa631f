"""Schemathesis over the OpenAPI spec, in process (ASGI, no network): no request gets a 5xx, and
every answer matches the status codes and schemas the spec declares. Bounded: 60 cases per operation."""

from pathlib import Path
from typing import Any

import schemathesis
from fastapi import FastAPI
from hypothesis import HealthCheck, given, settings
from schemathesis.checks import not_a_server_error
from schemathesis.specs.openapi.checks import (
    content_type_conformance,
    response_schema_conformance,
    status_code_conformance,
)

from artemis_triage.config import TriageSettings
from artemis_triage.main import create_app

# Not the "schema-valid data must be accepted" checks: the spec cannot say "at least one field"
# or "diastolic <= systolic", so some schema-valid bodies are rightly refused with 422.
CHECKS = [not_a_server_error, status_code_conformance, content_type_conformance, response_schema_conformance]


def only_the_no_model_503(
    ctx: schemathesis.CheckContext, response: schemathesis.Response, case: schemathesis.Case
) -> None:
    """Without a model the one 5xx allowed is the documented 503 the hub reads as "no model yet"."""
    if response.status_code >= 500:
        assert response.status_code == 503, response.status_code
        assert "model not loaded" in response.text  # 503s from /readyz and from every triage call


NO_MODEL_CHECKS = [only_the_no_model_503, *CHECKS[1:]]


def fuzz(app: FastAPI, max_examples: int, checks: list[Any]) -> list[str]:
    """Every operation, ``max_examples`` generated cases each (valid and invalid); the paths run."""
    schema = schemathesis.openapi.from_asgi("/openapi.json", app)
    covered = []
    for result in schema.get_all_operations():
        operation = result.ok()

        # schemathesis' own pytest decorator breaks on pytest 9.2 (it reads a removed private
        # attribute), so each operation's strategy is driven by hypothesis directly.
        @given(case=operation.as_strategy())
        @settings(max_examples=max_examples, deadline=None, suppress_health_check=list(HealthCheck))
        def check(case: schemathesis.Case) -> None:
            case.call_and_validate(checks=checks)

        check()
        covered.append(f"{operation.method.upper()} {operation.path}")
    return covered


def requests_seen(app: FastAPI, route: str, status: int) -> float:
    labels = {"method": "POST", "route": route, "status": str(status)}
    return app.state.metrics.registry.get_sample_value("artemis_triage_http_requests_total", labels) or 0.0


def test_with_a_model_no_server_errors_and_answers_match_the_spec(model_dir: Path) -> None:
    app = create_app(TriageSettings(model_dir=model_dir))
    covered = fuzz(app, max_examples=60, checks=CHECKS)
    assert {"POST /v1/triage", "POST /v1/triage/batch", "GET /v1/model", "GET /metrics"} <= set(covered)
    for route in ("/v1/triage", "/v1/triage/batch"):  # the fuzz reached both answers and refusals
        assert requests_seen(app, route, 200) > 0
        assert requests_seen(app, route, 422) > 0


def test_without_a_model_no_server_errors(tmp_path: Path) -> None:
    # An empty model folder: every triage call must be the documented 503.
    fuzz(create_app(TriageSettings(model_dir=tmp_path)), max_examples=15, checks=NO_MODEL_CHECKS)
