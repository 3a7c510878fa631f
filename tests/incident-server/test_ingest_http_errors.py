"""The HTTP ingest's own refusals take the hub's 422 form: each error names its field."""

from collections.abc import Iterator

import pytest
from fastapi.testclient import TestClient
from helpers.hub import ADMIN, bearer, detection
from helpers.hub_app import hub_client


@pytest.fixture
def client(tmp_path: object) -> Iterator[TestClient]:
    with hub_client(f"sqlite:///{tmp_path}/hub.db") as test_client:
        yield test_client


def test_a_batch_of_two_robots_is_refused_naming_the_first_message_of_the_other(client: TestClient) -> None:
    messages = [detection("r1", "a", 1, 1, 1), detection("r1", "b", 2, 2, 2), detection("r2", "a", 1, 3, 3)]
    body = "[" + ",".join(m.model_dump_json() for m in messages) + "]"
    response = client.post(
        "/api/v1/ingest", content=body, headers=bearer(ADMIN) | {"content-type": "application/json"}
    )
    assert response.status_code == 422
    [error] = response.json()["detail"]
    assert (error["field"], error["loc"]) == ("2.robot_id", ["body", 2, "robot_id"])
    assert "'r1'" in error["msg"] and "'r2'" in error["msg"]


def test_a_message_of_another_incident_is_refused_naming_the_incident_this_hub_serves(
    client: TestClient,
) -> None:
    # Acked with no seqs (200), a robot set up with the wrong incident id resent them forever, unawares.
    elsewhere = detection("r1", "c", 3, 3, 3).model_copy(update={"incident_id": "inc-2"})
    messages = [detection("r1", "a", 1, 1, 1), detection("r1", "b", 2, 2, 2), elsewhere]
    headers = bearer(ADMIN) | {"content-type": "application/json"}
    body = "[" + ",".join(m.model_dump_json() for m in messages) + "]"
    response = client.post("/api/v1/ingest", content=body, headers=headers)
    assert response.status_code == 422
    [error] = response.json()["detail"]
    assert (error["field"], error["loc"]) == ("2.incident_id", ["body", 2, "incident_id"])
    assert "serves incident 'inc'" in error["msg"] and "'inc-2'" in error["msg"]
    assert client.get("/api/v1/victims", headers=bearer(ADMIN)).json()["items"] == []  # none of the batch
    response = client.post("/api/v1/ingest", content=f"[{elsewhere.model_dump_json()}]", headers=headers)
    assert (response.status_code, response.json()["detail"][0]["field"]) == (422, "0.incident_id")
