"""The body as the arrival handler sees it: a camera that fails, or a controller that falls silent,
beside a victim is reported then.

The interview reads the camera only for its arm-raise check and treats a lost frame as "cannot
tell", and it reads neither range nor IMU; the mission's fault report, though, ran only between
ticks, so an operator saw a camera lost or a controller silent mid-interview as a fault only a
minute later, when the interview was over. Handing the handler this view of the body lets the
mission say so on the failed read itself, and ask the controller each ``controller_period_s``
while the interview speaks, listens and looks.
"""

import math
import time
from collections.abc import Callable

from artemis_robot.backend.base import (
    AudioClip,
    CameraFrame,
    CameraLostError,
    ControllerSilentError,
    ImuReading,
    RangeReading,
    RobotBackend,
    SensorLostError,
    VelocityCommand,
)


class BodyWatch:
    """Delegates to ``body``. A failed camera read calls ``on_lost`` before the error goes on to
    the handler (which copes with it), a good one ``on_back(CameraLostError)``; before a camera
    read, a speech or a recording, at most once per ``controller_period_s`` (wall clock), the
    controller is asked (``controller_silence``, which does not wait): silent, ``on_lost`` with
    why; heard, ``on_back(ControllerSilentError)``."""

    def __init__(
        self,
        body: RobotBackend,
        on_lost: Callable[[SensorLostError], None],
        on_back: Callable[[type[SensorLostError]], None],
        controller_period_s: float,
    ) -> None:
        self._body, self._on_lost, self._on_back = body, on_lost, on_back
        self._period_s, self._next_ask = controller_period_s, -math.inf
        self.robot_id = body.robot_id

    def _ask_controller(self) -> None:
        now = time.monotonic()
        if now < self._next_ask:
            return
        self._next_ask = now + self._period_s
        silence = self._body.controller_silence()
        if silence is None:
            self._on_back(ControllerSilentError)
        else:
            self._on_lost(silence)

    def camera(self) -> CameraFrame:
        self._ask_controller()
        try:
            frame = self._body.camera()
        except CameraLostError as error:
            self._on_lost(error)
            raise
        self._on_back(CameraLostError)
        return frame

    def range(self) -> RangeReading:
        return self._body.range()

    def imu(self) -> ImuReading:
        return self._body.imu()

    def controller_silence(self) -> ControllerSilentError | None:
        return self._body.controller_silence()

    def command(self, cmd: VelocityCommand) -> None:
        self._body.command(cmd)

    def speak(self, text: str) -> float:
        self._ask_controller()
        return self._body.speak(text)

    def listen(self, seconds: float) -> AudioClip:
        self._ask_controller()
        return self._body.listen(seconds)

    def close(self) -> None:
        self._body.close()
