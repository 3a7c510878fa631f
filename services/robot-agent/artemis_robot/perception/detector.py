"""Person detection: MediaPipe BlazePose on the whole frame and on zoomed horizon tiles.

BlazePose squeezes the frame to 224 px before it looks for a person, so a person beyond about 3 m
is too small for it (stack-notes; measured again on our rendered frames). The far-person detector
here runs the same BlazePose on three overlapping half-size tiles of the horizon band, which is a
2x zoom. OpenCV's HOG people detector (perception/hog.py, the horizon band at 2x) was measured
beside it on the same rendered frames (bench/bench_detection.py, ARTEMIS_BENCH_QUICK=1): it found
no figure at 9 m in any posture, added only sitting figures at 5 m (either-recall 0.67 vs 0.33),
had no false alarm on 12 empty rubble frames, and took about 220 ms a frame on this CPU, so it
would cost the loop its frame rate for no far-person gain: the agent runs BlazePose only and labels
its detections "blazepose". One BlazePose call per frame
keeps the loop fast: while searching, the regions take turns; while approaching, the region that
holds the target is used.

The model is ``pose_landmark_full.tflite`` inside the mediapipe 0.10.21 wheel (model_complexity=1),
so nothing is downloaded.
"""

from dataclasses import dataclass, replace
from typing import Any

import cv2
import numpy as np
import numpy.typing as npt

from artemis_robot.perception.appearance import Appearance, torso_colours
from artemis_robot.perception.geometry import SHOULDER_WIDTH_M, bearing_from_column, range_from_size
from artemis_shared.messages import Landmark

# (x0, y0, x1, y1) as fractions of the frame; "full" first, then the zoomed horizon tiles.
REGIONS: dict[str, tuple[float, float, float, float]] = {
    "full": (0.0, 0.0, 1.0, 1.0),
    "left": (0.0, 0.21, 0.5, 0.71),
    "centre": (0.25, 0.21, 0.75, 0.71),
    "right": (0.5, 0.21, 1.0, 0.71),
}
_UPPER_BODY = (0, 2, 5, 7, 8, 11, 12)  # nose, eyes, ears, shoulders: what a portrait always shows
SNAPSHOT_MAX_PX = 320
# MediaPipe's default. Lower finds more of the simulator's figures (a study of 720 rendered views,
# one region per search frame: 17% found at 0.5, about twice that at 0.1), and rendered rubble
# never fools it at any threshold; but on real photos of nobody it reported a person in 4 of 256
# region calls at 0.5 and 15 at 0.3 (bench_detection): nearly four times the approaches to nobody.
# The simulator cannot judge false alarms, so it must not choose this threshold: the default stays.
DETECTION_CONFIDENCE = 0.5


@dataclass(frozen=True)
class Sighting:
    """One person in one frame."""

    bearing_rad: float
    range_from_image_m: float | None
    confidence: float  # mean visibility of the face and shoulder landmarks
    landmarks: list[Landmark]  # 33, normalised to the whole frame
    box_px: tuple[int, int, int, int]  # x0, y0, x1, y1 around the landmarks
    region: str
    appearance: Appearance | None = None  # torso colours, to tell people apart (appearance.py)


def region_for_bearing(bearing_rad: float, near: bool, horizontal_fov_rad: float) -> str:
    """Which region to look at for a target at this bearing (the whole frame when it is near)."""
    if near:
        return "full"
    x = 0.5 - bearing_rad / horizontal_fov_rad  # image fraction, left = 0
    centres = {name: (r[0] + r[2]) / 2 for name, r in REGIONS.items() if name != "full"}
    return min(centres, key=lambda name: abs(centres[name] - x))


def _to_frame(lms: Any, region: tuple[float, float, float, float]) -> list[Landmark]:
    x0, y0, x1, y1 = region
    out = []
    for lm in lms.landmark:
        x = min(2.0, max(-1.0, x0 + lm.x * (x1 - x0)))
        y = min(2.0, max(-1.0, y0 + lm.y * (y1 - y0)))
        out.append(Landmark(x=x, y=y, z=float(lm.z), visibility=min(1.0, max(0.0, float(lm.visibility)))))
    return out


def sighting_from_landmarks(
    landmarks: list[Landmark], width: int, height: int, horizontal_fov_rad: float, region: str
) -> Sighting:
    """Bearing from the upper-body centroid, range from the apparent shoulder breadth."""
    upper = [landmarks[i] for i in _UPPER_BODY]
    cx = float(np.mean([lm.x for lm in upper])) * width
    xs = [lm.x * width for lm in landmarks if lm.visibility > 0.3] or [cx]
    ys = [lm.y * height for lm in landmarks if lm.visibility > 0.3] or [height / 2]
    left, right = landmarks[11], landmarks[12]
    shoulder_px = float(np.hypot((left.x - right.x) * width, (left.y - right.y) * height))
    range_m = (
        range_from_size(shoulder_px, SHOULDER_WIDTH_M, width, horizontal_fov_rad) if shoulder_px > 2 else None
    )
    box = (
        int(max(0, min(xs))),
        int(max(0, min(ys))),
        int(min(width, max(xs))),
        int(min(height, max(ys))),
    )
    return Sighting(
        bearing_rad=bearing_from_column(cx, width, horizontal_fov_rad),
        range_from_image_m=range_m,
        confidence=float(np.mean([lm.visibility for lm in upper])),
        landmarks=landmarks,
        box_px=box,
        region=region,
    )


def snapshot_jpeg(rgb: npt.NDArray[np.uint8], box_px: tuple[int, int, int, int], quality: int = 80) -> bytes:
    """A JPEG of the person with some margin, at most SNAPSHOT_MAX_PX on a side (a few tens of KB)."""
    h, w = rgb.shape[:2]
    x0, y0, x1, y1 = box_px
    mx, my = max(20, (x1 - x0) // 2), max(20, (y1 - y0) // 2)
    crop = rgb[max(0, y0 - my) : min(h, y1 + my), max(0, x0 - mx) : min(w, x1 + mx)]
    if crop.size == 0:
        crop = rgb
    scale = min(1.0, SNAPSHOT_MAX_PX / max(crop.shape[:2]))
    if scale < 1.0:
        crop = np.asarray(
            cv2.resize(crop, None, fx=scale, fy=scale, interpolation=cv2.INTER_AREA), dtype=np.uint8
        )
    ok, jpeg = cv2.imencode(
        ".jpg", cv2.cvtColor(crop, cv2.COLOR_RGB2BGR), [cv2.IMWRITE_JPEG_QUALITY, quality]
    )
    if not ok:
        raise RuntimeError("JPEG encoding failed")
    return bytes(jpeg.tobytes())


class PersonDetector:
    """BlazePose over the regions of a frame. Close it (MediaPipe complains at exit otherwise)."""

    def __init__(self, min_detection_confidence: float = DETECTION_CONFIDENCE) -> None:
        import mediapipe as mp  # heavy import, only where perception really runs

        self._pose = mp.solutions.pose.Pose(
            static_image_mode=True, model_complexity=1, min_detection_confidence=min_detection_confidence
        )
        self._turn = 0

    def next_search_region(self) -> str:
        names = list(REGIONS)
        name = names[self._turn % len(names)]
        self._turn += 1
        return name

    def detect(self, rgb: npt.NDArray[np.uint8], horizontal_fov_rad: float, region: str) -> Sighting | None:
        """The person BlazePose finds in one region of the frame, or None."""
        if region not in REGIONS:
            raise ValueError(f"region must be one of {list(REGIONS)}, got {region!r}")
        h, w = rgb.shape[:2]
        x0, y0, x1, y1 = REGIONS[region]
        tile = np.ascontiguousarray(rgb[int(y0 * h) : int(y1 * h), int(x0 * w) : int(x1 * w)])
        result = self._pose.process(tile)
        if result.pose_landmarks is None:
            return None
        landmarks = _to_frame(result.pose_landmarks, REGIONS[region])
        sighting = sighting_from_landmarks(landmarks, w, h, horizontal_fov_rad, region)
        return replace(sighting, appearance=torso_colours(rgb, landmarks))

    def detect_any(self, rgb: npt.NDArray[np.uint8], horizontal_fov_rad: float) -> Sighting | None:
        """Every region in turn until one holds a person (for benchmarks and single photos)."""
        for region in REGIONS:
            found = self.detect(rgb, horizontal_fov_rad, region)
            if found is not None:
                return found
        return None

    def close(self) -> None:
        self._pose.close()
