"""Shared coverage: robots tell each other where they have looked, so no ground is searched twice.

Each robot publishes the poses from which it marked its camera footprint on
``artemis/<incident>/fleet/coverage/<robot_id>`` about once a second; every robot marks its peers'
footprints on its own map. Losing a batch only means some ground may be looked at again.
"""

import json
import logging
import threading
from typing import Any

from artemis_robot.search.coverage import CoverageMap

log = logging.getLogger(__name__)


def coverage_key(incident_id: str, robot_id: str) -> str:
    return f"artemis/{incident_id}/fleet/coverage/{robot_id}"


class CoverageShare:
    def __init__(
        self,
        session: Any,
        incident_id: str,
        robot_id: str,
        coverage: CoverageMap,
        fov_rad: float,
        reach_m: float,
    ) -> None:
        self._robot_id = robot_id
        self._coverage = coverage
        self._fov, self._reach = fov_rad, reach_m
        self._lock = threading.Lock()
        self._pending: list[list[float]] = []
        self._incoming: list[list[float]] = []
        self._pub = session.declare_publisher(coverage_key(incident_id, robot_id))
        self._sub = session.declare_subscriber(coverage_key(incident_id, "*"), self._on_peer)

    def _on_peer(self, sample: Any) -> None:
        if str(sample.key_expr).rsplit("/", 1)[-1] == self._robot_id:
            return
        try:
            poses = json.loads(sample.payload.to_bytes())["poses"]
            batch = [[float(p[0]), float(p[1]), float(p[2])] for p in poses]
        except (ValueError, KeyError, TypeError, IndexError) as exc:
            log.warning("ignored a malformed coverage batch: %s", exc)
            return
        with self._lock:
            self._incoming += batch

    def add(self, pose: tuple[float, float, float]) -> None:
        self._pending.append([round(pose[0], 2), round(pose[1], 2), round(pose[2], 3)])

    def exchange(self) -> int:
        """Send our poses, mark the peers' footprints; returns how many peer poses were applied."""
        if self._pending:
            self._pub.put(json.dumps({"poses": self._pending}).encode())
            self._pending = []
        with self._lock:
            incoming, self._incoming = self._incoming, []
        for x, y, yaw in incoming:
            self._coverage.mark_footprint((x, y, yaw), self._fov, self._reach)
        return len(incoming)

    def close(self) -> None:
        self._sub.undeclare()
        self._pub.undeclare()
