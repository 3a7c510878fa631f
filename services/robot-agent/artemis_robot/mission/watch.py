"""The body as the arrival handler sees it: a camera that fails beside a victim is reported then.

The interview reads the camera only for its arm-raise check and treats a lost frame as "cannot
tell"; the mission's fault report, though, ran only between ticks, so an operator saw a camera lost
mid-interview as a fault only a minute later, when the interview was over. Handing the handler this
view of the body lets the mission say so on the failed read itself.
"""

from collections.abc import Callable

from artemis_robot.backend.base import (
    AudioClip,
    CameraFrame,
    CameraLostError,
    ImuReading,
    RangeReading,
    RobotBackend,
    VelocityCommand,
)


class CameraWatch:
    """Delegates to ``body``; a failed camera read calls ``on_lost`` before the error goes on to
    the handler (which copes with it), and a good one calls ``on_back``."""

    def __init__(
        self,
        body: RobotBackend,
        on_lost: Callable[[CameraLostError], None],
        on_back: Callable[[], None],
    ) -> None:
        self._body, self._on_lost, self._on_back = body, on_lost, on_back
        self.robot_id = body.robot_id

    def camera(self) -> CameraFrame:
        try:
            frame = self._body.camera()
        except CameraLostError as error:
            self._on_lost(error)
            raise
        self._on_back()
        return frame

    def range(self) -> RangeReading:
        return self._body.range()

    def imu(self) -> ImuReading:
        return self._body.imu()

    def command(self, cmd: VelocityCommand) -> None:
        self._body.command(cmd)

    def speak(self, text: str) -> float:
        return self._body.speak(text)

    def listen(self, seconds: float) -> AudioClip:
        return self._body.listen(seconds)

    def close(self) -> None:
        self._body.close()
