"""Compiled inner loops of a node's expansion (numba, compiled on import and cached on disk).

An expansion ranks a lattice of several hundred candidates; as numpy expressions that ranking
is a hundred small array operations a node, most of their cost numpy's own per-call work. These
loops do the same arithmetic element by element, operation for operation in numpy's order
(IEEE double arithmetic, no fast-math, the same libm functions), so their results are bit for
bit those of the array expressions that the docstrings name (tests/test_planning_kernels.py).

Each kernel is compiled for its one signature (and called once, `_warm_up`) when this module
is imported, so a process that imports the planner (the bench's forkserver) has them ready
before its first plan. numba keeps the machine code in its cache (`__pycache__` beside this
file, or NUMBA_CACHE_DIR; the import fails where neither can be written), so only the first
import after a change compiles: about 5 s on an idle core (10-30 s on the loaded 2 cores), a
cached import about 0.5 s (numba's own import 0.4 s more).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

_TAU = 2.0 * np.pi


@njit("f8(f8)", cache=True)
def wrap(a: float) -> float:
    """`frames.wrap_angle` of one value: (a + π) mod 2π − π (Python's and numpy's float modulo)."""
    return (a + np.pi) % _TAU - np.pi


@njit("i8(f8, f8, f8, f8, f8, i8, i8, i8)", cache=True)
def grid_cell(x: float, y: float, x0: float, y0: float, res: float, nx: int, ny: int, outside: int) -> int:
    """Flat index j·nx + i of the grid cell holding (x, y), i = ⌊(x − x0) / res⌋ (likewise j), or
    `outside` off the grid (`LaneField.lookup`'s and `GoalField.cells`' arithmetic)."""
    i = math.floor((x - x0) / res)
    j = math.floor((y - y0) / res)
    return j * nx + i if 0 <= i < nx and 0 <= j < ny else outside


@njit("i8(f8, f8, f8, f8, f8, i8, i8)", cache=True)
def map_cell(x: float, y: float, x0: float, y0: float, inv_res: float, nx: int, ny: int) -> int:
    """`HeightMap.flat_index` of one point: i = ⌊(x − x0) · (1 / res)⌋ (likewise j), ny·nx off the map."""
    i = math.floor((x - x0) * inv_res)
    j = math.floor((y - y0) * inv_res)
    return j * nx + i if 0 <= i < nx and 0 <= j < ny else ny * nx


@njit("f8(f8, f8, f8, f8, b1, f8, f8, f8, f8)", cache=True)
def goal_distance(x: float, y: float, gx: float, gy: float, use_walk: bool, walk: float, cut_off: float, ratio: float, res2: float) -> float:
    """A foot's distance to its goal foothold (`search._steps_bound`): the straight line, or with
    the goal field (`use_walk`, the field's `walk` at the foot's cell) the walk where it is a
    detour (+inf walk: the line plus `cut_off`)."""
    d = np.hypot(x - gx, y - gy)
    if not use_walk:
        return d
    if not math.isfinite(walk):
        walk = d + cut_off
    return walk if walk > ratio * d + res2 else d


@njit("f8[:](f8[:], f8[:], f8, f8, i8[:], f8[:], b1, f8, f8, f8)", cache=True)
def goal_distances(x, y, gx, gy, cells, walk, use_walk, cut_off, ratio, res2):  # type: ignore[no-untyped-def]
    """`goal_distance` of each foot (x, y) with the field's walk at its cell (`cells` index `walk`;
    both unused without `use_walk`)."""
    out = np.empty(x.size)
    for k in range(x.size):
        out[k] = goal_distance(x[k], y[k], gx, gy, use_walk, walk[cells[k]] if use_walk else 0.0, cut_off, ratio, res2)
    return out


@njit("f8(f8, f8)", cache=True)
def maximum(a: float, b: float) -> float:
    """`np.maximum` of two values (NaN if either is)."""
    if a != a or b != b:
        return a + b
    return a if a >= b else b


@njit("f8(f8, f8)", cache=True)
def minimum(a: float, b: float) -> float:
    """`np.minimum` of two values (NaN if either is)."""
    if a != a or b != b:
        return a + b
    return a if a <= b else b


@njit(
    "Tuple((f8[:], f8[:], f8[:], i8[:], f8[:], i8[:]))(f8, f8, f8, f8, f8, f8[:], f8[:], f8[:], b1, f8, f8, f8, f8, f8, f8, i8, i8, f8[:], i8[:], b1)",
    cache=True,
)
def place_candidates(sx, sy, syaw, c, s, dx, dy, dyaw, with_goal, gx, gy, gyaw, x0, y0, inv_res, nx, ny, heights, field_of_map, use_field):  # type: ignore[no-untyped-def]
    """The lattice offsets (dx, dy, dyaw) laid out from a stance foot at (sx, sy, syaw) (c, s: the
    cosine and sine of syaw): x = sx + c·dx − s·dy, y = sy + s·dx + c·dy, yaw = syaw + dyaw, then
    (`with_goal`) the goal foothold (gx, gy, gyaw) as the last row; each row's map cell
    (`map_cell` on the map's origin x0, y0, 1 / res and shape), its height there (`heights`: the
    map's flattened table with its trailing off-map entry) and, `use_field`, its goal-field cell
    (`field_of_map`: `GoalField.map_cells`; zeros without)."""
    n = dx.size + (1 if with_goal else 0)
    x, y, yaw = np.empty(n), np.empty(n), np.empty(n)
    cell, field_cell = np.empty(n, np.int64), np.zeros(n, np.int64)
    z = np.empty(n)
    for k in range(dx.size):
        x[k] = sx + c * dx[k] - s * dy[k]
        y[k] = sy + s * dx[k] + c * dy[k]
        yaw[k] = syaw + dyaw[k]
    if with_goal:
        x[n - 1], y[n - 1], yaw[n - 1] = gx, gy, gyaw
    for k in range(n):
        cell[k] = map_cell(x[k], y[k], x0, y0, inv_res, nx, ny)
        z[k] = heights[cell[k]]
        if use_field:
            field_cell[k] = field_of_map[cell[k]]
    return x, y, yaw, cell, z, field_cell


@njit(
    "Tuple((f8[:], f8[:]))(f8[:], f8[:], f8[:], i8[:], f8, f8, f8, i8, i8, f8[:], f8[:], f8[:],"
    " b1, f8, f8, b1, f8[:], f8, f8, f8, b1, f8, f8, f8, f8, f8, f8, f8, f8, f8, f8, f8, f8, b1, f8[:], f8, f8, f8)",
    cache=True,
)
def guided_terms(  # type: ignore[no-untyped-def]
    x, y, yaw, field_cell,
    lane_x0, lane_y0, lane_res, lane_nx, lane_ny, progress, deviation, heading,
    with_goal, gx, gy, use_walk, walk, cut_off, ratio, res2, with_other, d_other, goal_scale,
    length, scale, rem_other, turn_tol, turn_other, turn_scale, turn_div,
    w_lane, w_heading, w_heading_sq, with_wall, wall_distance, w_wall, wall_margin, corridor,
):  # fmt: skip
    """`search.guided_heuristic`'s (h, extra cost) of candidates (x, y, yaw) of one foot (field
    cells `field_cell`), element by element in its numpy arithmetic:

    * its lane (`LaneField`: grid origin, resolution, shape, and the progress, deviation and
      heading tables read at each cell, trailing entry off the grid) gives progress p and
      deviation d;
    * the goal term `goal_scale` · (`goal_distance` to the foot's goal foothold, when
      `with_goal`, + `d_other`, the other foot's, when `with_other`);
    * h = scale · (((length − p) + min(d, 1000)) + rem_other) + goal term + turn_scale ·
      (max(e − turn_tol, 0) + turn_other) / turn_div, e = |wrap(yaw − lane heading)|;
    * extra = w_lane · d + (w_heading · e + w_heading_sq · e · e) (+ w_wall · max(0, wall_margin
      − wall_distance at the field cell), `with_wall`), +inf where d > corridor."""
    n = x.size
    h, extra = np.empty(n), np.empty(n)
    outside = lane_nx * lane_ny
    for k in range(n):
        cell = grid_cell(x[k], y[k], lane_x0, lane_y0, lane_res, lane_nx, lane_ny, outside)
        prog, dev = progress[cell], deviation[cell]
        d = goal_distance(x[k], y[k], gx, gy, use_walk, walk[field_cell[k]] if use_walk else 0.0, cut_off, ratio, res2) if with_goal else 0.0
        if with_other:
            d = d + d_other
        hv = scale * (((length - prog) + minimum(dev, 1e3)) + rem_other) + goal_scale * d
        err = abs(wrap(yaw[k] - heading[cell]))
        h[k] = hv + turn_scale * (maximum(err - turn_tol, 0.0) + turn_other) / turn_div
        e = w_lane * dev + (w_heading * err + w_heading_sq * err * err)
        if with_wall:
            e = e + w_wall * maximum(0.0, wall_margin - wall_distance[field_cell[k]])
        extra[k] = e if dev <= corridor else np.inf
    return h, extra


@njit("f8[:](f8[:], f8[:], f8[:], f8, f8)", cache=True)
def travel_directions(x, y, yaw, fx, fy):  # type: ignore[no-untyped-def]
    """The way each foot travelled from (fx, fy) to (x, y): atan2 of the move, or its heading
    `yaw` where it turned in place (moved less than 1 µm)."""
    out = np.empty(x.size)
    for k in range(x.size):
        tx, ty = x[k] - fx, y[k] - fy
        out[k] = yaw[k] if np.hypot(tx, ty) < 1e-6 else math.atan2(ty, tx)
    return out


@njit("f8[:](f8[:], f8[:], f8[:], f8[:], f8[:], f8[:, :], i8, f8[:], i8, f8, f8, f8, i8, i8, f8)", cache=True)
def toe_rise(x, y, yaw, z, direction, pts, bins, maps, stride, x0, y0, inv_res, nx, ny, tolerance):  # type: ignore[no-untyped-def]
    """`toe.ToeRise.rise`: per foot (x, y, yaw) at height z travelling toward `direction`, the
    highest of its direction bin's map (`maps`: the bins' flattened maps, `stride` apart, each
    with a trailing off-map entry) under its sole points `pts` (P, 2; `map_cell` on the map's
    grid), less z and `tolerance`, floored at 0 (0 where that is not finite)."""
    out = np.empty(x.size)
    per_rad = bins / _TAU
    for k in range(x.size):
        c, s = math.cos(yaw[k]), math.sin(yaw[k])
        base = (int(np.round(direction[k] * per_rad)) % bins) * stride
        top = -np.inf
        for p in range(pts.shape[0]):
            px = x[k] + c * pts[p, 0] - s * pts[p, 1]
            py = y[k] + s * pts[p, 0] + c * pts[p, 1]
            top = maximum(top, maps[base + map_cell(px, py, x0, y0, inv_res, nx, ny)])
        r = top - z[k] - tolerance
        out[k] = maximum(r, 0.0) if math.isfinite(r) else 0.0
    return out


@njit("void(f8[:], f8[:], f8[:], f8[:], f8[:])", cache=True)
def foot_path(start, target, w, fx, fy):  # type: ignore[no-untyped-def]
    """The foot frame's x and y along one swing at horizontal weights `w` (`swing.swing_poses`'
    arithmetic): start + w · (target − start), into `fx` and `fy`."""
    for j in range(w.size):
        fx[j] = start[0] + w[j] * (target[0] - start[0])
        fy[j] = start[1] + w[j] * (target[1] - start[1])


@njit("b1[:](f8[:, :], f8[:, :], f8[:], f8[:, :], f8[:], f8[:], f8[:], f8, f8, f8, f8, f8, i8, i8)", cache=True)
def flat_swings_clear(start, target, w, pts, hi_table, lo_table, exact, tol, end_tol, x0, y0, inv_res, nx, ny):  # type: ignore[no-untyped-def]
    """`swing.FlatSwings.clear` of swings from `start` (one shared row, or one per swing) to
    `target` ((M, 4)) whose foot frames follow `foot_path` at horizontal weights `w` (K): the
    bound test (highest minus lowest of the `hi_table` / `lo_table` bounds along the path ≤
    `tol`) and, where it fails but the path's highest bound lies within `tol` of both ends' own,
    the end test (that bound ≤ the lowest `exact` height under the sole points `pts` at lift-off
    and touch-down, + `end_tol`)."""
    m, k = target.shape[0], w.size
    out = np.empty(m, np.bool_)
    fx, fy = np.empty(k), np.empty(k)
    for r in range(m):
        st = start[0] if start.shape[0] == 1 else start[r]
        foot_path(st, target[r], w, fx, fy)
        top, low = -np.inf, np.inf
        for j in range(k):
            cell = map_cell(fx[j], fy[j], x0, y0, inv_res, nx, ny)
            top = maximum(top, hi_table[cell])
            low = minimum(low, lo_table[cell])
        out[r] = top - low <= tol
        first = hi_table[map_cell(fx[0], fy[0], x0, y0, inv_res, nx, ny)]
        last = hi_table[map_cell(fx[k - 1], fy[k - 1], x0, y0, inv_res, nx, ny)]
        if out[r] or not top <= minimum(first, last) + tol:
            continue
        dyaw = wrap(target[r, 3] - st[3])
        ground = np.inf
        for j in (0, k - 1):
            fyaw = st[3] + w[j] * dyaw
            c, s = math.cos(fyaw), math.sin(fyaw)
            for p in range(pts.shape[0]):
                qx = fx[j] + c * pts[p, 0] - s * pts[p, 1]
                qy = fy[j] + s * pts[p, 0] + c * pts[p, 1]
                ground = minimum(ground, exact[map_cell(qx, qy, x0, y0, inv_res, nx, ny)])
        out[r] = top <= ground + end_tol
    return out


@njit("b1(f8, f8, f8, f8, f8, f8, f8, f8, f8)", cache=True)
def over_sole(px: float, py: float, fx: float, fy: float, c: float, s: float, back: float, front: float, half_width: float) -> bool:
    """Whether (px, py) lies over the sole rectangle (−back ≤ u ≤ front, |v| ≤ half_width in the
    foot frame, edge tolerances included) of a foot at (fx, fy) whose yaw has cosine c and sine s."""
    dx, dy = px - fx, py - fy
    u, v = c * dx + s * dy, -s * dx + c * dy
    return u >= back and u <= front and abs(v) <= half_width


@njit(
    "f8[:, :](f8[:, :], f8[:, :], f8[:, :], f8[:], f8[:], f8[:], b1, f8[:], b1, f8, f8, f8, f8, f8, f8, f8, f8, f8, f8, i8, i8)",
    cache=True,
)
def swing_need(  # type: ignore[no-untyped-def]
    start, target, pts, s, w, exact, use_tall, tall, dilate,
    back, front, half_width, margin, slack, tol, tall_above, x0, y0, inv_res, nx, ny,
):  # fmt: skip
    """`swing._obstacles`' need (M, K): per swing and sample the height z_ref must reach, the
    highest obstacle under the sole points `pts` (P, 2) plus `margin` (−inf without any), for
    foot frames along `foot_path` (at progress `s` and horizontal weights `w`, K each) from
    `start` (one shared row or one per swing) to `target` ((M, 4)).

    A point's terrain is `exact` at its map cell (`use_tall`: where `tall` there rises more than
    `tall_above` over both ends, the larger of the two); it is an obstacle where it rises more
    than `tol` above the blend (1 − s)·(its terrain at lift-off) + s·(at touch-down) (+inf where
    that is not finite). Over the lift-off or touch-down sole (`over_sole` with back, front,
    half_width) it reads `exact` (with `use_tall`) and needs −`slack` instead of the margin.
    `dilate`: each interior sample also takes the larger of its two neighbours' values (and
    their footprint flags), and the need is the larger of the plain and the dilated one."""
    m, k = target.shape[0], w.size
    n_pts = pts.shape[0]
    need = np.full((m, k), -np.inf)
    fx, fy = np.empty(k), np.empty(k)
    terrain, ex, lim = np.empty((k, n_pts)), np.empty((k, n_pts)), np.empty((k, n_pts))
    own = np.empty((k, n_pts), np.bool_)
    for r in range(m):
        st = start[0] if start.shape[0] == 1 else start[r]
        tg = target[r]
        foot_path(st, tg, w, fx, fy)
        dyaw = wrap(tg[3] - st[3])
        hi = maximum(st[2], tg[2]) + tall_above
        cs, ss = math.cos(st[3]), math.sin(st[3])
        ct, stg = math.cos(tg[3]), math.sin(tg[3])
        for j in range(k):
            fyaw = st[3] + w[j] * dyaw
            c, sn = math.cos(fyaw), math.sin(fyaw)
            for p in range(n_pts):
                px = fx[j] + c * pts[p, 0] - sn * pts[p, 1]
                py = fy[j] + sn * pts[p, 0] + c * pts[p, 1]
                cell = map_cell(px, py, x0, y0, inv_res, nx, ny)
                e = exact[cell]
                ex[j, p] = e
                terrain[j, p] = maximum(e, tall[cell]) if use_tall and tall[cell] > hi else e
                own[j, p] = over_sole(px, py, st[0], st[1], cs, ss, back, front, half_width) or over_sole(px, py, tg[0], tg[1], ct, stg, back, front, half_width)
        for j in range(k):
            for p in range(n_pts):
                b = (1.0 - s[j]) * ex[0, p] + s[j] * ex[k - 1, p]
                lim[j, p] = (b if math.isfinite(b) else np.inf) + tol
        for version in range(2 if dilate else 1):
            for j in range(k):
                for p in range(n_pts):
                    t, o = terrain[j, p], own[j, p]
                    e = ex[j, p]
                    if version == 1 and 0 < j < k - 1:
                        t = maximum(maximum(t, terrain[j - 1, p]), terrain[j + 1, p])
                        o = o or own[j - 1, p] or own[j + 1, p]
                        e = maximum(maximum(e, ex[j - 1, p]), ex[j + 1, p])
                    if o and use_tall:
                        t = e
                    if t > lim[j, p]:
                        need[r, j] = maximum(need[r, j], t + (-slack if o else margin))
    return need


@njit("Tuple((i8[:], i8[:]))(f8[:], i8, i8, i8)", cache=True)
def best_first(f, goal_row, first, block):  # type: ignore[no-untyped-def]
    """(head, tail) of the rows of finite `f`: the head, those whose f is among the `block`
    smallest (every tie of the block-th included), in a stable sort by f (ties by row), with row
    `goal_row` (≥ 0, f finite) moved to the front when it is not among the first `first`; the
    tail, the others in row order (each f above every head row's but the goal's)."""
    rows = np.empty(f.size, np.int64)
    n = 0
    for r in range(f.size):
        if math.isfinite(f[r]):
            rows[n] = r
            n += 1
    rows = rows[:n]
    values = f[rows]
    if n <= block:
        head, tail = rows[np.argsort(values, kind="mergesort")], rows[:0]
    else:
        near = values <= np.partition(values, block - 1)[block - 1]
        part = rows[near]
        head, tail = part[np.argsort(f[part], kind="mergesort")], rows[~near]
    if goal_row >= 0 and math.isfinite(f[goal_row]):
        fg = f[goal_row]
        rank = 0
        for r in rows:
            if f[r] < fg or (f[r] == fg and r < goal_row):
                rank += 1
        if rank >= first:
            if rank < head.size:  # in the head, at `rank`: to the front
                head[1 : rank + 1] = head[:rank].copy()
                head[0] = goal_row
            else:
                head = np.concatenate((np.array([goal_row]), head))
                tail = tail[tail != goal_row]
    return head, tail


@njit("b1[:](i8[:], f8[:], f8[:], f8[:], f8, f8, f8, f8, b1, f8, b1, f8, f8, f8, f8[:], f8[:])", cache=True)
def lattice_reach(rows, z, high, low, stance_z, swing_x, swing_y, swing_z, with_rise, rise_limit, with_stride, stride_rise, stride_up, stride_down, x, y):  # type: ignore[no-untyped-def]
    """`expansion._LatticeReach.screen`: lattice rows `rows` at map heights `z` (theirs) pass
    where low ≤ z − stance_z ≤ high (the row's rise bounds) and (`with_rise`) |z − swing_z| ≤
    `rise_limit`, and (`with_stride`) where that rise is ≥ `stride_rise`, the travel from the
    swing foot to (x, y)[row] is ≤ `stride_up` (rising) or `stride_down` (dropping); a NaN
    height passes."""
    ok = np.empty(rows.size, np.bool_)
    for k in range(rows.size):
        zk, r = z[k], rows[k]
        if zk != zk:
            ok[k] = True
            continue
        dz = zk - stance_z
        v = dz <= high[r] and dz >= low[r]
        rise = abs(zk - swing_z)
        if with_rise:
            v = v and rise <= rise_limit
        if with_stride and v and rise >= stride_rise:
            v = np.hypot(x[r] - swing_x, y[r] - swing_y) <= (stride_down if zk < swing_z else stride_up)
        ok[k] = v
    return ok


@njit("b1[:](f8, f8, f8[:], f8[:], f8[:], f8[:], f8, f8, f8, f8, i8, i8)", cache=True)
def crosses(sx, sy, x, y, fractions, distance, near, x0, y0, res, nx, ny):  # type: ignore[no-untyped-def]
    """`cost_to_go.GoalField.crossing`: per point (x, y), whether the line from (sx, sy) to it
    passes within `near` of an obstacle at the `fractions` of its way (`distance`: the field's
    obstacle distance per `grid_cell`, its trailing entry off the grid)."""
    out = np.zeros(x.size, np.bool_)
    outside = distance.size - 1
    for k in range(x.size):
        dx, dy = x[k] - sx, y[k] - sy
        for t in fractions:
            if distance[grid_cell(sx + t * dx, sy + t * dy, x0, y0, res, nx, ny, outside)] < near:
                out[k] = True
                break
    return out


def _warm_up() -> None:
    """Call every kernel once, on empty arrays (flags off, ones for numbers): a dispatcher's first call
    sets up its runtime state, about 3 ms in all that would otherwise fall on a process's first
    plan (the bench forks one process a problem from a forkserver that imported the planner)."""
    from numba import types
    from numba.core.registry import CPUDispatcher

    def empty(t: types.Type) -> object:
        if isinstance(t, types.Array):
            return np.zeros((0,) * t.ndim, dtype=np.bool_ if isinstance(t.dtype, types.Boolean) else str(t.dtype))
        return False if isinstance(t, types.Boolean) else (1 if isinstance(t, types.Integer) else 1.0)

    for kernel in list(globals().values()):
        if isinstance(kernel, CPUDispatcher):
            kernel(*(empty(t) for t in kernel.signatures[0]))


_warm_up()
