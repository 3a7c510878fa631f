"""Two robots share coverage over real Zenoh on 127.0.0.1: the second does not search the first's ground."""

import json
import math
import time

from helpers.processes import free_port, wait_until

from artemis_robot.search.coverage import CoverageMap
from artemis_robot.search.planners import FarthestPointPlanner
from artemis_robot.search.shared import CoverageShare, coverage_key
from artemis_shared.zenoh_session import ZenohSettings, close_session, open_session

FOV, REACH = math.radians(72), 5.0


def test_a_peer_marks_what_the_other_robot_saw_and_plans_elsewhere() -> None:
    endpoint = f"tcp/127.0.0.1:{free_port()}"
    first = open_session(ZenohSettings(listen=[endpoint]))
    second = open_session(ZenohSettings(connect=[endpoint]))
    map_a, map_b = CoverageMap(20, 20), CoverageMap(20, 20)
    share_a = CoverageShare(first, "t", "ra", map_a, FOV, REACH)
    share_b = CoverageShare(second, "t", "rb", map_b, FOV, REACH)
    try:
        west = [(1.0, y, 0.0) for y in range(1, 20, 2)] + [(6.0, y, 0.0) for y in range(1, 20, 2)]
        for pose in west:
            map_a.mark_footprint(pose, FOV, REACH)

        def delivered() -> bool:
            for pose in west:
                share_a.add(pose)
            share_a.exchange()
            return share_b.exchange() > 0

        # Peers need a moment to meet; a lost batch is just resent poses.
        wait_until(delivered, 10, "robot b to mark robot a's footprints")
        assert share_a.exchange() == 0  # a robot never applies its own poses
        assert map_b.seen[map_b.cell_of(8.0, 10.0)] and not map_b.seen[map_b.cell_of(18.0, 10.0)]
        assert map_b.fraction_seen() > 0.3
        goal = FarthestPointPlanner(stop_fraction=0.99, travel_weight=0.0).next_goal((10.0, 10.0), map_b)
        assert goal is not None and goal[0] > 11.0  # robot b heads for the ground nobody has seen

        # The batches the retries above still had in flight come before one sent after them (one
        # session, one link, in order): once robot b has marked that one, none is left in flight.
        first.put(coverage_key("t", "rz"), json.dumps({"poses": [[16.0, 10.0, 0.0]]}).encode())

        def flushed() -> bool:
            share_b.exchange()
            return bool(map_b.seen[map_b.cell_of(18.0, 10.0)])

        wait_until(flushed, 10, "robot b to mark a batch sent after the retries")
        before = map_b.seen.copy()
        second.put(coverage_key("t", "rx"), b'{"poses": [["not", "a", "pose"]]}')  # a malformed batch
        first.put(coverage_key("t", "rx"), b'{"poses": [["not", "a", "pose"]]}')
        time.sleep(0.3)
        assert share_b.exchange() == 0 and (map_b.seen == before).all()
    finally:
        share_a.close()
        share_b.close()
        close_session(second)
        close_session(first)
