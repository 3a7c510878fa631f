"""What a merge carries to the survivor (a responder's acuity) and what its undo takes back, while
triage-api goes on answering in between, as it does at a live incident."""

from helpers.hub import vitals
from sqlalchemy import select
from sqlalchemy.orm import Session, sessionmaker

from artemis_hub.assessment.service import override
from artemis_hub.database.core import transaction
from artemis_hub.ingest.service import store_batch
from artemis_hub.triage.service import triage_pending
from artemis_hub.victim.merge import merge, split_observation, undo_merge
from artemis_hub.victim.models import Merge, Victim, VictimState
from artemis_hub.victim.service import load, set_responder_state
from artemis_shared.triage import MciCategory, TriageRequest, TriageResponse

MODEL_SAYS = TriageResponse(
    acuity=2,
    probabilities={1: 0.1, 2: 0.6, 3: 0.1, 4: 0.1, 5: 0.1},
    mci_category="immediate",
    rules_fired=[],
    model={"name": "m", "version": "1", "sha256": "0" * 64},
)


class AlwaysAnswers:
    """triage-api, up: the same answer whatever it is asked."""

    def assess(self, request: TriageRequest) -> TriageResponse:
        return MODEL_SAYS

    def close(self) -> None:
        pass


def _triaged_victims(factory: sessionmaker[Session], robots: int) -> list[int]:
    """One victim per robot, each triaged by the model; no positions, so nothing auto-merges."""
    with transaction(factory) as session:
        store_batch(session, "inc", [vitals(f"r{n}", "a", 1, heart_rate_bpm=80 + n) for n in range(robots)])
    assert triage_pending(factory, AlwaysAnswers(), "inc").assessed == robots
    with factory() as session:
        return list(session.scalars(select(Victim.id).order_by(Victim.id)))


def _carry_answer_and_undo(factory: sessionmaker[Session], survivor_id: int, other_id: int) -> Victim:
    """A medic judges the other report less urgent than the model did; it is merged into the
    survivor, triage-api answers for the merged inputs, and a responder undoes the merge."""
    with transaction(factory) as session:
        other = load(session, other_id)
        assert other is not None
        override(session, other, acuity=4, category=MciCategory.DELAYED, actor="medic-1", reason="walks")
    with transaction(factory) as session:
        survivor, other = load(session, survivor_id), load(session, other_id)
        assert survivor is not None and other is not None
        record = merge(session, survivor, other, reason="same person", actor="medic-1")
        assert (survivor.acuity, survivor.acuity_source) == (4, "responder")  # carried
        merge_id = record.id
    assert triage_pending(factory, AlwaysAnswers(), "inc").assessed == 1  # the survivor's new inputs
    with transaction(factory) as session:
        undo_merge(session, session.get_one(Merge, merge_id), actor="medic-1", reason="two people")
    triage_pending(factory, AlwaysAnswers(), "inc")
    with factory() as session:
        survivor = load(session, survivor_id)
        assert survivor is not None
        return survivor


def test_undoing_a_merge_takes_back_the_carried_acuity_though_the_model_answered_since(
    session_factory: sessionmaker[Session],
) -> None:
    a_id, b_id = _triaged_victims(session_factory, 2)
    a = _carry_answer_and_undo(session_factory, a_id, b_id)
    # B's medic never saw A: A is back at the model's level, and the model's answers apply again
    assert (a.acuity, a.acuity_source) == (2, "model")


def test_a_second_merge_undone_takes_back_its_carry_as_the_first_did(
    session_factory: sessionmaker[Session],
) -> None:
    a_id, b_id, c_id = _triaged_victims(session_factory, 3)
    _carry_answer_and_undo(session_factory, a_id, b_id)
    a = _carry_answer_and_undo(session_factory, a_id, c_id)  # the first undo's row is no judgement of A's
    assert (a.acuity, a.acuity_source) == (2, "model")


def test_splitting_off_the_report_a_merge_brought_takes_back_what_it_carried(
    session_factory: sessionmaker[Session],
) -> None:
    a_id, b_id = _triaged_victims(session_factory, 2)
    with transaction(session_factory) as session:  # a medic found B dead
        b = load(session, b_id)
        assert b is not None
        override(session, b, acuity=5, category=MciCategory.EXPECTANT, actor="medic-1", reason="no breath")
        set_responder_state(session, b, VictimState.DECEASED, actor="medic-1")
    with transaction(session_factory) as session:
        a, b = load(session, a_id), load(session, b_id)
        assert a is not None and b is not None
        merge(session, a, b, reason="same person", actor="medic-1")
        assert (a.state, a.acuity) == (VictimState.DECEASED, 5)  # carried
    with transaction(session_factory) as session:  # two people after all: B's report split off
        a = load(session, a_id)
        assert a is not None
        (b_report,) = [o for o in a.observations if o.robot_id == "r1"]
        split_observation(session, a, b_report.id, actor="medic-1", reason="two people")
    with session_factory() as session:
        a = load(session, a_id)
        assert a is not None
        # A was never found dead: back on the route at the model's level, as an undo would leave it
        assert (a.state, a.acuity, a.acuity_source) == (VictimState.TRIAGED, 2, "model")


def _judge(factory: sessionmaker[Session], victim_id: int, acuity: int, state: VictimState | None) -> None:
    with transaction(factory) as session:
        victim = load(session, victim_id)
        assert victim is not None
        category = MciCategory.EXPECTANT if acuity == 5 else MciCategory.IMMEDIATE
        override(session, victim, acuity=acuity, category=category, actor="medic-1", reason="seen")
        if state is not None:
            set_responder_state(session, victim, state, actor="medic-1")


def _chain_and_split(factory: sessionmaker[Session], a_id: int, b_id: int, z_id: int) -> int:
    """B merged into A, A into Z, then B's report split off Z; the id of the merge of A into Z."""
    with transaction(factory) as session:
        a, b, z = load(session, a_id), load(session, b_id), load(session, z_id)
        assert a is not None and b is not None and z is not None
        merge(session, a, b, reason="same person", actor="medic-1")
        record = merge(session, z, a, reason="same person", actor="medic-1")
    with transaction(factory) as session:
        z = load(session, z_id)
        assert z is not None
        (b_report,) = [o for o in z.observations if o.robot_id == "r1"]
        split_observation(session, z, b_report.id, actor="medic-1", reason="two people")
    return record.id


def _judgement(factory: sessionmaker[Session], victim_id: int) -> tuple[object, ...]:
    with factory() as session:
        victim = load(session, victim_id)
        assert victim is not None
        robots = sorted(o.robot_id for o in victim.observations)
        return victim.merged_into_id, robots, VictimState(victim.state), victim.acuity, victim.acuity_source


def test_a_report_split_off_a_chain_of_merges_takes_its_judgement_with_it(
    session_factory: sessionmaker[Session],
) -> None:
    a_id, b_id, z_id = _triaged_victims(session_factory, 3)
    _judge(session_factory, b_id, 5, VictimState.DECEASED)  # B found dead, carried to A, then to Z
    _chain_and_split(session_factory, a_id, b_id, z_id)
    # Z (with A's report) was never found dead; B's report is B again, as the medic left it
    assert _judgement(session_factory, z_id) == (None, ["r0", "r2"], VictimState.TRIAGED, 2, "model")
    assert _judgement(session_factory, b_id) == (None, ["r1"], VictimState.DECEASED, 5, "responder")


def test_a_split_down_a_chain_leaves_the_survivor_what_its_other_reports_justify(
    session_factory: sessionmaker[Session],
) -> None:
    a_id, b_id, z_id = _triaged_victims(session_factory, 3)
    _judge(session_factory, a_id, 3, VictimState.REACHED)  # A's own medic
    _judge(session_factory, b_id, 1, VictimState.TREATED)  # more urgent, and later: carried up
    a_into_z = _chain_and_split(session_factory, a_id, b_id, z_id)
    # A's report is still Z's, and so is what A's medic found
    assert _judgement(session_factory, z_id) == (None, ["r0", "r2"], VictimState.REACHED, 3, "responder")
    with transaction(session_factory) as session:  # then A is someone else too
        undo_merge(session, session.get_one(Merge, a_into_z), actor="medic-1", reason="two people")
    assert _judgement(session_factory, z_id) == (None, ["r2"], VictimState.TRIAGED, 2, "model")
    assert _judgement(session_factory, a_id) == (None, ["r0"], VictimState.REACHED, 3, "responder")
