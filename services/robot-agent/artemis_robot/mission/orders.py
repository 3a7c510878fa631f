"""The command post's standing order to this robot: hold (stand still where it is), go back to
where it started, or search.

The hub sends the order when it changes and again after each of this robot's statuses, so a robot
that missed a change learns it within a status period; the newest revision wins, so an old order
arriving late changes nothing. A hold reaches the robot over the radio: it is not an emergency stop.
"""

import logging
import threading
from typing import Any

from pydantic import ValidationError

from artemis_shared.keys import hub_order_key
from artemis_shared.messages import RobotOrder

log = logging.getLogger(__name__)


class StandingOrders:
    def __init__(self, session: Any, incident_id: str, robot_id: str) -> None:
        self._ids = (incident_id, robot_id)
        self._lock = threading.Lock()
        self._order: RobotOrder | None = None
        self._sub = session.declare_subscriber(hub_order_key(incident_id, robot_id), self._on_order)

    def _on_order(self, sample: Any) -> None:
        try:
            order = RobotOrder.model_validate_json(sample.payload.to_bytes())
        except (ValidationError, ValueError) as exc:
            log.warning("ignored a malformed order: %s", exc)
            return
        self.apply(order)

    def apply(self, order: RobotOrder) -> bool:
        """Take the order if it is for this robot and newer than the one held; True if taken."""
        if (order.incident_id, order.robot_id) != self._ids:
            return False
        with self._lock:
            if self._order is not None and order.revision <= self._order.revision:
                return False
            before = self._order
            self._order = order
        if before is None or (before.hold, before.return_to_start) != (order.hold, order.return_to_start):
            why = f": {order.reason}" if order.reason else ""
            log.info("robot %s ordered to %s by %s%s", self._ids[1], _verb(order), order.ordered_by, why)
        return True

    @property
    def held(self) -> bool:
        with self._lock:
            return self._order is not None and self._order.hold

    @property
    def returning(self) -> bool:
        """Ordered back to where it started (a hold, when also ordered, is obeyed first)."""
        with self._lock:
            return self._order is not None and self._order.return_to_start

    def close(self) -> None:
        self._sub.undeclare()


def _verb(order: RobotOrder) -> str:
    if order.hold:
        return "hold where it is" + (" (then go back to its start)" if order.return_to_start else "")
    return "go back to its start" if order.return_to_start else "go on"
