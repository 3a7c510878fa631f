"""FHIR R4 bundles for EMS systems: Patient, vital-signs Observations (LOINC), what the interview
learned (chief complaint, AVPU), triage, Location.

Codes from ../shared/docs/triage-references.md: LOINC vital signs, NEMSIS v3.5 eScene.08 for the MCI
colour. The site frame is local metres, not WGS84, so positions travel as an extension rather than
Location.position (which must be latitude/longitude).
"""

from typing import Any

from artemis_hub.victim.models import VictimDetail, VictimState, VitalsRead
from artemis_shared.messages import InterviewStatus
from artemis_shared.triage import NEMSIS_ESCENE_08, NEMSIS_ESCENE_08_DECEASED, MciCategory

LOINC = "http://loinc.org"
UCUM = "http://unitsofmeasure.org"
OBS_CATEGORY = "http://terminology.hl7.org/CodeSystem/observation-category"
ABSENT = "http://terminology.hl7.org/CodeSystem/data-absent-reason"
NEMSIS_ESCENE_08_SYSTEM = "urn:nemsis:v3.5:eScene.08"
ARTEMIS = "urn:artemis"
# Entries need absolute URLs for relative references to resolve; .invalid never resolves (RFC 2606).
FULL_URL_BASE = "https://artemis.invalid/fhir"

# field -> (LOINC code, display, UCUM unit)
VITAL_CODES: dict[str, tuple[str, str, str]] = {
    "heart_rate_bpm": ("8867-4", "Heart rate", "/min"),
    "resp_rate_per_min": ("9279-1", "Respiratory rate", "/min"),
    "spo2_pct": ("59408-5", "Oxygen saturation in Arterial blood by Pulse oximetry", "%"),
    "temperature_c": ("8310-5", "Body temperature", "Cel"),
}
BP_PANEL = ("85354-9", "Blood pressure panel with all children optional")
BP_PARTS = {
    "systolic_bp_mmhg": ("8480-6", "Systolic blood pressure"),
    "diastolic_bp_mmhg": ("8462-4", "Diastolic blood pressure"),
}
NEMSIS_DISPLAY = {
    MciCategory.IMMEDIATE: "Red - Immediate",
    MciCategory.DELAYED: "Yellow - Delayed",
    MciCategory.MINOR: "Green - Minimal",
    MciCategory.EXPECTANT: "Gray - Expectant",
}


def _ref(kind: str, ident: str) -> dict[str, str]:
    return {"reference": f"{kind}/{ident}"}


def _concept(system: str, code: str, display: str) -> dict[str, Any]:
    return {"coding": [{"system": system, "code": code, "display": display}], "text": display}


def _vital_sign(patient: str, vitals: VitalsRead, code: tuple[str, str], ident: str) -> dict[str, Any]:
    return {
        "resourceType": "Observation",
        "id": ident,
        "status": "final",
        "identifier": [{"system": f"{ARTEMIS}:message", "value": f"{vitals.id}:{code[0]}"}],
        "category": [_concept(OBS_CATEGORY, "vital-signs", "Vital Signs")],
        "code": _concept(LOINC, *code),
        "subject": _ref("Patient", patient),
        "effectiveDateTime": vitals.created_at.isoformat(),
        "device": {"display": vitals.sensor},
    }


def _quantity(value: float, unit: str) -> dict[str, Any]:
    return {"value": round(value, 2), "unit": unit, "system": UCUM, "code": unit}


def vital_observations(patient: str, vitals: VitalsRead) -> list[dict[str, Any]]:
    """One Observation per vital measured (or declared absent), and a BP panel with components."""
    resources = []
    for field, (code, display, unit) in VITAL_CODES.items():
        value, absent = getattr(vitals, field), vitals.measurements.get(field, {}).get("absent_reason")
        if value is None and absent is None:
            continue
        obs = _vital_sign(patient, vitals, (code, display), f"v{vitals.id}-{code}")
        obs |= (
            {"valueQuantity": _quantity(value, unit)}
            if value is not None
            else {"dataAbsentReason": _concept(ABSENT, absent, absent)}
        )
        resources.append(obs)
    components = [
        {"code": _concept(LOINC, *BP_PARTS[f]), "valueQuantity": _quantity(getattr(vitals, f), "mm[Hg]")}
        for f in BP_PARTS
        if getattr(vitals, f) is not None
    ]
    if components:
        resources.append(
            _vital_sign(patient, vitals, BP_PANEL, f"v{vitals.id}-bp") | {"component": components}
        )
    return resources


def _survey(patient: str, victim: VictimDetail, ident: str, code: dict[str, Any]) -> dict[str, Any]:
    return {
        "resourceType": "Observation",
        "id": f"{ident}-{victim.id}",
        "status": "preliminary",
        "category": [_concept(OBS_CATEGORY, "survey", "Survey")],
        "code": code,
        "subject": _ref("Patient", patient),
        "effectiveDateTime": victim.updated_at.isoformat(),
    }


def interview_observations(patient: str, victim: VictimDetail) -> list[dict[str, Any]]:
    """The chief complaint in the victim's words (with its category) and the AVPU level the robot
    judged, or why it is absent: an interview cut short or not held judged nothing."""
    if victim.interview is None and victim.complaint is None and victim.mental_status is None:
        return []  # no robot has reported an interview
    resources = []
    if victim.complaint:
        said: dict[str, Any] = {"text": victim.complaint}
        if victim.complaint_category:
            said["coding"] = [{"system": f"{ARTEMIS}:complaint-category", "code": victim.complaint_category}]
        code = _concept(f"{ARTEMIS}:interview", "chief-complaint", "Chief complaint, as the robot heard it")
        resources.append(_survey(patient, victim, "complaint", code) | {"valueCodeableConcept": said})
    code = _concept(
        f"{ARTEMIS}:interview", "avpu", "Level of responsiveness (AVPU) from the robot's interview"
    )
    avpu = _survey(patient, victim, "avpu", code) | {"note": [{"text": f"interview: {victim.interview}"}]}
    if victim.mental_status:
        level = victim.mental_status
        avpu["valueCodeableConcept"] = _concept(f"{ARTEMIS}:avpu", level, level.capitalize())
    else:
        unasked = victim.interview in (InterviewStatus.CUT_SHORT, InterviewStatus.NOT_HELD)
        reason = ("not-performed", "Not Performed") if unasked else ("unknown", "Unknown")
        avpu["dataAbsentReason"] = _concept(ABSENT, *reason)
    return [*resources, avpu]


def triage_resources(patient: str, victim: VictimDetail) -> list[dict[str, Any]]:
    """The acuity as an Observation, and the MCI colour as a Flag: the colour a responder's mark
    says (deceased: black, as the board and the casualty count show it), else the triage's."""
    resources = [] if victim.acuity is None else [_acuity(patient, victim)]
    if (colour := _colour(victim)) is not None:
        resources.append(
            {
                "resourceType": "Flag",
                "id": f"mci-{victim.id}",
                "status": "active",
                "code": colour,
                "category": [_concept(f"{ARTEMIS}:flag", "mci-triage", "MCI triage colour")],
                "subject": _ref("Patient", patient),
            }
        )
    return resources


def _acuity(patient: str, victim: VictimDetail) -> dict[str, Any]:
    code = _concept(f"{ARTEMIS}:triage", "acuity", "Triage acuity level (ESI-like, 1 most urgent)")
    return _survey(patient, victim, "triage", code) | {
        "status": "preliminary" if victim.acuity_source == "model" else "final",
        "valueInteger": victim.acuity,
        "method": {"text": f"source: {victim.acuity_source}"},
    }


def _colour(victim: VictimDetail) -> dict[str, Any] | None:
    # A triage colour of "Red - Immediate" on someone a responder found dead sends an ambulance
    # to a body: the mark is the newer news.
    if victim.state == VictimState.DECEASED:
        return _concept(NEMSIS_ESCENE_08_SYSTEM, NEMSIS_ESCENE_08_DECEASED, "Black - Deceased")
    if victim.acuity is None or victim.mci_category is None:
        return None
    category = MciCategory(victim.mci_category)
    return _concept(NEMSIS_ESCENE_08_SYSTEM, NEMSIS_ESCENE_08[category], NEMSIS_DISPLAY[category])


def location_resource(victim: VictimDetail) -> dict[str, Any] | None:
    if victim.x_m is None or victim.y_m is None:
        return None
    return {
        "resourceType": "Location",
        "id": f"loc-{victim.id}",
        "status": "active",
        "mode": "instance",
        "name": f"Victim {victim.id} at site ({victim.x_m:.1f} m, {victim.y_m:.1f} m)",
        "description": f"incident {victim.incident_id}, local site frame in metres (x east, y north)",
        "extension": [
            {"url": f"{ARTEMIS}:site-position-m", "valueString": f"{victim.x_m:.2f},{victim.y_m:.2f}"}
        ],
    }


def victim_resources(victim: VictimDetail) -> list[dict[str, Any]]:
    patient = f"victim-{victim.id}"
    resources: list[dict[str, Any]] = [
        {
            "resourceType": "Patient",
            "id": patient,
            "active": victim.state not in ("deceased", "not_found"),
            "identifier": [
                {"system": f"{ARTEMIS}:incident:{victim.incident_id}:victim", "value": str(victim.id)}
            ],
            "gender": "unknown",
            "deceasedBoolean": victim.state == "deceased",
        }
    ]
    for vitals in victim.vitals:
        resources.extend(vital_observations(patient, vitals))
    resources.extend(interview_observations(patient, victim))
    resources.extend(triage_resources(patient, victim))
    if (location := location_resource(victim)) is not None:
        resources.append(location)
    return resources


def bundle(resources: list[dict[str, Any]], bundle_id: str, timestamp: str) -> dict[str, Any]:
    return {
        "resourceType": "Bundle",
        "id": bundle_id,
        "type": "collection",
        "timestamp": timestamp,
        "entry": [
            {"fullUrl": f"{FULL_URL_BASE}/{r['resourceType']}/{r['id']}", "resource": r} for r in resources
        ],
    }
