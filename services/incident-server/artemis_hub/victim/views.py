"""REST: victims, most urgent first, and what responders do about them."""

from typing import Annotated

from fastapi import APIRouter, Body, HTTPException, Query, Response
from sqlalchemy.orm import Session, sessionmaker

from artemis_hub.assessment import service as assessments
from artemis_hub.auth.models import Principal
from artemis_hub.config import HubSettings
from artemis_hub.database.core import transaction
from artemis_hub.deps import MAX_ID, Actor, FactoryDep, Reader, RowId, SessionDep, SettingsDep
from artemis_hub.event.service import lock_event_order
from artemis_hub.fhir.service import bundle, victim_resources
from artemis_hub.observation.models import DetectionRecord
from artemis_hub.victim import merge as merges
from artemis_hub.victim.duplicates import possible_duplicates
from artemis_hub.victim.models import (
    AcuityConfirm,
    AcuityOverride,
    KeepApartRequest,
    Merge,
    MergeRequest,
    Page,
    Reopen,
    SplitRequest,
    StateChange,
    Victim,
    VictimDetail,
    VictimState,
    VictimSummary,
)
from artemis_hub.victim.service import (
    detail,
    emit_victim,
    list_victims,
    load,
    reopen,
    set_responder_state,
    summaries,
)
from artemis_shared.timeutil import utc_now

router = APIRouter(tags=["victims"])


def _victim(session: Session, victim_id: int, incident_id: str) -> Victim:
    victim = load(session, victim_id)
    if victim is None or victim.incident_id != incident_id:
        raise HTTPException(404, f"no victim {victim_id}")
    return victim


@router.get("/victims", response_model=Page[VictimSummary])
def read_victims(
    session: SessionDep,
    settings: SettingsDep,
    _who: Reader,
    state: Annotated[list[VictimState] | None, Query(description="only these states")] = None,
    limit: Annotated[int, Query(ge=1, le=500)] = 100,
    offset: Annotated[int, Query(ge=0, le=MAX_ID)] = 0,
) -> Page[VictimSummary]:
    victims, total = list_victims(session, settings.incident_id, states=state, limit=limit, offset=offset)
    return Page(items=summaries(session, victims), total=total, limit=limit, offset=offset)


@router.get("/victims/{victim_id}", response_model=VictimDetail)
def read_victim(victim_id: RowId, session: SessionDep, settings: SettingsDep, _who: Reader) -> VictimDetail:
    return _detail(session, _victim(session, victim_id, settings.incident_id), settings)


def _detail(session: Session, victim: Victim, settings: HubSettings) -> VictimDetail:
    """The victim as a tablet shows it, with the other reports that may be this person."""
    duplicates = possible_duplicates(session, victim, floor_m=settings.duplicate_hint_radius_m)
    return detail(session, victim, possible_duplicates=duplicates)


@router.get("/victims/{victim_id}/fhir")
def read_victim_fhir(
    victim_id: RowId, session: SessionDep, settings: SettingsDep, _who: Reader
) -> dict[str, object]:
    """FHIR R4 Bundle (collection): Patient, vital-signs Observations, triage Observation + Flag, Location."""
    victim = detail(session, _victim(session, victim_id, settings.incident_id))
    return bundle(
        victim_resources(victim), f"victim-{victim_id}", utc_now().isoformat(), settings.incident_id
    )


@router.get(
    "/detections/{detection_id}/snapshot.jpg",
    response_class=Response,
    responses={200: {"content": {"image/jpeg": {}}}},
)
def read_snapshot(detection_id: RowId, session: SessionDep, _who: Reader) -> Response:
    record = session.get(DetectionRecord, detection_id)
    if record is None or record.snapshot_jpeg is None:
        raise HTTPException(404, f"no snapshot for detection {detection_id}")
    return Response(
        record.snapshot_jpeg, media_type="image/jpeg", headers={"Cache-Control": "private, max-age=3600"}
    )


def _act(
    factory: sessionmaker[Session],
    settings: HubSettings,
    victim_id: RowId,
    who: Principal,
    action: str,
    body: AcuityConfirm
    | AcuityOverride
    | StateChange
    | Reopen
    | MergeRequest
    | KeepApartRequest
    | SplitRequest,
) -> VictimDetail:
    try:
        with transaction(factory) as session:
            lock_event_order(session)  # before the victims' rows (see event.service)
            victim = _victim(session, victim_id, settings.incident_id)
            _apply_action(session, victim, who, action, body)
            emit_victim(session, victim)
    except (ValueError, merges.MergeError) as exc:
        raise HTTPException(409, str(exc)) from exc
    with factory() as session:
        return _detail(session, _victim(session, victim_id, settings.incident_id), settings)


def _apply_action(session: Session, victim: Victim, who: Principal, action: str, body: object) -> None:
    if victim.merged_into_id is not None:  # a tablet that has not seen the merge yet
        raise ValueError(
            f"victim {victim.id} was merged into victim {victim.merged_into_id}: act on that one"
        )
    match action, body:
        case "confirm", AcuityConfirm(reason=reason, acuity=seen):
            assessments.confirm(session, victim, actor=who.name, reason=reason, seen=seen)
        case "override", AcuityOverride(acuity=acuity, mci_category=category, reason=reason):
            assessments.override(
                session, victim, acuity=acuity, category=category, actor=who.name, reason=reason
            )
        case "state", StateChange(state=state, note=note):
            set_responder_state(session, victim, state, actor=who.name, note=note)
        case "reopen", Reopen(note=note):
            reopen(session, victim, actor=who.name, note=note)
        case "merge", MergeRequest(other_victim_id=other_id, reason=reason):
            other = _victim(session, other_id, victim.incident_id)
            merges.merge(session, victim, other, reason=reason, actor=who.name)
        case "keep-apart", KeepApartRequest(other_victim_id=other_id, reason=reason):
            other = _victim(session, other_id, victim.incident_id)
            merges.keep_apart(session, victim, other, actor=who.name, reason=reason)
        case "split", SplitRequest(merge_id=merge_id, observation_id=observation_id, reason=reason):
            _split(session, victim, who, (merge_id, observation_id), reason)


def _split(
    session: Session, victim: Victim, who: Principal, which: tuple[int | None, int | None], reason: str
) -> None:
    merge_id, observation_id = which
    if (merge_id is None) == (observation_id is None):
        raise ValueError("give exactly one of merge_id or observation_id")
    if merge_id is not None:
        record = session.get(Merge, merge_id)
        if record is None or record.survivor_id != victim.id:
            raise ValueError(f"merge {merge_id} did not fold anyone into victim {victim.id}")
        merges.undo_merge(session, record, actor=who.name, reason=reason)
    else:
        assert observation_id is not None
        merges.split_observation(session, victim, observation_id, actor=who.name, reason=reason)


@router.post("/victims/{victim_id}/confirm", response_model=VictimDetail)
def confirm_acuity(
    victim_id: RowId, body: AcuityConfirm, factory: FactoryDep, settings: SettingsDep, who: Actor
) -> VictimDetail:
    return _act(factory, settings, victim_id, who, "confirm", body)


@router.post("/victims/{victim_id}/override", response_model=VictimDetail)
def override_acuity(
    victim_id: RowId, body: AcuityOverride, factory: FactoryDep, settings: SettingsDep, who: Actor
) -> VictimDetail:
    return _act(factory, settings, victim_id, who, "override", body)


@router.post("/victims/{victim_id}/state", response_model=VictimDetail)
def change_state(
    victim_id: RowId, body: StateChange, factory: FactoryDep, settings: SettingsDep, who: Actor
) -> VictimDetail:
    return _act(factory, settings, victim_id, who, "state", body)


@router.post("/victims/{victim_id}/reopen", response_model=VictimDetail)
def reopen_victim(
    victim_id: RowId,
    factory: FactoryDep,
    settings: SettingsDep,
    who: Actor,
    body: Annotated[Reopen | None, Body()] = None,
) -> VictimDetail:
    """Undo reached / treated / transported / deceased / not_found: the victim waits again (409 if
    no responder had marked it). The body (an optional note) may be left out."""
    return _act(factory, settings, victim_id, who, "reopen", body or Reopen())


@router.post("/victims/{victim_id}/merge", response_model=VictimDetail)
def merge_victims(
    victim_id: RowId, body: MergeRequest, factory: FactoryDep, settings: SettingsDep, who: Actor
) -> VictimDetail:
    return _act(factory, settings, victim_id, who, "merge", body)


@router.post("/victims/{victim_id}/keep-apart", response_model=VictimDetail)
def keep_victims_apart(
    victim_id: RowId, body: KeepApartRequest, factory: FactoryDep, settings: SettingsDep, who: Actor
) -> VictimDetail:
    """Two reports are two people (a responder saw both): never merged, nor offered as one, again."""
    return _act(factory, settings, victim_id, who, "keep-apart", body)


@router.post("/victims/{victim_id}/split", response_model=VictimDetail)
def split_victim(
    victim_id: RowId, body: SplitRequest, factory: FactoryDep, settings: SettingsDep, who: Actor
) -> VictimDetail:
    return _act(factory, settings, victim_id, who, "split", body)
