"""Walking round the known rubble: a grid wavefront over the site, small and pure.

The ground is the site's extent (stretched as far as any point given, so every point is on it), cut
into ``CELL_M`` cells, coarser where that would make more than ``MAX_CELLS``. A cell whose centre is
in a rubble box grown by ``MARGIN_M`` is blocked, every other one open; no walk leaves that ground,
so rubble from one edge of the site to the other shuts off what lies beyond it. Moves are
8-connected and a diagonal step may not cut the corner of a blocked cell, so two cells are joined
exactly when a 4-connected labelling joins them: that labelling says at once whether any open way
joins two points.

A straight line that crosses no blocked cell is the walk itself. Only where it does is a Dijkstra
wavefront run (numpy only: the hub does not depend on scipy; see Walk._grow), stopped once it has
gone a little further than it needs, and its cells counted against the route's Budget. A point on a
blocked cell (a victim lying at the rubble's edge, a responder on it) is walked to from the nearest
open cell within ``SNAP_M``; one with none so near is not reached.

The grid's distances are a few per cent (at most 8%) longer than the true walk on a diagonal; a
leg's drawn path is pulled straight between its turns, so its length is nearer the truth.
"""

import itertools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

Point = tuple[float, float]
Cell = tuple[int, int]

CELL_M = 0.5
MARGIN_M = 0.5  # rubble boxes are grown by this: a medic does not brush the rubble's edge
SNAP_M = 1.5  # a point on a blocked cell is walked to from an open cell this near
MAX_CELLS = 160_000  # a 200 m square at 0.5 m; a larger site is cut into coarser cells
BAND = 4.0  # cells' widths a wavefront spreads across in one numpy round (see Walk._grow)


@dataclass(frozen=True)
class Box:
    x_min_m: float
    y_min_m: float
    x_max_m: float
    y_max_m: float


Tree = tuple[npt.NDArray[np.int64], npt.NDArray[np.int32]]  # cells a wavefront reached, their predecessors


class Budget:
    """Cells a route's wavefronts may still weigh (Walk._grow weighs two to three million a second),
    and the wavefronts already grown, by their source cell: a leg whose walk the order weighed is read
    back from them, with no wavefront of its own. A tree holds only the cells it reached, so their
    memory is bounded by the budgets too."""

    def __init__(self, cells: int, trees: dict[int, Tree] | None = None) -> None:
        self.cells = cells
        self.trees: dict[int, Tree] = {} if trees is None else trees

    def take(self, cells: int) -> bool:
        if cells > self.cells:
            return False
        self.cells -= cells
        return True


@dataclass(frozen=True)
class Leg:
    waypoints: list[Point]  # from the leg's start to its end, both included
    length_m: float
    reachable: bool  # False: no open way; the waypoints are then the straight line
    walked: bool = True  # False: beyond the budget, the straight line was not checked for rubble


class Walk:
    """The site's open ground, and walks across it."""

    def __init__(
        self,
        width_m: float,
        height_m: float,
        boxes: Sequence[Box],
        points: Sequence[Point] = (),
    ) -> None:
        xs = [0.0, width_m, *(p[0] for p in points)]
        ys = [0.0, height_m, *(p[1] for p in points)]
        self.x0, self.y0 = min(xs), min(ys)
        span_x, span_y = max(xs) - self.x0, max(ys) - self.y0
        self.cell = max(CELL_M, math.sqrt(span_x * span_y / MAX_CELLS))
        self.cols = max(1, math.ceil(span_x / self.cell) + 1)
        self.rows = max(1, math.ceil(span_y / self.cell) + 1)
        # Centres on each row and column: a box blocks the cells whose centre it holds.
        cx = self.x0 + (np.arange(self.cols) + 0.5) * self.cell
        cy = self.y0 + (np.arange(self.rows) + 0.5) * self.cell
        blocked = np.zeros((self.rows, self.cols), dtype=bool)
        for b in boxes:
            c0, c1 = np.searchsorted(cx, [b.x_min_m - MARGIN_M, b.x_max_m + MARGIN_M], side="left")
            r0, r1 = np.searchsorted(cy, [b.y_min_m - MARGIN_M, b.y_max_m + MARGIN_M], side="left")
            c1 += int(c1 < self.cols and cx[c1] <= b.x_max_m + MARGIN_M)
            r1 += int(r1 < self.rows and cy[r1] <= b.y_max_m + MARGIN_M)
            blocked[r0:r1, c0:c1] = True
        self.free = ~blocked
        self.component = _components(self.free)  # 0: blocked; equal labels: an open way joins them
        self.moves = _moves(self.free)
        self._snap = max(0, int(SNAP_M / self.cell))

    # ---- cells and straight lines -------------------------------------------------------------

    def _cell(self, p: Point) -> Cell:
        col = min(self.cols - 1, max(0, int((p[0] - self.x0) // self.cell)))
        row = min(self.rows - 1, max(0, int((p[1] - self.y0) // self.cell)))
        return row, col

    def _centre(self, cell: Cell) -> Point:
        return self.x0 + (cell[1] + 0.5) * self.cell, self.y0 + (cell[0] + 0.5) * self.cell

    def open_cell(self, p: Point) -> Cell | None:
        """The cell a walk to p leaves from: p's own if open, else the nearest open one within SNAP_M."""
        row, col = self._cell(p)
        if self.free[row, col]:
            return row, col
        r = self._snap
        lo_r, lo_c = max(0, row - r), max(0, col - r)
        rows, cols = np.nonzero(self.free[lo_r : row + r + 1, lo_c : col + r + 1])
        if len(rows) == 0:
            return None
        d2 = (rows + lo_r - row) ** 2 + (cols + lo_c - col) ** 2
        k = int(np.argmin(d2))
        return (int(rows[k] + lo_r), int(cols[k] + lo_c)) if d2[k] <= r * r else None

    def clear(self, a: Sequence[Point], b: Sequence[Point]) -> npt.NDArray[np.bool_]:
        """For each pair a[i]-b[i], whether the straight line crosses no blocked cell (sampled at
        a quarter cell, so at most a corner's sliver is missed)."""
        start, end = np.asarray(a, dtype=float).reshape(-1, 2), np.asarray(b, dtype=float).reshape(-1, 2)
        if len(start) == 0:
            return np.zeros(0, dtype=bool)
        steps = np.maximum(1, np.ceil(4 * np.abs(end - start).max(axis=1) / self.cell)).astype(np.int64)
        first = np.concatenate(([0], np.cumsum(steps + 1)[:-1]))
        owner = np.repeat(np.arange(len(steps)), steps + 1)
        t = (np.arange(owner.size) - first[owner]) / steps[owner]
        at = start[owner] + (end - start)[owner] * t[:, None]
        col = np.clip(((at[:, 0] - self.x0) // self.cell).astype(np.int64), 0, self.cols - 1)
        row = np.clip(((at[:, 1] - self.y0) // self.cell).astype(np.int64), 0, self.rows - 1)
        return np.logical_and.reduceat(self.free[row, col], first)

    # ---- walks ------------------------------------------------------------------------------

    def distances(self, points: Sequence[Point], budget: Budget) -> npt.NDArray[np.float64] | None:
        """The walk between every two points (metres; inf where no open way joins them): the
        straight line where it is clear, the grid's wavefront where rubble is in the way. None if
        the wavefronts would weigh more cells than the budget has left (none is then taken)."""
        n = len(points)
        coords = np.asarray(points, dtype=float).reshape(-1, 2)
        out = np.linalg.norm(coords[:, None, :] - coords[None, :, :], axis=2)
        cells = [self.open_cell(p) for p in points]
        home = np.array([self.component[c] if c is not None else -1 for c in cells])
        joined = (home[:, None] == home[None, :]) & (home[:, None] > 0)
        i, j = np.triu_indices(n, 1)
        pairs = joined[i, j]
        out[i[~pairs], j[~pairs]] = out[j[~pairs], i[~pairs]] = np.inf
        i, j = i[pairs], j[pairs]
        blocked = ~self.clear(coords[i], coords[j])
        i, j = i[blocked], j[blocked]
        sources = np.unique(i)
        reach = [float(np.max(out[s, j[i == s]])) / self.cell for s in sources]
        if not budget.take(sum(self._cost(_first_limit(r)) for r in reach)):
            return None
        for source in sources:
            targets = j[i == source]
            found = self._wavefront(cells, int(source), [int(t) for t in targets], coords, budget)
            out[source, targets] = out[targets, source] = found
        np.fill_diagonal(out, 0.0)
        return np.asarray(out, dtype=float)

    def _wavefront(
        self,
        cells: list[Cell | None],
        source: int,
        targets: list[int],
        coords: npt.NDArray[np.float64],
        budget: Budget,
    ) -> npt.NDArray[np.float64]:
        """Metres from points[source] to each target round the rubble (all on its component)."""
        start = cells[source]
        assert start is not None
        index = [self._index(cells[t]) for t in targets]
        reach = float(np.max(np.linalg.norm(coords[targets] - coords[source], axis=1))) / self.cell
        limit = _first_limit(reach)
        while True:
            dist, pred = self._grow(self._index(start), limit)
            found = dist[index]
            if np.isfinite(found).all() or limit > self.rows * self.cols * 2:
                break
            limit *= 2
        reached = np.flatnonzero(np.isfinite(dist))
        budget.trees[self._index(start)] = (reached, pred[reached].astype(np.int32))
        ends = np.array([self._offset(coords[source], start)] * len(targets))
        ends += np.array([self._offset(coords[t], cells[t]) for t in targets])
        return np.asarray(found * self.cell + ends, dtype=float)

    def legs(self, stops: Sequence[Point], budget: Budget) -> list[Leg]:
        """The walks from each stop to the next (one straight-line check for all of them)."""
        ahead = self.clear(stops[:-1], stops[1:])
        return [
            Leg([a, b], math.dist(a, b), True) if clear else self.leg(a, b, budget, checked=True)
            for a, b, clear in zip(stops, stops[1:], ahead, strict=False)
        ]

    def leg(self, a: Point, b: Point, budget: Budget, checked: bool = False) -> Leg:
        """The walk from a to b: its waypoints, its length, and whether any open way joins them
        (checked: the straight line is already known to cross rubble)."""
        if not checked and self.clear([a], [b])[0]:
            return Leg([a, b], math.dist(a, b), True)
        start, goal = self.open_cell(a), self.open_cell(b)
        if start is None or goal is None or self.component[start] != self.component[goal]:
            return Leg([a, b], math.dist(a, b), False)
        cells = self._grown(start, goal, budget)
        limit = _first_limit(math.dist(a, b) / self.cell)
        if cells is None and not budget.take(self._cost(limit)):
            return Leg([a, b], math.dist(a, b), True, walked=False)
        while cells is None:
            _dist, pred = self._grow(self._index(start), limit)
            cells = self._read_back(pred.item, start, goal)
            limit *= 2
        points = [self._centre(c) for c in _turns(cells)]
        snapped_a, snapped_b = not self.free[self._cell(a)], not self.free[self._cell(b)]
        points[0] = points[0] if snapped_a else a
        points[-1] = points[-1] if snapped_b else b
        points = self._pull(points)
        points = ([a] if snapped_a else []) + points + ([b] if snapped_b else [])
        length = sum(math.dist(p, q) for p, q in itertools.pairwise(points))
        return Leg(points, length, True)

    def _pull(self, points: list[Point]) -> list[Point]:
        """Fewer waypoints: from each, straight on to the farthest one still in a clear line."""
        out, i = [points[0]], 0
        while i < len(points) - 1:
            ahead = self.clear([points[i]] * (len(points) - i - 1), points[i + 1 :])
            i += 1 + int(np.flatnonzero(ahead).max(initial=0))
            out.append(points[i])
        return out

    def _cost(self, limit: float) -> int:
        """The cells a wavefront this far weighs, at most: the octagon of its reach (the grid's circle,
        8 (sqrt 2 - 1) limit^2 cells), or the whole grid."""
        return int(min(self.rows * self.cols, 8 * (math.sqrt(2) - 1) * (limit + 1) ** 2))

    def _index(self, cell: Cell | None) -> int:
        assert cell is not None
        return cell[0] * self.cols + cell[1]

    def _offset(self, p: npt.NDArray[np.float64], cell: Cell | None) -> float:
        """From p to its cell's centre, where the walk leaves from a snapped (blocked) place."""
        assert cell is not None
        return 0.0 if self.free[self._cell((p[0], p[1]))] else math.dist((p[0], p[1]), self._centre(cell))

    def _grow(self, source: int, limit: float) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.int32]]:
        """The wavefront: cells from source (in cells' widths, inf past limit) and each one's
        predecessor (-1: none). Each round numpy spreads at once from every reached cell within
        BAND of the nearest one not yet spread from; a cell a later round finds shorter is spread
        from again, so the distances are Dijkstra's (exact) however wide the band. Wider bands are
        fewer rounds (numpy's cost is per round) for a few cells spread from twice."""
        size = self.rows * self.cols
        dist = np.full(size, np.inf)
        pred = np.full(size, -1, dtype=np.int32)
        waiting = np.zeros(size, dtype=bool)  # reached, not yet spread from since it last shortened
        slot = np.zeros(size, dtype=np.int64)  # scratch: which entry of a round's list holds a cell
        dist[source], waiting[source] = 0.0, True
        edge = np.array([source], dtype=np.int64)  # the waiting cells
        targets, steps = self.moves
        while edge.size:
            reach = dist[edge]
            low = float(reach.min())
            if low > limit:
                break
            band = reach < low + BAND
            ready, edge = edge[band], edge[~band]
            waiting[ready] = False
            there = targets[ready]  # (ready, moves): -1 where the move is not open
            cost = dist[ready][:, None] + steps[None, :]
            came = np.broadcast_to(ready[:, None], there.shape)
            ok = (there >= 0) & (cost <= limit)
            there, cost, came = there[ok], cost[ok], came[ok]
            ok = cost < dist[there]
            there, cost, came = there[ok], cost[ok], came[ok]
            np.minimum.at(dist, there, cost)
            best = cost == dist[there]
            there, came = there[best], came[best]
            pred[there] = came
            there = there[~waiting[there]]
            slot[there] = np.arange(len(there))  # a cell listed twice keeps its last entry only
            there = there[slot[there] == np.arange(len(there))]
            waiting[there] = True
            edge = np.concatenate((edge, there))
        return dist, pred

    def _grown(self, start: Cell, goal: Cell, budget: Budget) -> list[Cell] | None:
        """The cells from start to goal read back from a wavefront already grown from either end."""
        for source, other, forward in ((start, goal, True), (goal, start, False)):
            tree = budget.trees.get(self._index(source))
            if tree is None:
                continue
            reached, preds = tree

            def pred_of(
                node: int, reached: npt.NDArray[np.int64] = reached, preds: npt.NDArray[np.int32] = preds
            ) -> int:
                k = int(np.searchsorted(reached, node))
                return int(preds[k]) if k < len(reached) and reached[k] == node else -9999

            path = self._read_back(pred_of, source, other)
            if path is not None:
                return path if forward else path[::-1]
        return None

    def _read_back(self, pred_of: Callable[[int], int], start: Cell, goal: Cell) -> list[Cell] | None:
        """The cells from start to goal, following a wavefront from start back from goal."""
        node, first = self._index(goal), self._index(start)
        path = [goal]
        while node != first:
            node = pred_of(node)
            if node < 0:
                return None
            path.append((node // self.cols, node % self.cols))
        return path[::-1]


def _first_limit(straight_cells: float) -> float:
    """How far (in cells) a first wavefront goes for a walk this far in a straight line: the grid's
    own 8% on a diagonal and a box's width round; doubled until it reaches. The wavefront's work
    grows with the square of this, so a short leg costs little whatever the site's size."""
    return 1.1 * straight_cells + 12


def _turns(cells: list[Cell]) -> list[Cell]:
    """The path's ends and the cells where it turns: the only places worth pulling straight to."""
    keep = [cells[0]]
    for before, here, after in zip(cells, cells[1:], cells[2:], strict=False):
        if (here[0] - before[0], here[1] - before[1]) != (after[0] - here[0], after[1] - here[1]):
            keep.append(here)
    return [*keep, cells[-1]] if len(cells) > 1 else keep


def _moves(free: npt.NDArray[np.bool_]) -> tuple[npt.NDArray[np.int32], npt.NDArray[np.float64]]:
    """For every cell, the cell each of the 8 moves leads to (-1: not open), and the moves' lengths
    in cells. A diagonal move may not cut a blocked cell's corner: both its sides must be open."""
    rows, cols = free.shape
    padded = np.zeros((rows + 2, cols + 2), dtype=bool)
    padded[1:-1, 1:-1] = free
    index = np.arange(rows * cols).reshape(rows, cols)
    targets, steps = [], []
    for dr in (-1, 0, 1):
        for dc in (-1, 0, 1):
            if not dr and not dc:
                continue
            ok = free & padded[1 + dr : rows + 1 + dr, 1 + dc : cols + 1 + dc]
            if dr and dc:
                ok &= padded[1 + dr : rows + 1 + dr, 1:-1] & padded[1:-1, 1 + dc : cols + 1 + dc]
            targets.append(np.where(ok, index + dr * cols + dc, -1).ravel())
            steps.append(math.sqrt(2) if dr and dc else 1.0)
    return np.ascontiguousarray(np.stack(targets, axis=1), dtype=np.int32), np.array(steps)


def _components(free: npt.NDArray[np.bool_]) -> npt.NDArray[np.int64]:
    """A label per cell (0: blocked), equal where an open way joins two cells: 4-connected, which
    with no corner cutting joins exactly the cells the 8 moves join. Each round hooks every open pair
    of neighbours onto the lower of their roots, then halves the paths to the roots until flat."""
    rows, cols = free.shape
    index = np.arange(rows * cols).reshape(rows, cols)
    across = free[:, :-1] & free[:, 1:]
    down = free[:-1, :] & free[1:, :]
    a = np.concatenate((index[:, :-1][across], index[:-1, :][down]))
    b = np.concatenate((index[:, 1:][across], index[1:, :][down]))
    root = np.arange(rows * cols)
    while True:
        ra, rb = root[a], root[b]
        apart = ra != rb
        if not apart.any():
            break
        low = np.minimum(ra[apart], rb[apart])
        np.minimum.at(root, ra[apart], low)
        np.minimum.at(root, rb[apart], low)
        while True:
            jumped = root[root]
            if np.array_equal(jumped, root):
                break
            root = jumped
    return np.where(free, (root + 1).reshape(rows, cols), 0)
