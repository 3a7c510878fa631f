"""What a merge carries over: a responder's judgement of either report is the person's.

Without this, a medic marks "reached" (or overrides to ESI 1) on one robot's report, someone merges
that report into the other robot's earlier one, and the person is back on the route at the model's
acuity. So the survivor takes the absorbed victim's responder acuity when it has none of its own or a
less urgent one, and its responder state when that is the later mark. Every carry is a new row tied
to the merge, and undoing the merge undoes the carry unless a responder has acted since.
"""

from datetime import UTC, datetime

from sqlalchemy.orm import Session

from artemis_hub.assessment.service import responder_row
from artemis_hub.victim.models import (
    RESPONDER_STATES,
    Merge,
    Victim,
    VictimState,
)
from artemis_hub.victim.service import assessment_history, log_state_change, state_changes
from artemis_shared.triage import MciCategory

_NEVER = datetime.min.replace(tzinfo=UTC)


def carry_judgement(session: Session, survivor: Victim, absorbed: Victim, merge: Merge) -> None:
    _carry_acuity(session, survivor, absorbed, merge)
    _carry_state(session, survivor, absorbed, merge)


def revert_carry(session: Session, survivor: Victim, merge: Merge, *, actor: str) -> None:
    _revert_state(session, survivor, merge, actor)
    _revert_acuity(session, survivor, merge, actor)


def _carry_acuity(session: Session, survivor: Victim, absorbed: Victim, merge: Merge) -> None:
    if absorbed.acuity_source != "responder" or absorbed.acuity is None or absorbed.mci_category is None:
        return
    ours = survivor.acuity if survivor.acuity_source == "responder" else None
    if ours is not None and ours <= absorbed.acuity:
        return  # two responders' judgements: the more urgent stands
    reason = f"a responder's acuity of #{absorbed.id}, merged into this victim"
    category = MciCategory(absorbed.mci_category)
    responder_row(
        session, survivor, "merge-carried", absorbed.acuity, category, merge.actor, reason, merge.id
    )
    session.flush()  # a revert in the same transaction must see it


def _carry_state(session: Session, survivor: Victim, absorbed: Victim, merge: Merge) -> None:
    if absorbed.state not in RESPONDER_STATES:
        return
    if survivor.state in RESPONDER_STATES and _last_mark_at(session, survivor) >= _last_mark_at(
        session, absorbed
    ):
        return  # both marked: the later mark is the newer news of the person
    note = f"carried over from #{absorbed.id} (merged in)"
    log_state_change(
        session, survivor, VictimState(absorbed.state), actor=merge.actor, note=note, merge_id=merge.id
    )


def _revert_state(session: Session, survivor: Victim, merge: Merge, actor: str) -> None:
    marks = state_changes(session, survivor.id)
    last = marks[-1] if marks else None
    if last is None or last.merge_id != merge.id or last.to_state != survivor.state:
        return  # not carried by this merge, or a responder has marked the victim since
    note = f"merge with #{merge.absorbed_id} undone"
    log_state_change(
        session, survivor, VictimState(last.from_state), actor=actor, note=note, merge_id=merge.id
    )


def _revert_acuity(session: Session, survivor: Victim, merge: Merge, actor: str) -> None:
    rows = assessment_history(session, survivor.id)
    if not rows or rows[-1].merge_id != merge.id or rows[-1].source != "merge-carried":
        return  # nothing carried, or a responder or the model has judged since
    own = rows[-2] if len(rows) > 1 else None
    if own is None:
        survivor.acuity = survivor.mci_category = survivor.acuity_source = None
        if survivor.state == VictimState.TRIAGED:
            survivor.state = VictimState.UNASSESSED
        return
    reason = f"merge with #{merge.absorbed_id} undone: back to this victim's own acuity"
    category = MciCategory(own.mci_category)
    responder_row(session, survivor, "merge-undone", own.acuity, category, actor, reason, merge.id)
    survivor.acuity_source = "model" if own.source == "model" else "responder"


def _last_mark_at(session: Session, victim: Victim) -> datetime:
    marks = state_changes(session, victim.id)
    return marks[-1].at if marks else _NEVER
