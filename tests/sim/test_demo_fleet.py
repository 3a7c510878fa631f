"""`make demo`'s supervisor stops its children a group at a time, last started first, so the robots
hand over their last reports while the world and the hub still run (real child processes)."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from artemis_sim.demo import Fleet

# A child that says it is ready, then on SIGTERM waits a little (as a robot ending an interview
# does) and writes its name to the shared log.
_CHILD = """
import signal, sys, time
from pathlib import Path
name, log, ready, linger = sys.argv[1], Path(sys.argv[2]), Path(sys.argv[3]), float(sys.argv[4])
def on_term(_signum, _frame):
    time.sleep(linger)
    with log.open("a") as out:
        out.write(name + "\\n")
    sys.exit(0)
signal.signal(signal.SIGTERM, on_term)
ready.touch()
for _ in range(600):
    time.sleep(0.1)
"""

_STUBBORN = """
import signal, sys, time
from pathlib import Path
signal.signal(signal.SIGTERM, signal.SIG_IGN)
Path(sys.argv[1]).touch()
for _ in range(600):
    time.sleep(0.1)
"""


def _wait_ready(paths: list[Path]) -> None:
    for _ in range(200):
        if all(p.exists() for p in paths):
            return
        time.sleep(0.05)
    raise AssertionError(f"children not ready: {[p.name for p in paths if not p.exists()]}")


def _line_written(path: Path) -> str:
    """The first whole line of a log another process appends to: its open() makes the file before
    the write fills it, so the file existing is not enough (a CI run read it empty)."""
    for _ in range(200):
        text = path.read_text() if path.exists() else ""
        if text.endswith("\n"):
            return text.splitlines()[0]
        time.sleep(0.05)
    raise AssertionError(f"nothing written to {path.name}")


def _start(fleet: Fleet, tmp: Path, name: str, linger: float, group: str | None = None) -> Path:
    ready = tmp / f"{name}.ready"
    argv = [sys.executable, "-c", _CHILD, name, str(tmp / "stopped.log"), str(ready), str(linger)]
    fleet.start(name, argv, {}, group=group)
    return ready


def test_robots_are_stopped_and_gone_before_the_world_and_the_hub(tmp_path: Path) -> None:
    fleet = Fleet(tmp_path, stop_timeout_s=20)
    ready = [
        _start(fleet, tmp_path, "hub", 0.0),
        _start(fleet, tmp_path, "world", 0.0),
        _start(fleet, tmp_path, "robot-1", 0.6, group="robots"),
        _start(fleet, tmp_path, "robot-2", 0.3, group="robots"),
    ]
    _wait_ready(ready)
    fleet.stop()
    stopped = (tmp_path / "stopped.log").read_text().split()
    assert sorted(stopped[:2]) == ["robot-1", "robot-2"]  # the robots stop together, then the rest
    assert stopped[2:] == ["world", "hub"]
    assert fleet.dead() == ["hub", "world", "robot-1", "robot-2"]


def test_each_child_has_its_own_session_so_a_terminal_ctrl_c_reaches_only_the_supervisor(
    tmp_path: Path,
) -> None:
    fleet = Fleet(tmp_path, stop_timeout_s=20)
    _wait_ready([_start(fleet, tmp_path, "hub", 0.0)])
    try:
        child = fleet.process("hub")
        assert os.getsid(child.pid) == child.pid != os.getsid(0)
    finally:
        fleet.stop()


def test_a_child_that_ignores_sigterm_is_killed_after_the_timeout(tmp_path: Path) -> None:
    fleet = Fleet(tmp_path, stop_timeout_s=1.0)
    ready = tmp_path / "stubborn.ready"
    fleet.start("stubborn", [sys.executable, "-c", _STUBBORN, str(ready)], {})
    _wait_ready([ready])
    fleet.stop()
    child = fleet.process("stubborn")
    assert child.returncode == -9  # SIGKILL, after SIGTERM was ignored
    assert fleet.dead() == ["stubborn"]


def test_the_log_of_each_child_is_kept(tmp_path: Path) -> None:
    fleet = Fleet(tmp_path)
    fleet.start("talker", [sys.executable, "-c", "print('hello from the child')"], {})
    child = fleet.process("talker")
    child.wait(timeout=30)
    fleet.stop()
    assert "hello from the child" in (tmp_path / "talker.log").read_text()


# A supervisor that starts one child, says its pid, then waits to be killed.
_SUPERVISOR = """
import sys, time
from pathlib import Path
from artemis_sim.demo import Fleet
tmp = Path(sys.argv[1])
fleet = Fleet(tmp)
fleet.start("robot", [sys.executable, "-c", sys.argv[2], "robot", str(tmp / "stopped.log"),
                      str(tmp / "robot.ready"), "0"], {})
(tmp / "child.pid").write_text(str(fleet.process("robot").pid))
for _ in range(600):
    time.sleep(0.1)
"""


def test_a_killed_supervisor_takes_its_children_with_it(tmp_path: Path) -> None:
    supervisor = subprocess.Popen([sys.executable, "-c", _SUPERVISOR, str(tmp_path), _CHILD])
    child_pid: int | None = None
    try:
        _wait_ready([tmp_path / "robot.ready", tmp_path / "child.pid"])
        child_pid = int((tmp_path / "child.pid").read_text())
        supervisor.kill()  # SIGKILL: the supervisor cannot stop anyone itself
        supervisor.wait(timeout=30)
        assert _line_written(tmp_path / "stopped.log") == "robot"  # the child's own SIGTERM handler ran
        assert _gone_within(child_pid, 10.0), f"child {child_pid} outlived its supervisor"
    finally:
        supervisor.kill()
        if child_pid is not None and not _gone_within(child_pid, 0.0):
            os.kill(child_pid, signal.SIGKILL)  # a failed run leaves nothing behind


def _gone_within(pid: int, timeout_s: float) -> bool:
    deadline = time.monotonic() + timeout_s
    while True:
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return True
        if time.monotonic() >= deadline:
            return False
        time.sleep(0.05)
