"""Robots hear each other's arrivals over real Zenoh on 127.0.0.1 and do not walk up to the same person."""

import math
import time

import zenoh
from helpers.hub import detection
from helpers.processes import free_port, wait_until

from artemis_robot.config import RobotSettings
from artemis_robot.search.peer_finds import PeerFinds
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
