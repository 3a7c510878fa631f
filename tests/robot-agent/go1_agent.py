"""A search agent on a Go1 (the fake controller at 127.0.0.1:<port>), stopped by SIGTERM as
`artemis-robot` is: the signal sets the mission's stop event. Prints each status it publishes.

Run by tests/robot-agent/test_go1_backend.py (with the tests folder on PYTHONPATH, for
``helpers``); not a test itself.
"""

import signal
import sys
import threading

from helpers.go1_search import Go1WithBlankCamera, blank_search

from artemis_robot.mission.agent import AgentConfig
from artemis_shared.messages import RobotMessage, RobotStatus


def show(message: RobotMessage) -> None:
    if isinstance(message, RobotStatus):
        print(f"status {message.mode.value} {message.last_error or ''}", flush=True)


def main(port: int) -> None:
    stop = threading.Event()
    signal.signal(signal.SIGTERM, lambda _signum, _frame: stop.set())  # as artemis_robot.cli does
    backend = Go1WithBlankCamera("go1-test", robot_ip="127.0.0.1", robot_port=port, local_port=0)
    mission = blank_search(backend, show, AgentConfig(calibrate_s=0.3))
    try:
        mission.run(stop)
    finally:
        backend.close()
    print("stopped cleanly", flush=True)


if __name__ == "__main__":
    main(int(sys.argv[1]))
