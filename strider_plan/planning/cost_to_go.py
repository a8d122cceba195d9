"""Cost-to-go of a foot to the goal footholds: one Dijkstra pass over a walkability grid.

The straight-line distance the lattice heuristic used sees no walls: behind a wall or inside a
U-shaped dead end the search flooded every node the wall hid the goal from (a wall course: 4779
expansions, a time-out). This module prices the detour instead.

Per height map (`Walkability`, once): a grid of `CostToGoParams.resolution` cells, each with its
highest map height (`top`), and the 16-connected grid graph over it (the 8 neighbours plus
knight moves, so grid distances are within 3 % of Euclidean).

Per goal (`Walkability.field`, cached by the caller): the *walkable* cells are the steppable
ones the goal's components of the reachability relaxation hold (`TerrainModel.goal_field`), so
the ground, stairs and stones count, a pit's floor or a wall's top do not. An *obstacle* is a
cell whose top rises more than `rise` (C3's z_max) above the walkable cells within
`obstacle_reach` (`Walkability.obstacles`): a wall, the face of a ledge, never a pit. Edges into
obstacles or cells within `foot_clearance` of one, moves passing between two such cells, and
edges between walkable cells whose heights differ by more than `rise` are cut; edges near an
obstacle cost more; every other cell links to its neighbours, so feet step over pits, gaps and
the floor between stones. One
multi-source Dijkstra from the goal footholds' cells (scipy's csgraph) then gives each cell its
walking distance to the nearer goal foot (a lower bound of a foot's walk, up to the grid and the
price on walking near walls), and the direction in which it falls fastest (toward the ancestor `heading_hops`
cells up the shortest-path tree), which the lattice heuristic uses as the way the feet should
face wherever the goal is out of sight.

The same obstacles give the pelvis its clearance (`GoalField.body_clear`): the body path keeps
half the stance width plus a sole margin from them, so its lanes never hug a wall's end.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from scipy import ndimage
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from ..terrain.heightmap import HeightMap
from .kernels import crosses

#: 16-connectivity: (dj, di) of the half-neighbourhood (the other half by symmetry).
_MOVES = ((0, 1), (1, 0), (1, 1), (1, -1), (1, 2), (2, 1), (1, -2), (2, -1))
#: Weight of a cut edge (m): Dijkstra's `limit` stops well below it.
_CUT = 1e9


@dataclass(frozen=True)
class CostToGoParams:
    #: Cell of the walkability grid (m; a whole multiple of the height map's cell).
    resolution: float = 0.08
    #: Cells within this distance (m) of a walkable cell decide whether a cell rises above them (an
    #: obstacle).
    obstacle_reach: float = 0.24
    #: Cells closer than this to an obstacle cell (m, centre to centre) are cut from the grid: no
    #: sole fits there.
    foot_clearance: float = 0.06
    #: Within this distance of an obstacle (m) the grid's edges cost up to `wall_factor` times
    #: more (linearly), so the walk keeps off walls where it can.
    wall_soft: float = 0.25
    wall_factor: float = 1.0
    #: Cells up the shortest-path tree toward which the walking direction points.
    heading_hops: int = 2


def _between(dj: int, di: int) -> tuple[tuple[int, int], tuple[int, int]]:
    """Offsets (from a move's source) of the two cells the move (dj, di) passes between."""
    if dj == 0 or di == 0:
        return (0, 0), (dj, di)
    if abs(dj) == abs(di):
        return (dj, 0), (0, di)
    if abs(di) == 2:
        return (0, di // 2), (dj, di // 2)
    return (dj // 2, 0), (dj // 2, di)


class Walkability:
    """The goal-independent part: heights and the grid graph of one height map."""

    def __init__(self, hm: HeightMap, rise: float, params: CostToGoParams = CostToGoParams()) -> None:
        """`rise`: the largest height jump between neighbouring cells a foot walks over (C3's z_max)."""
        self.hm, self.params, self.rise = hm, params, rise
        k = round(params.resolution / hm.resolution)
        if k < 1 or abs(k * hm.resolution - params.resolution) > 1e-9:
            raise ValueError(f"cost_to_go.resolution {params.resolution} must be a whole multiple of the map cell {hm.resolution}")
        self.res = params.resolution
        self.origin = hm.origin
        ny, nx = hm.shape[0] // k, hm.shape[1] // k
        self.shape = (ny, nx)
        grid = hm.grid[: ny * k, : nx * k].reshape(ny, k, nx, k)
        #: Highest and lowest map height of each cell (±inf off the map), (ny, nx).
        self.top = np.where(np.isnan(grid), np.inf, grid).max(axis=(1, 3))
        self.low = np.where(np.isnan(grid), -np.inf, grid).min(axis=(1, 3))
        ids = np.arange(ny * nx).reshape(ny, nx)
        src, dst, wts, mid1, mid2 = [], [], [], [], []
        for dj, di in _MOVES:
            j1, i0, i1 = ny - dj, max(0, -di), nx - max(0, di)
            a, b = ids[0:j1, i0:i1].ravel(), ids[dj : j1 + dj, i0 + di : i1 + di].ravel()
            ok = np.isfinite(self.top.ravel()[a]) & np.isfinite(self.top.ravel()[b])
            # The cells a diagonal or knight move passes between (axis moves: the ends): a move
            # is cut with them, so no move slips through a wall one cell thick or across its corner.
            (m1j, m1i), (m2j, m2i) = _between(dj, di)
            src.append(a[ok])
            dst.append(b[ok])
            wts.append(np.full(int(ok.sum()), self.res * float(np.hypot(dj, di))))
            mid1.append(ids[m1j : j1 + m1j, i0 + m1i : i1 + m1i].ravel()[ok])
            mid2.append(ids[m2j : j1 + m2j, i0 + m2i : i1 + m2i].ravel()[ok])
        s, d, w = np.concatenate(src), np.concatenate(dst), np.concatenate(wts)
        m1, m2 = np.concatenate(mid1), np.concatenate(mid2)
        s, d, w, m1, m2 = np.concatenate([s, d]), np.concatenate([d, s]), np.concatenate([w, w]), np.concatenate([m1, m1]), np.concatenate([m2, m2])
        # The CSR structure once; per goal only its weights change (the edge arrays in CSR order).
        order = csr_matrix((np.arange(1, s.size + 1, dtype=float), (s, d)), shape=(ny * nx, ny * nx))
        perm = order.data.astype(np.int64) - 1
        self._s, self._d, self._w, self._m1, self._m2 = s[perm], d[perm], w[perm], m1[perm], m2[perm]
        self._indices, self._indptr = order.indices, order.indptr
        self._jump = np.abs(self.top.ravel()[self._s] - self.top.ravel()[self._d])
        self._steep = self._jump > rise  # edges no foot walks over between walkable cells
        self._map_cells: np.ndarray | None = None  # `map_cells`

    def cell_centres(self) -> tuple[np.ndarray, np.ndarray]:
        """World x and y of every cell centre, each (ny, nx)."""
        ny, nx = self.shape
        return np.meshgrid(self.origin[0] + (np.arange(nx) + 0.5) * self.res, self.origin[1] + (np.arange(ny) + 0.5) * self.res)

    def map_cells(self, hm: HeightMap) -> np.ndarray:
        """This grid's flat cell index of every cell of `hm` (this grid's map), flattened, with a
        trailing entry for off-map points (`HeightMap.flat_index`); ny·nx (off the grid) where a
        map cell lies outside the grid. Built once: a candidate's cell is then one gather."""
        if self._map_cells is None:
            ny, nx = self.shape
            k = round(self.res / hm.resolution)
            j, i = np.divmod(np.arange(hm.shape[0] * hm.shape[1]), hm.shape[1])
            j, i = j // k, i // k
            self._map_cells = np.append(np.where((j < ny) & (i < nx), j * nx + i, ny * nx), ny * nx)
        return self._map_cells

    def cell_index(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(flat index, inside) of the cell holding each point."""
        idx, inside = self._cells(x, y)
        return np.where(inside, idx, 0), inside

    def _cells(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(flat index where inside, inside) of the cell holding each point (the index is
        meaningless outside)."""
        ny, nx = self.shape
        i = np.floor((np.asarray(x, dtype=float) - self.origin[0]) / self.res).astype(np.int64)
        j = np.floor((np.asarray(y, dtype=float) - self.origin[1]) / self.res).astype(np.int64)
        # A negative index reads as a huge unsigned one: two comparisons test both bounds.
        return j * nx + i, (i.view(np.uint64) < nx) & (j.view(np.uint64) < ny)

    def obstacles(self, walkable: np.ndarray) -> np.ndarray:
        """(ny, nx): cells whose top rises more than `rise` above the lowest height of every
        walkable cell within `obstacle_reach` (a cell with no walkable cell that near counts as
        rising above them) — walkable cells only where they hold such a rise themselves (a cell
        straddling a wall's foot) — and the cells off the map."""
        n = max(1, int(np.ceil(self.params.obstacle_reach / self.res)))
        ref = ndimage.maximum_filter(np.where(walkable, self.low, -np.inf), size=2 * n + 1, mode="constant", cval=-np.inf)
        rises = ~(self.top <= ref + self.rise)
        return ~np.isfinite(self.top) | (rises & (~walkable | (self.top - self.low > self.rise)))

    def field(self, goals: list[tuple[float, float]], walkable: np.ndarray) -> GoalField:
        """The goal field of footholds `goals` (x, y) over the `walkable` cells (ny, nx)."""
        return GoalField(self, goals, walkable)


@functools.cache
def _crossing_fractions(samples: int) -> np.ndarray:
    """`GoalField.crossing`'s interior fractions of the swing line, (samples, 1) (read-only)."""
    t = (np.arange(1, samples + 1) / (samples + 1))[:, None]
    t.flags.writeable = False
    return t


class GoalField:
    """Walking distance to the nearer goal foothold and the walking direction, per grid cell."""

    #: `crossing`: a swing line passing this close to an obstacle (m) most likely meets it.
    CROSSING_NEAR = 0.09

    def __init__(self, walk: Walkability, goals: list[tuple[float, float]], walkable: np.ndarray) -> None:
        self.walk = walk
        p = walk.params
        obstacle = walk.obstacles(walkable)
        #: Obstacle cells (ny, nx).
        self.obstacle = obstacle
        self.has_obstacles = bool(obstacle.any())
        #: Distance of each cell (ny, nx) to the nearest obstacle (m; +inf without any).
        self.obstacle_distance = ndimage.distance_transform_edt(~obstacle) * walk.res if obstacle.any() else np.full(walk.shape, np.inf)
        #: The same flattened, with a trailing +inf cell for points off the grid (`cells`).
        self.obstacle_distance_flat = np.append(self.obstacle_distance.ravel(), np.inf)
        od = self.obstacle_distance.ravel()
        wk = walkable.ravel()
        blocked = wk[walk._s] & wk[walk._d] & walk._steep
        if self.has_obstacles:  # without any, no edge is cut or priced for one (od is +inf)
            cut = od < p.foot_clearance - 1e-9
            blocked |= cut[walk._s] | cut[walk._d] | cut[walk._m1] | cut[walk._m2]
            near = np.minimum(od[walk._s], od[walk._d])
            w = walk._w * (1.0 + p.wall_factor * np.clip((p.wall_soft - near) / p.wall_soft, 0.0, 1.0))
        else:
            w = walk._w
        n = walk.shape[0] * walk.shape[1]
        graph = csr_matrix((np.where(blocked, _CUT, w), walk._indices, walk._indptr), shape=(n, n))
        idx, inside = walk.cell_index(np.array([g[0] for g in goals]), np.array([g[1] for g in goals]))
        if not inside.all():
            raise ValueError(f"goal footholds {goals} lie off the cost-to-go grid")
        dist, pred, _ = dijkstra(graph, directed=True, indices=np.unique(idx), min_only=True, return_predecessors=True, limit=0.5 * _CUT)
        self.dist = np.append(dist, np.inf)  # trailing cell: off the grid
        nx = walk.shape[1]
        here = np.arange(n)
        anc = here.copy()
        for _ in range(p.heading_hops):  # `heading_hops` cells up the shortest-path tree (sources stay put)
            anc = np.where(pred[anc] >= 0, pred[anc], anc)
        di, dj = anc % nx - here % nx, anc // nx - here // nx
        self.direction = np.append(np.where((di != 0) | (dj != 0), np.arctan2(dj, di), np.nan), np.nan)

    def crossing(self, start: np.ndarray, x: np.ndarray, y: np.ndarray, samples: int = 4, near: float = CROSSING_NEAR) -> np.ndarray:
        """(M,) whether the straight line from `start` (x, y, ...) to each (x, y) passes within
        `near` of an obstacle at any of `samples` interior points (all False without obstacles):
        a swing there most likely meets the wall."""
        if not self.has_obstacles:
            return np.zeros(np.shape(x), bool)
        walk, t = self.walk, np.array(_crossing_fractions(samples)[:, 0])
        grid = (float(walk.origin[0]), float(walk.origin[1]), float(walk.res), walk.shape[1], walk.shape[0])
        return crosses(float(start[0]), float(start[1]), np.asarray(x, dtype=float), np.asarray(y, dtype=float), t, self.obstacle_distance_flat, near, *grid)

    def map_cells(self, hm: HeightMap) -> np.ndarray:
        """`Walkability.map_cells`: the index into `dist` of every map cell (one gather a candidate)."""
        return self.walk.map_cells(hm)

    def cells(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Index of each point's cell into `dist`, `direction` and `obstacle_distance_flat`
        (their trailing entry off the grid)."""
        idx, inside = self.walk._cells(x, y)
        return np.where(inside, idx, self.dist.size - 1)

    def cell_of(self, x: float, y: float) -> int:
        """`cells` of one point, in Python floats (the same arithmetic, without numpy's per-call cost)."""
        walk = self.walk
        ny, nx = walk.shape
        i = math.floor((x - walk.origin[0]) / walk.res)
        j = math.floor((y - walk.origin[1]) / walk.res)
        return j * nx + i if 0 <= i < nx and 0 <= j < ny else self.dist.size - 1

    def lookup(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(walking distance in m, walking direction in rad: NaN at the goal cells or where the
        goal is unreachable) of each point's cell; +inf off the grid or cut off from the goal."""
        idx = self.cells(x, y)
        return self.dist[idx], self.direction[idx]
