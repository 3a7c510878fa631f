"""Robots hear each other's arrivals over real Zenoh on 127.0.0.1 and do not walk up to the same person."""

import math
import time
from pathlib import Path

import zenoh
from helpers.hub import detection
from helpers.processes import free_port, wait_until
from helpers.scripted_body import CONFIG, BlinkingBody, NoZenoh, PersonAhead

from artemis_robot.config import RobotSettings
from artemis_robot.control.approach import Phase
from artemis_robot.localisation.dead_reckoning import Pose
from artemis_robot.mission.agent import SearchMission
from artemis_robot.mission.location_report import LocationOnlyHandler
from artemis_robot.reporting.outbox import Outbox
from artemis_robot.search.coverage import CoverageMap
from artemis_robot.search.peer_finds import PeerFinds
from artemis_robot.search.planners import FarthestPointPlanner
from artemis_robot.search.revisit import sight_passes_near
from artemis_shared.keys import encode_message, key_for, robot_key
from artemis_shared.zenoh_session import ZenohSettings, close_session, open_session


def test_a_line_of_sight_near_a_reached_person_is_that_person() -> None:
    people = [(5.0, 0.3)]
    assert sight_passes_near((0.0, 0.0), 0.0, 6.0, people, 1.0)  # straight at them
    assert not sight_passes_near((0.0, 0.0), math.pi, 6.0, people, 1.0)  # looking away
    assert not sight_passes_near((0.0, 0.0), 0.0, 2.0, people, 1.0)  # someone nearer, in front of them
    assert not sight_passes_near((0.0, 0.0), math.pi / 2, 6.0, people, 1.0)
    assert not sight_passes_near((0.0, 0.0), 0.0, 6.0, [], 1.0)


def _robot_session(hub_endpoint: str) -> zenoh.Session:
    """A robot's session as its default settings open it, pointed at the hub."""
    settings = RobotSettings().zenoh.model_copy(update={"connect": [hub_endpoint]})
    return open_session(settings)


def test_a_robot_learns_where_its_peers_reached_people_and_ignores_its_own() -> None:
    """Both robots reach each other only through the hub's endpoint, as in the demo and on a site
    without a router: peers that did not listen never heard each other."""
    endpoint = f"tcp/127.0.0.1:{free_port()}"
    hub = open_session(ZenohSettings(listen=[endpoint]))
    first, second = _robot_session(endpoint), _robot_session(endpoint)
    peers = PeerFinds(second, "inc", "rb")
    try:
        theirs = detection("ra", "p1", 1, 4.0, 6.0)

        def heard() -> bool:
            first.put(key_for(theirs), encode_message(theirs))
            return peers.positions() == [(4.0, 6.0)]

        # Peers need a moment to meet; a resent detection changes nothing.
        wait_until(heard, 10, "robot b to hear robot a's arrival")
        ours = detection("rb", "p1", 2, 9.0, 9.0)
        first.put(key_for(ours), encode_message(ours))
        first.put(robot_key("inc", "rx", "detection"), b'{"kind": "detection", "seq": "x"}')
        relabelled = detection("rc", "p7", 1, 1.0, 1.0)
        first.put(robot_key("inc", "rd", "detection"), encode_message(relabelled))  # wrong key
        later = detection("rc", "p9", 2, 2.0, 3.0)  # sent last: once it is heard, the rest was too

        def heard_later() -> bool:
            first.put(key_for(later), encode_message(later))
            return len(peers.positions()) > 1

        wait_until(heard_later, 10, "the detection sent last")
        time.sleep(0.2)
        assert sorted(peers.positions()) == [(2.0, 3.0), (4.0, 6.0)]
    finally:
        peers.close()
        for session in (second, first, hub):
            close_session(session)


def _lifetime(outbox: Outbox, earlier: bool) -> tuple[BlinkingBody, PersonAhead, SearchMission]:
    """One run of the robot process: a mission at the start, facing a person 1.5 m ahead, that
    reports through ``outbox``; ``earlier``: it knows what the outbox kept, as the runner wires it."""
    body, detector = BlinkingBody(echo_m=0.8), PersonAhead(range_m=1.5)
    peers = PeerFinds(NoZenoh(), "demo", "r1", earlier=outbox.finds() if earlier else None)
    agent = SearchMission(
        body, FarthestPointPlanner(), detector, LocationOnlyHandler("demo", "r1"),  # type: ignore[arg-type]
        CoverageMap(10.0, 10.0), ("demo", "r1"), outbox.put, outbox.next_seq,
        start=Pose(1.0, 1.0, 0.0), config=CONFIG, peers=peers,
    )  # fmt: skip
    agent.calibrate()
    detector.sees = True
    for _ in range(5):
        agent.tick()
    return body, detector, agent


def _detections(outbox: Outbox) -> list[str]:
    return [p.key for p in outbox.due(time.time() + 1) if p.key.endswith("/detection")]


def test_a_restarted_robot_does_not_walk_up_again_to_a_person_it_reached_before(tmp_path: Path) -> None:
    """The hub has acknowledged the first run's detection, so nothing of it is sent again: only the
    outbox's note of the find tells the second run that the person ahead is already reported."""
    path = tmp_path / "r1.outbox.sqlite"
    outbox = Outbox(path, max_messages=1000)
    _body, _eyes, first = _lifetime(outbox, earlier=True)
    assert len(first.found) == 1 and len(_detections(outbox)) == 1
    outbox.acknowledge([p.seq for p in outbox.due(time.time() + 1)])
    outbox.close()

    outbox = Outbox(path, max_messages=1000)  # the process restarted
    try:
        assert outbox.finds() == {first.found[0].encounter_id: first.found[0].position}
        _body, _eyes, second = _lifetime(outbox, earlier=True)
        assert second.found == [] and _detections(outbox) == []
        assert second.state.phase is Phase.SEARCH  # the sighting started no approach
    finally:
        outbox.close()


def test_only_located_detections_are_kept_as_finds(tmp_path: Path) -> None:
    outbox = Outbox(tmp_path / "r1.outbox.sqlite", max_messages=1000)
    try:
        outbox.put(detection("r1", "p1", 1, 4.0, 6.0))
        outbox.put(detection("r1", "p2", 2, 0.0, 0.0).model_copy(update={"position": None}))
        outbox.put(detection("r1", "p1", 3, 4.5, 6.0))  # the same person placed again: the newest
        assert outbox.finds() == {"r1-p1": (4.5, 6.0)}
        peers = PeerFinds(NoZenoh(), "inc", "r1", earlier=outbox.finds())
        assert peers.positions() == [(4.5, 6.0)]
    finally:
        outbox.close()
