"""What the planners precompute once per height map (reused by every plan and replan on it).

1. Steppability (`shape_ok`): the filter's shape part C1 ∨ C2 run vectorised over a coarse grid of
   foot positions × `yaw_bins` foot yaws (C3 is relative to a stance foot, so it is left to the
   step search, which runs the full filter on every step).
2. Body validity (`body_valid`) for OMPL's SE(2) body path: a pelvis pose (x, y, ψ) is valid when
   each foot has a steppable foothold near its nominal place (x, y) ± R(ψ)(0, w/2): the
   steppability map dilated by a rectangle of ± `foot_reach_along` along ψ and ± `foot_reach_across`
   across it. So the body may pass over a pit where only stones are steppable, or over a strip
   narrower than a step, while the feet land elsewhere — "the ground under the pelvis" never counts.
   Per query, `region` also keeps the pelvis within two blocks of footholds reachable from the
   start (shape alone would let it cross a gap's flat floor 1 m down).
3. A reachability relaxation (`components`) that certifies `no_plan` quickly: coarse blocks of
   steppable cells joined when a step could link any foothold of one to any of the other (centres
   within the step model's reach plus the block diagonal, height intervals within C3's z_max).
   Every real plan is a path in this graph, so start and goal in different components means no
   plan exists (up to the yaw sampling of the steppability map).
4. The walls the relaxation in 3 steps over (`walled_off`): a cell whose top rises more than the
   highest swing (`max_swing_height` above the higher of its lift-off and touch-down heights)
   above every foothold the start's C3 components hold within a stride of it, plus the filter's
   ε for patch means against foot heights, is a cell no sole passes over; feet on either side of
   a band of such cells across the map can never meet.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy import ndimage
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from ..footholds.filter import FootholdFilter
from .cost_to_go import CostToGoParams, GoalField, Walkability
from .step_model import StepModel


@dataclass(frozen=True)
class TerrainModelParams:
    #: Cell of the steppability / body-validity grids (m): 2 map cells at the default 0.02 m.
    resolution: float = 0.04
    #: Foot yaws (world) at which steppability is evaluated, evenly over 2π; also the body-yaw bins.
    yaw_bins: int = 8
    #: How far along / across the body heading a foot may land from its nominal place for the body
    #: pose to count as valid (m).
    foot_reach_along: float = 0.30
    foot_reach_across: float = 0.06
    #: Blocks of the reachability relaxation, in steppability cells per side.
    block: int = 2
    #: Dilation (blocks, 0.08 m each at the defaults) of the region the pelvis may cross
    #: (`TerrainModel.region`).
    region_dilate: int = 2
    #: Clearance of the pelvis from obstacles (`cost_to_go`: a wall, a ledge's face) beyond half
    #: the nominal stance width (m).
    body_clearance: float = 0.12
    #: The cost-to-go grid (walls and dead ends priced in the heuristics).
    cost_to_go: CostToGoParams = CostToGoParams()
    #: Goal fields kept per map (`TerrainModel.goal_field`; least recently used dropped).
    field_cache: int = 16


def _byte_rows(mask: np.ndarray) -> list[list[bytes]]:
    """A boolean (K, ny, nx) mask as K lists of ny byte rows: `rows[k][j][i]` is 1 where it is set, else 0."""
    return [[row.tobytes() for row in plane] for plane in np.ascontiguousarray(mask, dtype=bool).view(np.uint8)]


class TerrainModel:
    """Precomputed maps of one height map for one robot (see the module docstring)."""

    def __init__(self, filt: FootholdFilter, model: StepModel, params: TerrainModelParams = TerrainModelParams()) -> None:
        t0 = time.perf_counter()
        self.filter, self.model, self.params = filt, model, params
        hm = filt.hm
        x0, y0, x1, y1 = hm.extent
        r = params.resolution
        self.origin = (x0, y0)
        self.nx, self.ny = int(np.floor((x1 - x0) / r)), int(np.floor((y1 - y0) / r))
        xs = x0 + (np.arange(self.nx) + 0.5) * r
        ys = y0 + (np.arange(self.ny) + 0.5) * r
        gx, gy = np.meshgrid(xs, ys)
        self.yaws = np.arange(params.yaw_bins) * (2 * np.pi / params.yaw_bins)
        k = params.yaw_bins
        res = filt.evaluate(gx[None], gy[None], 0.0, self.yaws[:, None, None], 0.0)
        self.shape_ok = (res.c1 | res.c2) & np.isfinite(res.z)  # (K, ny, nx)
        self.mean_height = res.dz  # stance height 0: the patch mean
        self.walk = Walkability(hm, filt.params.z_max, params.cost_to_go)
        self._fields: dict[tuple, GoalField] = {}  # `goal_field`'s cache, most recent last
        self.body_valid = np.stack([self._body_valid(i) for i in range(k)])
        self._valid_rows = _byte_rows(self.body_valid)  # for `body_checker`
        self._reach_graph()
        self._walk_cells()
        self.build_time_s = time.perf_counter() - t0

    # ------------------------------------------------------------------ body validity

    def _body_valid(self, k: int) -> np.ndarray:
        p, r = self.params, self.params.resolution
        yaw = self.yaws[k]
        # Rectangle kernel turned by yaw, in cells.
        half = int(np.ceil(max(p.foot_reach_along, p.foot_reach_across) / r))
        u, v = np.meshgrid(np.arange(-half, half + 1) * r, np.arange(-half, half + 1) * r)  # x, y offsets
        along = np.cos(yaw) * u + np.sin(yaw) * v
        across = -np.sin(yaw) * u + np.cos(yaw) * v
        kernel = (np.abs(along) <= p.foot_reach_along) & (np.abs(across) <= p.foot_reach_across)
        near = ndimage.binary_dilation(self.shape_ok[k], structure=kernel)
        w2 = 0.5 * self.model.nominal_width
        valid = np.ones_like(near)
        for sgn in (1.0, -1.0):  # left foot at +w/2 across the heading, right at −w/2
            di = int(np.round(-sgn * w2 * np.sin(yaw) / r))
            dj = int(np.round(sgn * w2 * np.cos(yaw) / r))
            shifted = np.zeros_like(near)
            src = near[max(dj, 0) : self.ny + min(dj, 0), max(di, 0) : self.nx + min(di, 0)]
            shifted[max(-dj, 0) : self.ny + min(-dj, 0), max(-di, 0) : self.nx + min(-di, 0)] = src
            valid &= shifted
        return valid

    def yaw_bin(self, yaw: np.ndarray | float) -> np.ndarray:
        k = self.params.yaw_bins
        return np.round(np.asarray(yaw) / (2 * np.pi / k)).astype(np.int64) % k

    def cell(self, x: np.ndarray | float, y: np.ndarray | float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(i, j, inside) of the grid cell holding each point."""
        r = self.params.resolution
        i = np.floor((np.asarray(x) - self.origin[0]) / r).astype(np.int64)
        j = np.floor((np.asarray(y) - self.origin[1]) / r).astype(np.int64)
        inside = (i >= 0) & (i < self.nx) & (j >= 0) & (j < self.ny)
        return np.clip(i, 0, self.nx - 1), np.clip(j, 0, self.ny - 1), inside

    def body_checker(self, region: np.ndarray | None = None, clear: np.ndarray | None = None) -> Callable[[float, float, float], bool]:
        """`body_ok` as a closure over lists of byte rows (OMPL calls it per state, so Python-level
        indexing beats numpy scalar access; bytes, unlike nested lists of bools, are built in a
        fifth of the time and hold nothing the garbage collector traverses), optionally also
        requiring the pelvis inside `region` (a block mask from `region`) and on a `clear` cell
        (`body_clearance`)."""
        x0, y0 = self.origin
        r, nx, ny = self.params.resolution, self.nx, self.ny
        k_step, k_n = 2 * np.pi / self.params.yaw_bins, self.params.yaw_bins
        valid = self._valid_rows if clear is None else _byte_rows(self.body_valid & clear[None])
        if region is None:

            def ok(x: float, y: float, yaw: float) -> bool:
                i, j = int((x - x0) / r), int((y - y0) / r)
                return 0 <= i < nx and 0 <= j < ny and valid[int(round(yaw / k_step)) % k_n][j][i] == 1

            return ok
        inv_b = 1.0 / self.block_size
        nyb, nxb = region.shape
        allowed = region.tolist()

        def ok_in(x: float, y: float, yaw: float) -> bool:
            i, j = int((x - x0) / r), int((y - y0) / r)
            ib, jb = int((x - x0) * inv_b), int((y - y0) * inv_b)
            return 0 <= i < nx and 0 <= j < ny and 0 <= ib < nxb and 0 <= jb < nyb and allowed[jb][ib] and valid[int(round(yaw / k_step)) % k_n][j][i] == 1

        return ok_in

    def body_ok_many(self, x: np.ndarray, y: np.ndarray, yaw: np.ndarray, region: np.ndarray | None = None, clear: np.ndarray | None = None) -> np.ndarray:
        """`body_checker(region, clear)`'s verdict on many poses at once, with its arithmetic
        (indices truncated toward zero as Python's int() does, yaw bins rounded half to even as
        round() does), for a fraction of the per-state cost: the straight body path's check."""
        x0, y0 = self.origin
        r = self.params.resolution
        k_step, k_n = 2 * np.pi / self.params.yaw_bins, self.params.yaw_bins
        x, y, yaw = (np.asarray(v, dtype=float) for v in (x, y, yaw))
        i, j = np.trunc((x - x0) / r).astype(np.int64), np.trunc((y - y0) / r).astype(np.int64)
        ok = (i >= 0) & (i < self.nx) & (j >= 0) & (j < self.ny)
        if region is not None:
            inv_b = 1.0 / self.block_size
            ib, jb = np.trunc((x - x0) * inv_b).astype(np.int64), np.trunc((y - y0) * inv_b).astype(np.int64)
            ok &= (ib >= 0) & (jb >= 0) & (ib < region.shape[1]) & (jb < region.shape[0])
        k = np.round(yaw / k_step).astype(np.int64) % k_n
        i, j = np.where(ok, i, 0), np.where(ok, j, 0)
        ok &= self.body_valid[k, j, i]
        if clear is not None:
            ok &= clear[j, i]
        if region is not None:
            ok &= region[np.where(ok, jb, 0), np.where(ok, ib, 0)]
        return ok

    def body_ok(self, x: float, y: float, yaw: float) -> bool:
        """Body-pose validity for OMPL (scalar, called per state)."""
        r = self.params.resolution
        i = int((x - self.origin[0]) / r)
        j = int((y - self.origin[1]) / r)
        if i < 0 or j < 0 or i >= self.nx or j >= self.ny:
            return False
        k = int(round(yaw / (2 * np.pi / self.params.yaw_bins))) % self.params.yaw_bins
        return bool(self.body_valid[k, j, i])

    # ------------------------------------------------------------------ reachability relaxation

    @property
    def _zmax_relaxed(self) -> float:
        # C3 compares a target's patch mean with the stance foot's centre height; the graph uses
        # patch means on both ends, which differ from a centre height by at most about ε.
        return self.filter.params.z_max + self.filter.params.eps

    def _reach_graph(self) -> None:
        b, r = self.params.block, self.params.resolution
        ny, nx = self.ny // b * b, self.nx // b * b
        ok = self.shape_ok[:, :ny, :nx]
        h = np.where(ok, self.mean_height[:, :ny, :nx], np.nan)
        blocks = h.reshape(h.shape[0], ny // b, b, nx // b, b).transpose(1, 3, 0, 2, 4).reshape(ny // b, nx // b, -1)
        with np.errstate(all="ignore"):
            import warnings

            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)
                lo, hi = np.nanmin(blocks, axis=2), np.nanmax(blocks, axis=2)
        steppable = np.isfinite(lo)
        self.block_size = b * r
        self.block_lo, self.block_hi, self.block_ok = lo, hi, steppable
        jj, ii = np.nonzero(steppable)
        ids = -np.ones(steppable.shape, np.int64)
        ids[jj, ii] = np.arange(jj.size)
        self.block_ids = ids
        radius = self.model.reach + np.sqrt(2) * self.block_size
        n = int(np.ceil(radius / self.block_size))
        du, dv = np.meshgrid(np.arange(-n, n + 1), np.arange(-n, n + 1))
        sel = (np.hypot(du, dv) * self.block_size <= radius) & ((dv > 0) | ((dv == 0) & (du > 0)))
        du, dv = du[sel], dv[sel]
        a_j, b_j = jj[:, None], jj[:, None] + dv[None, :]
        a_i, b_i = ii[:, None], ii[:, None] + du[None, :]
        inside = (b_j >= 0) & (b_j < steppable.shape[0]) & (b_i >= 0) & (b_i < steppable.shape[1])
        b_jc, b_ic = np.clip(b_j, 0, steppable.shape[0] - 1), np.clip(b_i, 0, steppable.shape[1] - 1)
        a_lo, a_hi = lo[a_j, a_i], hi[a_j, a_i]
        b_lo, b_hi = lo[b_jc, b_ic], hi[b_jc, b_ic]
        zmax = self._zmax_relaxed
        base = inside & steppable[b_jc, b_ic]
        for with_c3 in (False, True):
            e = base & ((b_lo - a_hi <= zmax) & (a_lo - b_hi <= zmax) if with_c3 else True)
            src = np.broadcast_to(ids[a_j, a_i], e.shape)[e]
            dst = ids[b_jc, b_ic][e]
            g = coo_matrix((np.ones(src.size), (src, dst)), shape=(jj.size, jj.size))
            labels = connected_components(g, directed=False)[1]
            if with_c3:
                self.labels_c3 = labels
            else:
                self.labels_xy = labels
        self._block_centres = np.stack([self.origin[0] + (ii + 0.5) * self.block_size, self.origin[1] + (jj + 0.5) * self.block_size], axis=1)
        self._block_lo_flat, self._block_hi_flat = lo[jj, ii], hi[jj, ii]
        from scipy.spatial import cKDTree

        self._block_tree = cKDTree(self._block_centres) if jj.size else None

    def near_components(self, x: float, y: float, z: float | None, with_c3: bool = True) -> set[int]:
        """Components holding a steppable block one step from a foot at (x, y) and height z
        (height ignored when `with_c3` is False or z is None); the last few answers are kept
        (a plan asks for the same feet's components in its certificate, region and goal field)."""
        key = (x, y, z if with_c3 else None, with_c3)
        cache = self.__dict__.setdefault("_near_cache", {})
        hit = cache.get(key)
        if hit is None:
            hit = cache[key] = frozenset(self._near_components(x, y, z, with_c3))
            while len(cache) > 64:
                cache.pop(next(iter(cache)))
        return set(hit)

    def _near_components(self, x: float, y: float, z: float | None, with_c3: bool) -> set[int]:
        if self._block_tree is None:
            return set()
        near = np.asarray(self._block_tree.query_ball_point([x, y], self.model.reach + np.sqrt(0.5) * self.block_size), dtype=np.int64)
        if with_c3 and z is not None and near.size:
            zmax = self._zmax_relaxed
            near = near[(self._block_lo_flat[near] - z <= zmax) & (z - self._block_hi_flat[near] <= zmax)]
        labels = self.labels_c3 if with_c3 else self.labels_xy
        return set(np.unique(labels[near]).tolist())

    def region(self, starts: list[tuple[float, float, float]], dilate_blocks: int | None = None) -> np.ndarray:
        """Blocks (ny_b, nx_b) in a C3 component one step from any start foot, dilated by
        `dilate_blocks` (default `TerrainModelParams.region_dilate`): where the pelvis may go.

        The body-validity map knows only the footholds' shape, so a gap's flat floor 1 m down is
        as valid as the corridor beside it and OMPL happily routes the pelvis over it; keeping
        the pelvis over (or within a block or two of) footholds reachable from the start keeps
        the body path on the walkable surface. The dilation bridges gaps a step can cross and
        the space between stepping stones."""
        d = self.params.region_dilate if dilate_blocks is None else dilate_blocks
        comps: set[int] = set()
        for sx, sy, sz in starts:
            comps |= self.near_components(sx, sy, sz, with_c3=True)
        jj, ii = np.nonzero(self.block_ok)
        mask = np.zeros(self.block_ok.shape, bool)
        if comps:
            keep = np.isin(self.labels_c3, np.fromiter(comps, np.int64))
            mask[jj[keep], ii[keep]] = True
        if d > 0:
            mask = ndimage.binary_dilation(mask, structure=np.ones((3, 3), bool), iterations=d)
        return mask

    def forget_queries(self) -> None:
        """Drop what earlier plans cached per query (goal fields, feet's components), so the next
        plan pays for its goal as a new one; the per-map tables stay."""
        self._fields.clear()
        self.__dict__.pop("_near_cache", None)

    def goal_field(self, goals: list[tuple[float, float, float]]) -> GoalField:
        """The cost-to-go field of goal footholds (x, y, z), cached per goal: walkable are the
        steppable cells in the goals' components of the reachability relaxation (C3)."""
        key = tuple(tuple(round(v, 4) for v in g) for g in goals)
        f = self._fields.pop(key, None)
        if f is None:
            comps: set[int] = set()
            for gx, gy, gz in goals:
                comps |= self.near_components(gx, gy, gz, with_c3=True)
            comp = np.where(self._walk_block >= 0, self.labels_c3[np.maximum(self._walk_block, 0)], -1)
            walkable = self._walk_steppable & np.isin(comp, np.fromiter(comps, np.int64, len(comps)))
            f = self.walk.field([(g[0], g[1]) for g in goals], walkable)
        self._fields[key] = f
        while len(self._fields) > self.params.field_cache:
            self._fields.pop(next(iter(self._fields)))
        return f

    def _walk_cells(self) -> None:
        """Per cost-to-go cell: whether a steppability cell in it is steppable, and its block id
        (−1: none); and per steppability cell its cost-to-go cell (for `body_clear`)."""
        walk = self.walk
        steppable = self.shape_ok.any(axis=0)
        gx, gy = np.meshgrid(self.origin[0] + (np.arange(self.nx) + 0.5) * self.params.resolution, self.origin[1] + (np.arange(self.ny) + 0.5) * self.params.resolution)
        self._cell_walk, inside = walk.cell_index(gx, gy)
        self._cell_walk = np.where(inside, self._cell_walk, -1)
        flat = np.zeros(walk.shape[0] * walk.shape[1], bool)
        np.logical_or.at(flat, self._cell_walk[inside & steppable], True)
        self._walk_steppable = flat.reshape(walk.shape)
        cx, cy = walk.cell_centres()
        ib = np.floor((cx - self.origin[0]) / self.block_size).astype(np.int64)
        jb = np.floor((cy - self.origin[1]) / self.block_size).astype(np.int64)
        ok = (ib >= 0) & (ib < self.block_ids.shape[1]) & (jb >= 0) & (jb < self.block_ids.shape[0])
        self._walk_block = np.where(ok, self.block_ids[np.clip(jb, 0, self.block_ids.shape[0] - 1), np.clip(ib, 0, self.block_ids.shape[1] - 1)], -1)

    def body_clear(self, field: GoalField) -> np.ndarray:
        """(ny, nx): pelvis cells at least half the nominal stance width plus `body_clearance`
        from the field's obstacles (a distance transform at this grid's resolution; an obstacle
        cell of the coarser cost-to-go grid counts whole)."""
        obstacle = np.where(self._cell_walk >= 0, field.obstacle.ravel()[np.maximum(self._cell_walk, 0)], False)
        if not obstacle.any():
            return np.ones(obstacle.shape, bool)
        r = self.params.resolution
        dist = ndimage.distance_transform_edt(~obstacle) * r - 0.5 * r
        return dist >= 0.5 * self.model.nominal_width + self.params.body_clearance

    def walled_off(self, starts: list[tuple[float, float, float]], goal: tuple[float, float]) -> bool:
        """Whether walls no swing clears separate every start foot from `goal` (see the module
        docstring, item 4; a relaxation: False whenever a plan may exist)."""
        walk, m = self.walk, self.model
        blocks = self.region(starts, dilate_blocks=0)
        hi = np.where(blocks & self.block_ok, self.block_hi, -np.inf)
        gx, gy = walk.cell_centres()
        ib = np.clip(np.floor((gx - self.origin[0]) / self.block_size).astype(np.int64), 0, hi.shape[1] - 1)
        jb = np.clip(np.floor((gy - self.origin[1]) / self.block_size).astype(np.int64), 0, hi.shape[0] - 1)
        foot = hi[jb, ib]  # highest reachable foothold of each cell's block
        stride = m.max_forward + m.max_backward + self.filter.params.sole.l_f + self.filter.params.sole.l_r
        n = int(np.ceil(stride / walk.res))
        near = ndimage.maximum_filter(foot, size=2 * n + 1, mode="constant", cval=-np.inf)
        # A blocked cell is 0.08 m across at the default grid, four map cells: the swing check's
        # samples lie under 2 cm apart and read tall terrain one map cell round each sole point
        # (`swing.TALL_OBSTACLE`), so no planned swing passes between two of them over it.
        passable = ~(walk.top > near + m.max_swing_height + self.filter.params.eps)
        labels, _ = ndimage.label(passable, structure=np.ones((3, 3), bool))
        xs = np.array([s[0] for s in starts] + [goal[0]])
        ys = np.array([s[1] for s in starts] + [goal[1]])
        idx, inside = walk.cell_index(xs, ys)
        lab = np.where(inside, labels.ravel()[idx], 0)
        return bool(lab[-1] != 0 and all(a != 0 and a != lab[-1] for a in lab[:-1]))

    def connected(self, starts: list[tuple[float, float, float]], goal: tuple[float, float, float], with_c3: bool = True) -> bool:
        """Whether the relaxation links any start foot to a foothold one step from `goal`, or a
        start foot is itself one step from the goal."""
        gx, gy, gz = goal
        zmax = self._zmax_relaxed
        for sx, sy, sz in starts:
            if np.hypot(sx - gx, sy - gy) <= self.model.reach and (not with_c3 or abs(sz - gz) <= zmax):
                return True
        goal_c = self.near_components(gx, gy, gz, with_c3)
        return any(self.near_components(sx, sy, sz, with_c3) & goal_c for sx, sy, sz in starts)
