"""Shortest paths on an occupancy grid (a wavefront, PythonRobotics style), small and pure.

The grid is the coverage map's ``blocked`` layer grown by the robot's radius (or, where only that
margin closes the way, not grown: ``margins``). One Dijkstra
wavefront from the robot gives the walking distance to every cell: the search planner uses it to
pick only reachable goals and to weigh the walk, and the path follower reads a path back from its
predecessors. Moves are 8-connected; a diagonal step may not cut the corner of a blocked cell.
"""

import math

import numpy as np
import numpy.typing as npt
from scipy.ndimage import binary_dilation
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

Cell = tuple[int, int]
BoolGrid = npt.NDArray[np.bool_]
_MOVES = ((0, 1, 1.0), (1, 0, 1.0), (1, 1, math.sqrt(2)), (1, -1, math.sqrt(2)))


def inflate(blocked: BoolGrid, radius_cells: int) -> BoolGrid:
    """Blocked cells grown by a disc: where the robot's centre may not go."""
    if radius_cells <= 0:
        return blocked.copy()
    r = radius_cells
    ys, xs = np.ogrid[-r : r + 1, -r : r + 1]
    return np.asarray(binary_dilation(blocked, structure=(xs * xs + ys * ys) <= r * r + r), dtype=bool)


def margins(radius_cells: int) -> tuple[int, ...]:
    """The margins to plan with, in turn: the robot's radius, then none. On 0.5 m cells the radius
    takes a whole cell off each side of a gap, so a 1.7 m corridor between the site wall and rubble
    is closed on the map by one echo that drift put a cell off; a robot boxed in so ended its search
    in a scenario run with 72% of the site unseen. A way that only the margin closes is walked all
    the same: the ranger's hold and back-off guard the body where the map's margin cannot."""
    return (radius_cells, 0) if radius_cells > 0 else (0,)


def _edges(free: BoolGrid) -> tuple[list[npt.NDArray[np.int64]], list[npt.NDArray[np.int64]], list[float]]:
    rows, cols = free.shape
    index = np.arange(rows * cols).reshape(free.shape)
    sources, targets, costs = [], [], []
    for dr, dc, cost in _MOVES:
        r0, r1 = max(0, -dr), rows - max(0, dr)
        c0, c1 = max(0, -dc), cols - max(0, dc)
        ok = free[r0:r1, c0:c1] & free[r0 + dr : r1 + dr, c0 + dc : c1 + dc]
        if dr and dc:  # no corner cutting: both orthogonal neighbours must be free too
            ok &= free[r0 + dr : r1 + dr, c0:c1] & free[r0:r1, c0 + dc : c1 + dc]
        sources.append(index[r0:r1, c0:c1][ok])
        targets.append(index[r0 + dr : r1 + dr, c0 + dc : c1 + dc][ok])
        costs.append(cost)
    return sources, targets, costs


def wavefront(free: BoolGrid, start: Cell) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.int32]]:
    """Walking distance (in cells) from start to every cell, inf where unreachable, and predecessors."""
    sources, targets, costs = _edges(free)
    src = np.concatenate(sources + targets)
    dst = np.concatenate(targets + sources)
    weight = np.concatenate(
        [np.full(len(s), c) for s, c in zip(sources + targets, costs + costs, strict=True)]
    )
    size = free.size
    graph = coo_matrix((weight, (src, dst)), shape=(size, size)).tocsr()
    dist, pred = dijkstra(graph, indices=start[0] * free.shape[1] + start[1], return_predecessors=True)
    return dist.reshape(free.shape), pred.astype(np.int32)


def path_from(
    pred: npt.NDArray[np.int32], shape: tuple[int, int], start: Cell, goal: Cell
) -> list[Cell] | None:
    """The cells from start to goal read back from a wavefront's predecessors (None: unreachable)."""
    cols = shape[1]
    node, first = goal[0] * cols + goal[1], start[0] * cols + start[1]
    path = [goal]
    while node != first:
        node = int(pred[node])
        if node < 0:
            return None
        path.append((node // cols, node % cols))
    return path[::-1]


def line_is_free(free: BoolGrid, a: Cell, b: Cell) -> bool:
    """Every cell a straight walk from a to b touches is free (sampled at a quarter cell)."""
    steps = max(1, int(4 * max(abs(b[0] - a[0]), abs(b[1] - a[1]))))
    rows = np.rint(np.linspace(a[0], b[0], steps + 1)).astype(int)
    cols = np.rint(np.linspace(a[1], b[1], steps + 1)).astype(int)
    return bool(free[rows, cols].all())


def simplify(path: list[Cell], free: BoolGrid) -> list[Cell]:
    """Fewer waypoints: skip ahead to the farthest cell still in a straight free line."""
    if len(path) <= 2:
        return list(path)
    out, i = [path[0]], 0
    while i < len(path) - 1:
        j = len(path) - 1
        while j > i + 1 and not line_is_free(free, path[i], path[j]):
            j -= 1
        out.append(path[j])
        i = j
    return out


def nearest_free(free: BoolGrid, cell: Cell, max_cells: int) -> Cell | None:
    """The free cell nearest to cell within max_cells (the cell itself if free)."""
    r0, c0 = cell
    lo_r, hi_r = max(0, r0 - max_cells), min(free.shape[0], r0 + max_cells + 1)
    lo_c, hi_c = max(0, c0 - max_cells), min(free.shape[1], c0 + max_cells + 1)
    rows, cols = np.nonzero(free[lo_r:hi_r, lo_c:hi_c])
    if len(rows) == 0:
        return None
    d2 = (rows + lo_r - r0) ** 2 + (cols + lo_c - c0) ** 2
    k = int(np.argmin(d2))
    if d2[k] > max_cells * max_cells:
        return None
    return int(rows[k] + lo_r), int(cols[k] + lo_c)
