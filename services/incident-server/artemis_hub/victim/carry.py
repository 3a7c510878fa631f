"""What a merge carries over: a responder's judgement of either report is the person's.

Without this, a medic marks "reached" (or overrides to ESI 1) on one robot's report, someone merges
that report into the other robot's earlier one, and the person is back on the route at the model's
acuity. So the survivor takes the absorbed victim's responder acuity when it has none of its own or a
less urgent one, and its responder state when that is the later mark. Every carry is a new row tied
to the merge, and undoing the merge undoes the carry unless a responder has acted since.
"""

from datetime import UTC, datetime

from sqlalchemy import select
from sqlalchemy.orm import Session

from artemis_hub.assessment.models import Assessment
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


def recarry(session: Session, survivor: Victim, absorbed: Victim, merge: Merge, *, actor: str) -> None:
    """The absorbed victim's judgement changed since the merge (a merge into it emptied by a split):
    what the merge carried from it is taken back and carried again from what it holds now, so the
    survivor keeps only what its remaining reports justify."""
    marks = state_changes(session, survivor.id)
    if marks and marks[-1].merge_id == merge.id and absorbed.state != survivor.state:
        _revert_state(session, survivor, merge, actor)
        _carry_state(session, survivor, absorbed, merge)
    carried = _merge_rows(session, survivor, merge)
    if carried and carried[-1].source == "merge-carried" and not _holds(absorbed, carried[-1]):
        _revert_acuity(session, survivor, merge, actor)
        _carry_acuity(session, survivor, absorbed, merge)


def _holds(victim: Victim, row: Assessment) -> bool:
    judged = victim.acuity_source == "responder"
    return judged and (victim.acuity, victim.mci_category) == (row.acuity, row.mci_category)


def _merge_rows(session: Session, survivor: Victim, merge: Merge) -> list[Assessment]:
    return [r for r in assessment_history(session, survivor.id) if r.merge_id == merge.id]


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
    if survivor.state in RESPONDER_STATES and _last_mark_at(session, survivor, merge) >= _last_mark_at(
        session, absorbed, merge
    ):
        return  # both marked: the later mark is the newer news of the person
    note = f"carried over from #{absorbed.id} (merged in)"
    log_state_change(
        session, survivor, VictimState(absorbed.state), actor=merge.actor, note=note, merge_id=merge.id
    )


def _revert_state(session: Session, survivor: Victim, merge: Merge, actor: str) -> None:
    marks = state_changes(session, survivor.id)
    ours = [m for m in marks if m.merge_id == merge.id]
    if not ours or marks[-1] is not ours[-1] or ours[-1].to_state != survivor.state:
        return  # not carried by this merge, or a responder has marked the victim since
    own = VictimState(ours[0].from_state)  # before its first carry: a split may have redone it since
    if own == survivor.state:
        return  # taken back already
    note = f"merge with #{merge.absorbed_id} undone"
    log_state_change(session, survivor, own, actor=actor, note=note, merge_id=merge.id)


def _revert_acuity(session: Session, survivor: Victim, merge: Merge, actor: str) -> None:
    rows = assessment_history(session, survivor.id)
    ours = [i for i, r in enumerate(rows) if r.merge_id == merge.id]
    if not ours or rows[ours[-1]].source != "merge-carried":
        return  # nothing carried, or taken back already (a split redid it)
    before, since = _in_force(session, rows[: ours[0]]), _in_force(session, rows[ours[-1] + 1 :])
    # The model's answers since never replaced the carried acuity (a responder's stands): only a
    # responder's judgement since keeps it, else the survivor would keep another person's for good.
    if any(r.source != "model" for r in since):
        return
    own = _own_acuity(before, [r for r in rows[ours[0] :] if r.source == "model"])
    if own is None:
        survivor.acuity = survivor.mci_category = survivor.acuity_source = None
        if survivor.state == VictimState.TRIAGED:
            survivor.state = VictimState.UNASSESSED
        return
    reason = f"merge with #{merge.absorbed_id} undone: back to this victim's own acuity"
    category = MciCategory(own.mci_category)
    responder_row(session, survivor, "merge-undone", own.acuity, category, actor, reason, merge.id)
    survivor.acuity_source = "model" if own.source == "model" else "responder"


def _in_force(session: Session, rows: list[Assessment]) -> list[Assessment]:
    """The rows but those of merges undone (what they carried, and what their undo put back), and of
    a merge whose carry a split redid, all but its newest carry: the history as if they had never been."""
    merge_ids = {r.merge_id for r in rows if r.merge_id is not None}
    if not merge_ids:
        return rows
    undone = _undone(session, merge_ids)
    newest = {r.merge_id: r for r in rows if r.merge_id is not None}
    return [
        r
        for r in rows
        if r.merge_id is None
        or (r.merge_id not in undone and r is newest[r.merge_id] and r.source == "merge-carried")
    ]


def _undone(session: Session, merge_ids: set[int]) -> set[int]:
    if not merge_ids:
        return set()
    return set(session.scalars(select(Merge.id).where(Merge.id.in_(merge_ids), Merge.undone_at.is_not(None))))


def _own_acuity(before: list[Assessment], since: list[Assessment]) -> Assessment | None:
    """The survivor's acuity without the carry: its last responder judgement (a merge's carry still in
    force counts), which stands over the model; else the model's newest answer (``since`` holds
    model answers only)."""
    judged = [r for r in before if r.source != "model"]
    if judged:
        return judged[-1]
    answers = [*before, *since]
    return answers[-1] if answers else None


def _last_mark_at(session: Session, victim: Victim, merge: Merge) -> datetime:
    """When a responder last marked the victim, but for what a merge undone did, or what this merge
    carried and took back (a split redoing it): neither is news of the person."""
    marks = state_changes(session, victim.id)
    undone = _undone(session, {m.merge_id for m in marks if m.merge_id is not None})
    real = [m for m in marks if m.merge_id != merge.id and m.merge_id not in undone]
    return real[-1].at if real else _NEVER
