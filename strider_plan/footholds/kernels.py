"""The filter's batch path as one compiled loop (numba, compiled on first import, cached on disk).

`FootholdFilter.evaluate_rows` (the footstep planner's path) gathers the patch heights of a chunk
of candidates and tests C1, C2 (where C1 fails) and C3 on them; as numpy expressions that is a dozen array operations
over (N, N, M) arrays a chunk. `patch_rows` does the same arithmetic per sample, operation for
operation in numpy's order (IEEE double arithmetic, no fast-math): the cell index ⌊(g + u·dx) +
v·dy⌋, the conservative height, the max/min with NaN propagating, C2's twist and planarity
tests as elementwise comparisons (any failing one decides, as the reductions over them do), and the C3 mean summed over the
samples in their row-major order, which is how numpy reduces axis 0 of an (N², M) array when
M > 1 (for M = 1 it sums pairwise, so the filter keeps its numpy form there). So the verdicts
are bit for bit those of the numpy form (tests/test_filter.py).

Only the planner imports this module (`planning.expansion`): numba's import (~0.4 s) stays off
the simulator's and the trainer's path, which use the filter's other entry points.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit("b1(f8[:, :, :], i8, f8[:, :], i8, f8[:], b1, f8)", cache=True)
def c2_one(h, m, fx, r, fy, planar, eps):  # type: ignore[no-untyped-def]
    """`FootholdFilter._c2` of candidate m of heights `h` (N, N, M), its column fractions
    column r of `fx` (N − 2, L), the row fractions `fy` (N − 2): the twist of every cell of the
    patch within eps, and with `planar` every interior sample on the line between its column's
    (and its row's) end samples within eps. Any NaN sample fails it."""
    n = h.shape[0]
    for i in range(n - 1):
        for k in range(n - 1):
            t = abs(h[i + 1, k + 1, m] - h[i + 1, k, m] - h[i, k + 1, m] + h[i, k, m])
            if not t <= eps:  # NaN too (numpy's maximum propagates it)
                return False
    if planar:
        for i in range(n - 2):
            for k in range(n):
                if not abs(h[i + 1, k, m] - h[0, k, m] - (h[n - 1, k, m] - h[0, k, m]) * fx[i, r]) <= eps:
                    return False
        for i in range(n):
            for k in range(n - 2):
                if not abs(h[i, k + 1, m] - h[i, 0, m] - (h[i, n - 1, m] - h[i, 0, m]) * fy[k]) <= eps:
                    return False
    return True


@njit("Tuple((f8[:, :, :], b1[:], b1[:], b1[:]))(f8[:], f8[:], f8[:, :], f8[:, :], f8[:, :], i8[:], f8, f8, f8, f8, f8, f8, f8, i8, i8, f8[:], f8[:], b1, f8, f8, f8)", cache=True)
def patch_rows(x, y, dxs, dys, fx, rows, x0, y0, inv, ux, uy, vx, vy, nx, ny, flat, fy, planar, eps, z_max, stance_height):  # type: ignore[no-untyped-def]
    """(heights (N, N, M), C1 ∨ C2, C3, off the map) of candidates (x, y) whose patch offsets
    are column `rows[m]` of `dxs` / `dys` (N, L) and `fx` (`c2_one`), beside a stance foot whose
    frame axes in map cells are u = (ux, uy) and v = (vx, vy); `flat` is the map's conservative
    heights with a trailing NaN cell (`HeightMap._flat`), the map origin (x0, y0) and
    1 / resolution `inv`. C2 runs only where C1 fails, as in `evaluate_rows`."""
    n = dxs.shape[0]
    m_all = x.size
    h = np.empty((n, n, m_all))
    shape_ok = np.empty(m_all, np.bool_)  # C1 ∨ C2
    c3 = np.empty(m_all, np.bool_)
    off = np.empty(m_all, np.bool_)
    outside = ny * nx
    count = n * n
    for m in range(m_all):
        r = rows[m]
        gx, gy = (x[m] - x0) * inv, (y[m] - y0) * inv
        hmax, hmin, total, nan = -np.inf, np.inf, 0.0, False
        first = True
        for i in range(n):
            rx, ry = gx + ux * dxs[i, r], gy + uy * dxs[i, r]
            for k in range(n):
                ci = math.floor(rx + vx * dys[k, r])
                cj = math.floor(ry + vy * dys[k, r])
                v = flat[cj * nx + ci if 0 <= ci < nx and 0 <= cj < ny else outside]
                h[i, k, m] = v
                if math.isnan(v):
                    nan = True
                else:
                    hmax = max(hmax, v)
                    hmin = min(hmin, v)
                total = v if first else total + v
                first = False
        shape_ok[m] = ((not nan) and (hmax - hmin) <= eps) or c2_one(h, m, fx, r, fy, planar, eps)
        c3[m] = abs(total / count - stance_height) <= z_max
        off[m] = nan
    return h, shape_ok, c3, off


def _warm_up() -> None:
    """One call on empty arrays: a dispatcher's first call sets up its runtime state (about a
    millisecond) that would otherwise fall on a forked process's first plan."""
    e1, e2 = np.zeros(0), np.zeros((0, 0))
    patch_rows(e1, e1, e2, e2, e2, np.zeros(0, np.int64), 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0, 1, 1, np.zeros(1), e1, False, 0.0, 0.0, 0.0)
    c2_one(np.zeros((1, 1, 1)), 0, e2, 0, e1, False, 0.0)


_warm_up()
