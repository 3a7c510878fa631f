"""The FHIR export as an EMS integrator reads it: valid R4 (fhir.resources' R4B models, plus the R4 id
rule they do not check), profile codes, identifiers, merges and what is left out."""

import re
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from fastapi.testclient import TestClient
from fhir.resources.R4B.bundle import Bundle
from helpers.hub import ADMIN, EMS, RESPONDER, bearer, detection, encounter, report
from helpers.hub_app import hub_client

from artemis_shared.messages import Measurement, RobotMessage, VitalsReading

R4_ID = re.compile(r"[A-Za-z0-9\-.]{1,64}")  # R4B's models check the characters, not the length


@contextmanager
def _hub(database: Path, incident_id: str = "inc") -> Iterator[TestClient]:
    with hub_client(f"sqlite:///{database}", incident_id) as test_client:
        yield test_client


def _ingest(client: TestClient, *messages: RobotMessage) -> None:
    body = "[" + ",".join(m.model_dump_json() for m in messages) + "]"
    headers = bearer(ADMIN) | {"content-type": "application/json"}
    response = client.post("/api/v1/ingest", content=body, headers=headers)
    assert response.status_code == 200, response.text


def _reading(incident_id: str, name: str, seq: int, **values: Measurement) -> VitalsReading:
    return VitalsReading(**encounter("r1", name, incident_id), seq=seq, sensor="radar", **values)


def _export(client: TestClient, path: str) -> dict[str, Any]:
    """The bundle, once it has passed the parser an EMS system would use."""
    response = client.get(f"/api/v1{path}/fhir", headers=bearer(EMS))
    assert response.status_code == 200, response.text
    bundle: dict[str, Any] = response.json()
    Bundle.model_validate(bundle)
    ids = [bundle["id"]] + [e["resource"]["id"] for e in bundle["entry"]]
    assert [i for i in ids if not R4_ID.fullmatch(i)] == []
    return bundle


def _by_id(bundle: dict[str, Any]) -> dict[str, dict[str, Any]]:
    return {e["resource"]["id"]: e["resource"] for e in bundle["entry"]}


def test_an_incident_id_the_hub_accepts_gives_a_valid_bundle_id(tmp_path: Path) -> None:
    for incident_id in ("mci_north", "x" * 64):  # "_" and the length pass the hub's id rule, not FHIR's
        with _hub(tmp_path / f"{incident_id[:9]}.db", incident_id) as client:
            _ingest(client, detection("r1", "a", 1, 3, 3, incident_id))
            first = _export(client, f"/incidents/{incident_id}")["id"]
            assert _export(client, f"/incidents/{incident_id}")["id"] == first  # stable across exports


def test_spo2_carries_the_loinc_code_the_r4_vital_signs_profile_requires(tmp_path: Path) -> None:
    with _hub(tmp_path / "hub.db") as client:
        _ingest(
            client, detection("r1", "a", 1, 4, 7), _reading("inc", "a", 2, spo2_pct=Measurement(value=91))
        )
        spo2 = _by_id(_export(client, "/victims/1"))["v1-59408-5"]
    assert {(c["system"], c["code"]) for c in spo2["code"]["coding"]} == {
        ("http://loinc.org", "59408-5"),
        ("http://loinc.org", "2708-6"),
    }
    assert spo2["valueQuantity"]["code"] == "%"


def test_a_blood_pressure_half_missing_still_gives_both_components(tmp_path: Path) -> None:
    only_systolic = _reading("inc", "a", 2, systolic_bp_mmhg=Measurement(value=90))
    diastolic_failed = _reading(
        "inc",
        "a",
        3,
        systolic_bp_mmhg=Measurement(value=88),
        diastolic_bp_mmhg=Measurement(absent_reason="error"),
    )
    with _hub(tmp_path / "hub.db") as client:
        _ingest(client, detection("r1", "a", 1, 4, 7), only_systolic, diastolic_failed)
        panels = [r for i, r in _by_id(_export(client, "/victims/1")).items() if i.endswith("-bp")]
    absent = [
        [c["dataAbsentReason"]["coding"][0] for c in p["component"] if "dataAbsentReason" in c]
        for p in panels
    ]
    reasons = [[(c["code"], c["display"]) for c in a] for a in absent]
    assert [len(p["component"]) for p in panels] == [2, 2]
    assert sorted(reasons) == [[("error", "Error")], [("unknown", "Unknown")]]


def _heart_rate_identifier(client: TestClient, incident_id: str) -> dict[str, str]:
    _ingest(
        client,
        detection("r1", "a", 1, 4, 7, incident_id),
        _reading(incident_id, "a", 2, heart_rate_bpm=Measurement(value=120)),
    )
    (identifier,) = _by_id(_export(client, "/victims/1"))["v1-8867-4"]["identifier"]
    assert _by_id(_export(client, "/victims/1"))["v1-8867-4"]["identifier"] == [identifier]  # stable
    return dict(identifier)


def test_two_incidents_first_readings_do_not_share_an_identifier(tmp_path: Path) -> None:
    # A receiver dedupes on Observation.identifier (conditional create): a shared one would drop
    # the second incident's patient's heart rate as a resend of the first's.
    identifiers = []
    for incident_id in ("north", "south"):
        with _hub(tmp_path / f"{incident_id}.db", incident_id) as client:
            identifiers.append(_heart_rate_identifier(client, incident_id))
    assert identifiers[0] != identifiers[1]


def test_two_incidents_first_victims_do_not_share_a_full_url(tmp_path: Path) -> None:
    # Every hub's first victim is victim-1: a receiver holding both incidents' bundles took one
    # fullUrl for one resource, and so two people for one.
    urls = []
    for incident_id in ("north", "south"):
        with _hub(tmp_path / f"{incident_id}.db", incident_id) as client:
            _ingest(client, detection("r1", "a", 1, 4, 7, incident_id))
            for path in ("/victims/1", f"/incidents/{incident_id}"):
                entries = _export(client, path)["entry"]
                urls.append({e["fullUrl"] for e in entries if e["resource"]["resourceType"] == "Patient"})
    assert urls[0] == urls[1] and urls[2] == urls[3]  # a victim's own bundle and the incident's agree
    assert urls[0].isdisjoint(urls[2])


def test_the_stated_age_travels_and_an_unknown_one_is_left_out(tmp_path: Path) -> None:
    with _hub(tmp_path / "hub.db") as client:
        _ingest(client, report("r1", "a", 1, 4, 7, age_years=7), report("r1", "b", 2, 30, 30))
        bundle = _by_id(_export(client, "/incidents/inc"))
    observations = [r for r in bundle.values() if r["resourceType"] == "Observation"]
    ages = {r["subject"]["reference"]: r for r in observations if r["code"]["coding"][0]["code"] == "30525-0"}
    assert list(ages) == ["Patient/victim-1"]  # not the 90 years triage reads an unknown age as
    assert ages["Patient/victim-1"]["valueQuantity"] == {
        "value": 7,
        "unit": "a",
        "system": "http://unitsofmeasure.org",
        "code": "a",
    }


def _merged_pair(client: TestClient) -> None:
    """Victim 2, triaged red, folded by a responder into victim 1."""
    _ingest(client, detection("r1", "a", 1, 4, 7), detection("r1", "b", 2, 5, 8))
    override = {"acuity": 1, "mci_category": "immediate", "reason": "RR over 30"}
    assert (
        client.post("/api/v1/victims/2/override", headers=bearer(RESPONDER), json=override).status_code == 200
    )
    merge = {"other_victim_id": 2, "reason": "the same person"}
    merged = client.post("/api/v1/victims/1/merge", headers=bearer(RESPONDER), json=merge)
    assert merged.status_code == 200, merged.text


def test_a_merged_victim_points_to_the_one_it_became_and_back(tmp_path: Path) -> None:
    with _hub(tmp_path / "hub.db") as client:
        _merged_pair(client)
        absorbed = _by_id(_export(client, "/victims/2"))
        survivor = _by_id(_export(client, "/incidents/inc"))["victim-1"]
    identifier = {"system": "urn:artemis:incident:inc:victim"}
    assert absorbed["victim-2"]["active"] is False
    assert absorbed["victim-2"]["link"] == [
        {"other": {"type": "Patient", "identifier": identifier | {"value": "1"}, "display": "Victim 1"},
         "type": "replaced-by"}
    ]  # fmt: skip
    assert survivor["link"][0]["type"] == "replaces"
    assert survivor["link"][0]["other"]["identifier"] == identifier | {"value": "2"}
    assert absorbed["mci-2"]["status"] == "inactive"  # the survivor's colour is the one to act on


def test_an_undone_merge_leaves_no_link(tmp_path: Path) -> None:
    with _hub(tmp_path / "hub.db") as client:
        _merged_pair(client)
        split = {"merge_id": 1, "reason": "two people after all"}
        assert (
            client.post("/api/v1/victims/1/split", headers=bearer(RESPONDER), json=split).status_code == 200
        )
        bundle = _by_id(_export(client, "/incidents/inc"))
    assert "link" not in bundle["victim-1"] and "link" not in bundle["victim-2"]
    assert bundle["victim-2"]["active"] is True


def _literal_references(node: Any) -> Iterator[str]:
    if isinstance(node, dict):
        if isinstance(node.get("reference"), str):
            yield node["reference"]
        for value in node.values():
            yield from _literal_references(value)
    elif isinstance(node, list):
        for value in node:
            yield from _literal_references(value)


def test_every_literal_reference_resolves_inside_the_bundle(tmp_path: Path) -> None:
    full = _reading(
        "inc",
        "a",
        2,
        heart_rate_bpm=Measurement(value=128),
        systolic_bp_mmhg=Measurement(value=85),
        diastolic_bp_mmhg=Measurement(value=50),
    )
    with _hub(tmp_path / "hub.db") as client:
        _ingest(client, detection("r1", "a", 1, 4, 7), full, report("r1", "a", 3, 4, 7, age_years=70))
        _merged_pair_elsewhere(client)
        bundle = _export(client, "/incidents/inc")
    full_urls = {e["fullUrl"] for e in bundle["entry"]}
    base = bundle["entry"][0]["fullUrl"].rsplit("/", 2)[0]
    assert {f"{base}/{r}" for r in _literal_references(bundle)} <= full_urls


def _merged_pair_elsewhere(client: TestClient) -> None:
    _ingest(client, detection("r1", "c", 4, 40, 40))
    _ingest(client, detection("r2", "d", 5, 40.3, 40.2))  # another robot, 0.4 m away: auto-merged
