"""Mission time: the body's frame time with the stretches the camera was lost cut out (or the
controller silent: its frames are not used then).

While the camera gives no frame the robot stands still and nothing of the mission happens. Every
timer of the mission (the approach's lost-person and give-up timers, the driver's goal timeout,
the gyro calibration, the mission's duration) runs on frame time, so a minute without frames
would otherwise expire them all: the robot would come back having dropped the approach it was
on. Cutting the outage out resumes them where they stopped; dead reckoning sees no gap either,
which is right for a body that stood still, whatever its noisy gyro would integrate over it.
"""

from dataclasses import dataclass


@dataclass
class MissionClock:
    offset_s: float = 0.0  # body time minus mission time
    last_t: float | None = None  # mission time of the last frame

    def time_of(self, body_t: float, after_outage: bool = False) -> float:
        """The mission time of a reading taken at ``body_t``. The first frame after an outage takes
        the time of the last reading before it (the body's clock may even have restarted); a
        reading older than the last one (a stale IMU sample) takes the last time: it never goes back."""
        if after_outage and self.last_t is not None:
            self.offset_s = body_t - self.last_t
            return self.last_t  # exactly: dead reckoning then integrates nothing over the outage
        t = body_t - self.offset_s
        self.last_t = t if self.last_t is None else max(self.last_t, t)
        return self.last_t
