"""Contract cost: how many messages a second one core can validate and encode, per message type.

Ingest parses every message, so this bounds what one hub process can take before any database work.
"""

import time
from typing import Any

from artemis_shared.keys import decode_message, encode_message, key_for
from artemis_shared.messages import (
    Measurement,
    PersonDetection,
    Pose2D,
    PoseSample,
    RobotMessage,
    RobotStatus,
    TrackSample,
    VitalsReading,
)
from artemis_shared.timeutil import utc_now

IDS = {"incident_id": "bench", "robot_id": "r1"}
POSE = Pose2D(x_m=1, y_m=2, yaw_rad=0.3)


def _samples() -> dict[str, RobotMessage]:
    return {
        "status": RobotStatus(**IDS, seq=1, pose=POSE, battery_pct=80, mode="searching"),
        "track_50_poses": TrackSample(**IDS, seq=2, samples=[PoseSample(t=utc_now(), pose=POSE)] * 50),
        "detection": PersonDetection(
            **IDS,
            seq=3,
            encounter_id="e1",
            detector="blazepose",
            bearing_rad=0.1,
            robot_pose=POSE,
            confidence=0.8,
        ),
        "vitals": VitalsReading(
            **IDS,
            seq=4,
            encounter_id="e1",
            sensor="sim",
            heart_rate_bpm=Measurement(value=90),
            spo2_pct=Measurement(value=96),
            resp_rate_per_min=Measurement(value=18),
        ),
    }


def _rate(action: Any, seconds: float = 1.0) -> float:
    count, started = 0, time.perf_counter()
    while (elapsed := time.perf_counter() - started) < seconds:
        for _ in range(100):
            action()
        count += 100
    return round(count / elapsed)


def run() -> dict[str, Any]:
    figures: dict[str, Any] = {}
    for name, message in _samples().items():
        key, payload = key_for(message), encode_message(message)
        figures[name] = {
            "payload_bytes": len(payload),
            "decode_per_s": _rate(lambda k=key, p=payload: decode_message(k, p)),
            "encode_per_s": _rate(lambda m=message: encode_message(m)),
        }
    return figures
