"""FHIR R4 bundles for EMS systems: Patient (linked across merges), vital-signs Observations (LOINC),
the stated age, what the interview learned (chief complaint, AVPU), triage, Location.

Codes from ../shared/docs/triage-references.md: LOINC vital signs, NEMSIS v3.5 eScene.08 for the MCI
colour. The site frame is local metres, not WGS84, so positions travel as an extension rather than
Location.position (which must be latitude/longitude).
"""

import hashlib
import re
from typing import Any

from artemis_hub.victim.models import MergeRead, VictimDetail, VictimState, VitalsRead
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

# FHIR's id datatype; the hub's own ids allow "_", and up to 64 characters before a prefix is added.
FHIR_ID = re.compile(r"[A-Za-z0-9\-.]{1,64}")

# field -> (LOINC code, display, UCUM unit)
VITAL_CODES: dict[str, tuple[str, str, str]] = {
    "heart_rate_bpm": ("8867-4", "Heart rate", "/min"),
    "resp_rate_per_min": ("9279-1", "Respiratory rate", "/min"),
    "spo2_pct": ("59408-5", "Oxygen saturation in Arterial blood by Pulse oximetry", "%"),
    "temperature_c": ("8310-5", "Body temperature", "Cel"),
}
# The R4 vital-signs profile for oxygen saturation requires this LOINC coding; 59408-5 (pulse
# oximetry) alone fails it, so SpO2 carries both, as US Core does.
SPO2_PROFILE_CODE = ("2708-6", "Oxygen saturation in Arterial blood")
AGE = ("30525-0", "Age")
# data-absent-reason displays (terminology.hl7.org): a receiver shows them, not our codes.
ABSENT_DISPLAY = {
    "not-performed": "Not Performed",
    "error": "Error",
    "unknown": "Unknown",
    "not-applicable": "Not Applicable",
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


def fhir_id(text: str) -> str:
    """``text`` if it is a FHIR id, else a stable one: its safe characters and a digest of the
    whole, so two texts differing only in unsafe characters stay apart."""
    if FHIR_ID.fullmatch(text):
        return text
    digest = hashlib.sha256(text.encode()).hexdigest()[:12]
    return f"{re.sub(r'[^A-Za-z0-9.-]', '-', text)[:51]}-{digest}"


def identifier_system(incident_id: str, kind: str) -> str:
    # Row ids restart with each hub's database: without the incident, two incidents' vitals 1 share
    # an identifier and a receiver's conditional create drops the second person's reading.
    return f"{ARTEMIS}:incident:{incident_id}:{kind}"


def _absent(reason: str) -> dict[str, Any]:
    return _concept(ABSENT, reason, ABSENT_DISPLAY.get(reason, reason))


def _vital_code(code: tuple[str, str]) -> dict[str, Any]:
    concept = _concept(LOINC, *code)
    if code[0] == VITAL_CODES["spo2_pct"][0]:
        concept["coding"].append(
            {"system": LOINC, "code": SPO2_PROFILE_CODE[0], "display": SPO2_PROFILE_CODE[1]}
        )
    return concept


def _vital_sign(
    subject: tuple[str, str], vitals: VitalsRead, code: tuple[str, str], ident: str
) -> dict[str, Any]:
    patient, incident_id = subject
    return {
        "resourceType": "Observation",
        "id": ident,
        "status": "final",
        "identifier": [
            {"system": identifier_system(incident_id, "vitals"), "value": f"{vitals.id}:{code[0]}"}
        ],
        "category": [_concept(OBS_CATEGORY, "vital-signs", "Vital Signs")],
        "code": _vital_code(code),
        "subject": _ref("Patient", patient),
        "effectiveDateTime": vitals.created_at.isoformat(),
        "device": {"display": vitals.sensor},
    }


def _quantity(value: float, unit: str) -> dict[str, Any]:
    return {"value": round(value, 2), "unit": unit, "system": UCUM, "code": unit}


def _absent_reason(vitals: VitalsRead, field: str) -> str | None:
    reason: str | None = vitals.measurements.get(field, {}).get("absent_reason")
    return reason


def vital_observations(subject: tuple[str, str], vitals: VitalsRead) -> list[dict[str, Any]]:
    """One Observation per vital measured (or declared absent), and a BP panel with components;
    ``subject`` is the Patient's id and the incident's."""
    resources = []
    for field, (code, display, unit) in VITAL_CODES.items():
        value, absent = getattr(vitals, field), _absent_reason(vitals, field)
        if value is None and absent is None:
            continue
        obs = _vital_sign(subject, vitals, (code, display), f"v{vitals.id}-{code}")
        obs |= (
            {"valueQuantity": _quantity(value, unit)}
            if value is not None
            else {"dataAbsentReason": _absent(absent or "unknown")}
        )
        resources.append(obs)
    if (panel := _bp_panel(subject, vitals)) is not None:
        resources.append(panel)
    return resources


def _bp_panel(subject: tuple[str, str], vitals: VitalsRead) -> dict[str, Any] | None:
    # The R4 blood-pressure profile needs both components (vs-3: a value or why there is none), so a
    # reading with only one half, or only reasons, still says what became of the other.
    if all(getattr(vitals, f) is None and _absent_reason(vitals, f) is None for f in BP_PARTS):
        return None
    components = []
    for field, code in BP_PARTS.items():
        value = getattr(vitals, field)
        components.append(
            {"code": _concept(LOINC, *code)}
            | (
                {"valueQuantity": _quantity(value, "mm[Hg]")}
                if value is not None
                else {"dataAbsentReason": _absent(_absent_reason(vitals, field) or "unknown")}
            )
        )
    return _vital_sign(subject, vitals, BP_PANEL, f"v{vitals.id}-bp") | {"component": components}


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
        avpu["dataAbsentReason"] = _absent("not-performed" if unasked else "unknown")
    return [*resources, avpu]


def age_observation(patient: str, victim: VictimDetail) -> list[dict[str, Any]]:
    """The age the robot was told, in years: EMS picks pediatric or adult care by it. None is left
    out, never the older age triage reads an unknown one as."""
    if victim.age_years is None:
        return []
    code = _concept(LOINC, *AGE)
    return [_survey(patient, victim, "age", code) | {"valueQuantity": _quantity(victim.age_years, "a")}]


def triage_resources(patient: str, victim: VictimDetail) -> list[dict[str, Any]]:
    """The acuity as an Observation, and the MCI colour as a Flag: the colour a responder's mark
    says (deceased: black, as the board and the casualty count show it), else the triage's."""
    resources = [] if victim.acuity is None else [_acuity(patient, victim)]
    if (colour := _colour(victim)) is not None:
        resources.append(
            {
                "resourceType": "Flag",
                "id": f"mci-{victim.id}",
                # merged away: the survivor's flag is the one to act on
                "status": "inactive" if victim.merged_into_id is not None else "active",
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


def _patient_identifier(incident_id: str, victim_id: int) -> dict[str, str]:
    return {"system": identifier_system(incident_id, "victim"), "value": str(victim_id)}


def _merge_link(victim: VictimDetail, merge: MergeRead) -> dict[str, Any] | None:
    # By identifier, not a literal reference: the other record is never in this bundle (the incident
    # bundle leaves merged-away victims out, and a victim's own bundle holds only that victim).
    if merge.undone_at is not None:
        return None
    if merge.absorbed_id == victim.id:
        other, kind = merge.survivor_id, "replaced-by"
    elif merge.survivor_id == victim.id:
        other, kind = merge.absorbed_id, "replaces"
    else:
        return None
    identifier = _patient_identifier(victim.incident_id, other)
    return {
        "other": {"type": "Patient", "identifier": identifier, "display": f"Victim {other}"},
        "type": kind,
    }


def patient_resource(victim: VictimDetail) -> dict[str, Any]:
    """The Patient, linked to the records a merge folded into it or it into: a receiver that
    imported both then retires its copy of the one merged away (FHIR's merge pattern)."""
    merged_away = victim.merged_into_id is not None
    patient: dict[str, Any] = {
        "resourceType": "Patient",
        "id": f"victim-{victim.id}",
        "active": not merged_away and victim.state not in ("deceased", "not_found"),
        "identifier": [_patient_identifier(victim.incident_id, victim.id)],
        "gender": "unknown",
        "deceasedBoolean": victim.state == "deceased",
    }
    if links := [link for m in victim.merges if (link := _merge_link(victim, m)) is not None]:
        patient["link"] = links
    return patient


def victim_resources(victim: VictimDetail) -> list[dict[str, Any]]:
    patient = f"victim-{victim.id}"
    resources = [patient_resource(victim)]
    for vitals in victim.vitals:
        resources.extend(vital_observations((patient, victim.incident_id), vitals))
    resources.extend(age_observation(patient, victim))
    resources.extend(interview_observations(patient, victim))
    resources.extend(triage_resources(patient, victim))
    if (location := location_resource(victim)) is not None:
        resources.append(location)
    return resources


def bundle(
    resources: list[dict[str, Any]], bundle_id: str, timestamp: str, incident_id: str
) -> dict[str, Any]:
    # The incident is in the base: every hub's first victim is victim-1, and a receiver holding two
    # incidents' bundles takes one fullUrl for one resource.
    base = f"{FULL_URL_BASE}/{fhir_id(incident_id)}"
    return {
        "resourceType": "Bundle",
        "id": fhir_id(bundle_id),
        "type": "collection",
        "timestamp": timestamp,
        "entry": [{"fullUrl": f"{base}/{r['resourceType']}/{r['id']}", "resource": r} for r in resources],
    }
