"""People the other robots have reached: so two robots do not walk up to the same victim.

Every robot already publishes a ``PersonDetection`` on arrival (for the hub); each robot also
listens to its peers' detections and treats those positions as found, exactly like its own. A
robot approaching someone a peer has just reached drops the approach and searches on, and the hub
gets one report per person instead of two it must merge. A lost or late detection only means a
second visit, which the hub's merge still catches.

A restarted robot also starts with the people it reached itself before the restart (its outbox
keeps them, reporting/outbox.py): the finds of its present run are the mission's own, kept with
their looks, so its own detections heard back over Zenoh are still ignored.
"""

import logging
import threading
from collections.abc import Mapping
from typing import Any

from pydantic import ValidationError

from artemis_shared.keys import decode_message, robot_key
from artemis_shared.messages import PersonDetection

log = logging.getLogger(__name__)


class PeerFinds:
    """Positions (site frame, metres) of people other robots reached, and this one before a
    restart (``earlier``), keyed by encounter."""

    def __init__(
        self,
        session: Any,
        incident_id: str,
        robot_id: str,
        earlier: Mapping[str, tuple[float, float]] | None = None,
    ) -> None:
        self._robot_id = robot_id
        self._lock = threading.Lock()
        self._positions: dict[str, tuple[float, float]] = dict(earlier or {})
        self._sub = session.declare_subscriber(robot_key(incident_id, "*", "detection"), self._on_detection)

    def _on_detection(self, sample: Any) -> None:
        try:
            message = decode_message(str(sample.key_expr), sample.payload.to_bytes())
        except (ValidationError, ValueError) as exc:
            log.warning("ignored a malformed peer detection: %s", exc)
            return
        if not isinstance(message, PersonDetection) or message.robot_id == self._robot_id:
            return
        if message.position is None:  # a sighting without a located person marks nothing
            return
        with self._lock:  # a replayed detection (outbox resend) lands on the same key
            self._positions[message.encounter_id] = (message.position.x_m, message.position.y_m)

    def positions(self) -> list[tuple[float, float]]:
        with self._lock:
            return list(self._positions.values())

    def close(self) -> None:
        self._sub.undeclare()
