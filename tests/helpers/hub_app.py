"""A real hub app in-process for the hub's tests: its own database, no triage-api and no peers."""

from collections.abc import Iterator
from contextlib import contextmanager

from fastapi.testclient import TestClient

from artemis_hub.config import HubSettings
from artemis_hub.main import create_app
from artemis_shared.zenoh_session import ZenohSettings
from helpers.hub import TOKENS
from helpers.processes import free_port


@contextmanager
def hub_client(database_url: str, incident_id: str = "inc", tokens: str = TOKENS) -> Iterator[TestClient]:
    """The hub with its lifespan run (ingest and triage workers too). Nothing listens at its triage
    URL, so victims wait for triage; its Zenoh listens on a free loopback port of its own."""
    settings = HubSettings(
        database_url=database_url,
        tokens=tokens,
        incident_id=incident_id,
        triage_url=f"http://127.0.0.1:{free_port()}",
        zenoh=ZenohSettings(listen=[f"tcp/127.0.0.1:{free_port()}"]),
    )
    with TestClient(create_app(settings)) as test_client:
        yield test_client
