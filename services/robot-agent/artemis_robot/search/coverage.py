"""A coverage map of the site: which ground the camera has seen, and where the ranger hit rubble.

Cells are marked seen inside the camera's footprint (a sector of the field of view out to the range
at which detection is reliable, measured by bench/bench_detection.py), except cells hidden behind
rubble already on the map (a line of sight through a blocked cell). Rubble not yet found does not
hide anything, so the footprint is still an upper bound, which is why the search stops at a fraction.
"""

import math

import numpy as np
import numpy.typing as npt


class CoverageMap:
    def __init__(self, width_m: float, height_m: float, cell_m: float = 0.5) -> None:
        if width_m <= 0 or height_m <= 0 or cell_m <= 0:
            raise ValueError("width_m, height_m and cell_m must be positive")
        self.cell_m = cell_m
        self.shape = (math.ceil(height_m / cell_m), math.ceil(width_m / cell_m))  # rows = y, cols = x
        self.seen: npt.NDArray[np.bool_] = np.zeros(self.shape, dtype=bool)
        self.blocked: npt.NDArray[np.bool_] = np.zeros(self.shape, dtype=bool)
        ys, xs = np.indices(self.shape)
        self._cx = (xs + 0.5) * cell_m
        self._cy = (ys + 0.5) * cell_m

    def cell_centres(self) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """x and y (m) of every cell's centre, in the map's shape."""
        return self._cx, self._cy

    def cell_of(self, x_m: float, y_m: float) -> tuple[int, int] | None:
        row, col = int(y_m // self.cell_m), int(x_m // self.cell_m)
        if 0 <= row < self.shape[0] and 0 <= col < self.shape[1]:
            return row, col
        return None

    def centre_of(self, row: int, col: int) -> tuple[float, float]:
        return (col + 0.5) * self.cell_m, (row + 0.5) * self.cell_m

    def mark_footprint(self, pose: tuple[float, float, float], fov_rad: float, reach_m: float) -> int:
        """Mark the sector the camera sees from pose (x, y, yaw); returns how many cells were new."""
        x, y, yaw = pose
        dx, dy = self._cx - x, self._cy - y
        dist = np.hypot(dx, dy)
        angle = np.abs(np.remainder(np.arctan2(dy, dx) - yaw + math.pi, math.tau) - math.pi)
        inside = (dist <= reach_m) & ((angle <= fov_rad / 2) | (dist <= self.cell_m))
        rows, cols = np.nonzero(inside & ~self.seen)
        if len(rows) and self.blocked.any():
            visible = ~self._hidden(x, y, rows, cols)
            rows, cols = rows[visible], cols[visible]
        self.seen[rows, cols] = True
        return len(rows)

    def _hidden(
        self, x: float, y: float, rows: npt.NDArray[np.intp], cols: npt.NDArray[np.intp]
    ) -> npt.NDArray[np.bool_]:
        """Cells whose line of sight from (x, y) crosses a blocked cell before reaching them."""
        samples = np.linspace(0.1, 1.0, 16, endpoint=False)[:, None]  # a third of a cell apart at 5 m
        px = x + samples * (self._cx[rows, cols] - x)
        py = y + samples * (self._cy[rows, cols] - y)
        r = np.clip((py // self.cell_m).astype(int), 0, self.shape[0] - 1)
        c = np.clip((px // self.cell_m).astype(int), 0, self.shape[1] - 1)
        own = (r == int(y // self.cell_m)) & (c == int(x // self.cell_m))  # not the robot's own cell
        crossed = self.blocked[r, c] & ~((r == rows) & (c == cols)) & ~own  # rubble's near face is seen
        return np.asarray(crossed.any(axis=0), dtype=bool)

    def mark_blocked(self, x_m: float, y_m: float) -> None:
        cell = self.cell_of(x_m, y_m)
        if cell is not None:
            self.blocked[cell] = True

    def fraction_seen(self) -> float:
        """Seen share of the ground not known to be rubble."""
        free = ~self.blocked
        return float(np.count_nonzero(self.seen & free) / max(1, np.count_nonzero(free)))

    def unexplored(self) -> npt.NDArray[np.bool_]:
        return ~self.seen & ~self.blocked
