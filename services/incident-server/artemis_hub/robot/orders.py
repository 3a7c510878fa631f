"""Sending the command post's standing orders to robots over Zenoh.

An order is sent when it changes and again after every ingest batch holding a status of that robot
(``IngestWorker``), so delivery needs no acknowledgement: a robot that missed the change hears the
order within one status period, and the robot's ``mode`` ("held") tells the tablet it obeyed.
"""

from typing import Any

from artemis_shared.keys import hub_order_key
from artemis_shared.messages import RobotOrder


class OrderSender:
    def __init__(self, zenoh_session: Any) -> None:
        self._zenoh = zenoh_session

    def send(self, order: RobotOrder) -> None:
        self._zenoh.put(hub_order_key(order.incident_id, order.robot_id), order.model_dump_json())
