"""HTTP ingest for robots without a Zenoh link (the same store-once path, acknowledged in the reply)."""

from collections.abc import Sequence
from typing import Annotated

from fastapi import APIRouter, Body, HTTPException, Request, Response

from artemis_hub.auth.models import Role
from artemis_hub.database.core import transaction
from artemis_hub.deps import Admin, FactoryDep, Ingester, SettingsDep
from artemis_hub.ingest.service import store_batch
from artemis_shared.http_errors import validation_detail
from artemis_shared.messages import AnyRobotMessage, HubAck, RobotMessage

router = APIRouter(tags=["ingest"])
MAX_HTTP_BATCH = 1000


@router.post(
    "/ingest",
    response_model=HubAck,
    responses={
        204: {"description": "an empty batch: nothing to store or acknowledge"},
        413: {"description": "more than 1000 messages"},
    },
)
def ingest(
    messages: Annotated[list[AnyRobotMessage], Body(max_length=MAX_HTTP_BATCH)],
    request: Request,
    factory: FactoryDep,
    settings: SettingsDep,
    who: Ingester,
) -> HubAck | Response:
    """Store messages of one robot; the reply is sent only after the commit, so it is the ack."""
    if not messages:  # nothing to ack, and no robot to name (a token's name need not be a robot id)
        return Response(status_code=204)
    robot_ids = {m.robot_id for m in messages}
    if len(robot_ids) > 1:
        raise HTTPException(422, _another_robot(messages))
    if who.role == Role.ROBOT and robot_ids - {who.name}:
        raise HTTPException(403, f"robot token {who.name!r} may only send its own messages")
    if any(m.incident_id != settings.incident_id for m in messages):
        raise HTTPException(422, _another_incident(messages, settings.incident_id))
    with transaction(factory) as session:
        fresh = store_batch(session, settings.incident_id, messages, settings.merge_policy())
    if fresh:  # as the Zenoh ingest does: tablets told, and triage asked now, not at its next retry
        request.app.state.after_store(fresh)
    return HubAck(robot_id=robot_ids.pop(), seqs=sorted({m.seq for m in messages}), hub_id=settings.hub_id)


def _another_robot(messages: Sequence[RobotMessage]) -> list[dict[str, object]]:
    """The hub's 422 form (errors.py): the first message from another robot, by its field."""
    first = messages[0].robot_id
    index = next(i for i, m in enumerate(messages) if m.robot_id != first)
    msg = (
        f"one robot's messages per request: message 0 is {first!r}'s, this one {messages[index].robot_id!r}'s"
    )
    return validation_detail([{"type": "value_error", "loc": ("body", index, "robot_id"), "msg": msg}])


def _another_incident(messages: Sequence[RobotMessage], incident_id: str) -> list[dict[str, object]]:
    """The hub's 422 form: the first message of another incident. Acked as before (200, no seqs), a
    robot set up with the wrong incident id resent them forever, lost to the command post unawares."""
    index, message = next((i, m) for i, m in enumerate(messages) if m.incident_id != incident_id)
    msg = f"this hub serves incident {incident_id!r}: this message is for {message.incident_id!r}"
    return validation_detail([{"type": "value_error", "loc": ("body", index, "incident_id"), "msg": msg}])


@router.get("/hub/stats")
def hub_stats(request: Request, _who: Admin) -> dict[str, object]:
    ingest_worker = getattr(request.app.state, "ingest", None)
    return {"ingest": ingest_worker.stats.snapshot() if ingest_worker else None}
