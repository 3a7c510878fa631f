"""Prometheus figures for ``GET /metrics``: requests, latency, levels answered and rules fired.

Each app owns its registry (tests build many apps in one process; a global registry would refuse
the second). Route labels use the route's template, never the raw path, so a scanner hitting random
URLs cannot grow the label set.
"""

import time
from collections import Counter as TallyCounter
from collections.abc import Mapping, Sequence
from itertools import chain
from operator import itemgetter
from typing import Any

from prometheus_client import CollectorRegistry, Counter, Gauge, Histogram, generate_latest
from prometheus_client.exposition import CONTENT_TYPE_LATEST
from starlette.types import ASGIApp, Message, Receive, Scope, Send

# Sub-millisecond resolution: the service's goal is a p99 under 5 ms.
LATENCY_BUCKETS_S = (0.0005, 0.001, 0.002, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1.0, 2.5)
UNMATCHED_ROUTE = "unmatched"
__all__ = ["CONTENT_TYPE_LATEST", "MetricsMiddleware", "TriageMetrics"]


class TriageMetrics:
    def __init__(self) -> None:
        self.registry = CollectorRegistry()
        self.requests = Counter(
            "artemis_triage_http_requests",
            "HTTP requests answered",
            ["method", "route", "status"],
            registry=self.registry,
        )
        self.latency = Histogram(
            "artemis_triage_http_request_duration_seconds",
            "Time from request to last response byte",
            ["route"],
            buckets=LATENCY_BUCKETS_S,
            registry=self.registry,
        )
        self.predictions = Counter(
            "artemis_triage_predictions",
            "Patients answered, by final acuity level",
            ["level"],
            registry=self.registry,
        )
        self.mci = Counter(
            "artemis_triage_mci_categories",
            "Patients answered, by MCI colour",
            ["category"],
            registry=self.registry,
        )
        self.rules = Counter(
            "artemis_triage_rules_fired", "Safety and MCI rules that fired", ["rule"], registry=self.registry
        )
        self.model_ready = Gauge(
            "artemis_triage_model_ready", "1 when a verified model is loaded", registry=self.registry
        )

    def observe_answers(self, answers: Sequence[Mapping[str, Any]]) -> None:
        # Tallied first (``Counter`` counts an iterator in C), then one ``labels().inc(n)`` per
        # distinct label: a labelled increment costs microseconds (label lookup, lock), which for a
        # batch of 1,000 added up to milliseconds.
        levels = TallyCounter(map(itemgetter("acuity"), answers))
        categories = TallyCounter(map(itemgetter("mci_category"), answers))
        rules = TallyCounter(chain.from_iterable(map(itemgetter("rules_fired"), answers)))
        for level, count in levels.items():
            self.predictions.labels(level=str(level)).inc(count)
        for category, count in categories.items():
            self.mci.labels(category=str(category)).inc(count)
        for rule, count in rules.items():
            self.rules.labels(rule=rule).inc(count)

    def render(self) -> bytes:
        return generate_latest(self.registry)


class MetricsMiddleware:
    """Counts and times every HTTP request (pure ASGI: no per-request task or body copy)."""

    def __init__(self, app: ASGIApp, metrics: TriageMetrics) -> None:
        self.app = app
        self.metrics = metrics

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        started = time.perf_counter()
        status = 500  # what the client gets if the app dies before answering

        async def remember_status(message: Message) -> None:
            nonlocal status
            if message["type"] == "http.response.start":
                status = message["status"]
            await send(message)

        try:
            await self.app(scope, receive, remember_status)
        finally:
            route = getattr(scope.get("route"), "path", UNMATCHED_ROUTE)
            self.metrics.requests.labels(method=scope["method"], route=route, status=str(status)).inc()
            self.metrics.latency.labels(route=route).observe(time.perf_counter() - started)
