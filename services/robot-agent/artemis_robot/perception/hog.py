"""OpenCV's built-in HOG people detector (Dalal-Triggs), for people too small for BlazePose.

It ships inside OpenCV (no download). Its window is 64x128 px, so a far person is looked for in
the horizon band enlarged ``upscale`` times. It gives a box, not landmarks: bearing from the box
centre, no image range (the figure may be lying), confidence from the SVM score squashed to 0-1.
Whether it is worth running beside BlazePose is measured by bench/bench_detection.py.
"""

import math
from dataclasses import dataclass

import cv2
import numpy as np
import numpy.typing as npt

from artemis_robot.perception.geometry import bearing_from_column

HORIZON_BAND = (0.21, 0.71)  # the rows (fractions) where a far person stands on flat ground


@dataclass(frozen=True)
class HogBox:
    box_px: tuple[int, int, int, int]  # x0, y0, x1, y1 in the whole frame
    score: float  # the linear SVM's margin; > 0 means "person"

    def bearing_rad(self, width_px: int, horizontal_fov_rad: float) -> float:
        return bearing_from_column((self.box_px[0] + self.box_px[2]) / 2, width_px, horizontal_fov_rad)

    @property
    def confidence(self) -> float:
        return 1.0 / (1.0 + math.exp(-2.0 * self.score))


class HogPeopleDetector:
    def __init__(self, upscale: float = 2.0, min_score: float = 0.5) -> None:
        self._hog = cv2.HOGDescriptor()
        self._hog.setSVMDetector(np.asarray(cv2.HOGDescriptor.getDefaultPeopleDetector(), dtype=np.float32))
        self.upscale, self.min_score = upscale, min_score

    def detect(self, rgb: npt.NDArray[np.uint8]) -> HogBox | None:
        """The highest-scoring person box in the horizon band, or None."""
        h = rgb.shape[0]
        top, bottom = int(HORIZON_BAND[0] * h), int(HORIZON_BAND[1] * h)
        band = cv2.cvtColor(np.ascontiguousarray(rgb[top:bottom]), cv2.COLOR_RGB2GRAY)
        band = cv2.resize(band, None, fx=self.upscale, fy=self.upscale, interpolation=cv2.INTER_LINEAR)
        boxes, scores = self._hog.detectMultiScale(band, winStride=(8, 8), padding=(8, 8), scale=1.1)
        if len(boxes) == 0:
            return None
        best = int(np.argmax(np.ravel(scores)))
        score = float(np.ravel(scores)[best])
        if score < self.min_score:
            return None
        x, y, w, bh = (float(v) / self.upscale for v in boxes[best])
        box = (int(x), int(top + y), int(x + w), int(top + y + bh))
        return HogBox(box_px=box, score=score)
