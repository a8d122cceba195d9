"""A straightforward per-candidate implementation of the filter, written from the equations.

It is the baseline `strider-plan bench filter` measures the vectorised filter against, and the
independent reference the tests compare it with. Slow on purpose: plain Python per candidate.
"""

from __future__ import annotations

import math

from ..terrain.heightmap import HeightMap
from .filter import FilterParams


def _lookup(hm: HeightMap, x: float, y: float) -> float:
    i = math.floor((x - hm.origin[0]) / hm.resolution)
    j = math.floor((y - hm.origin[1]) / hm.resolution)
    ny, nx = hm.shape
    if not (0 <= i < nx and 0 <= j < ny):
        return math.nan
    return float(hm.conservative[j, i])


def evaluate_one(hm: HeightMap, p: FilterParams, x: float, y: float, yaw_rel: float, stance_yaw: float, stance_height: float) -> dict:
    """Verdict for one candidate: {"accepted", "c1", "c2", "c3", "z"}."""
    s, k = p.sole, p.kappa
    ay = abs(yaw_rel)
    a = k * (s.l_r * math.cos(ay) + s.w * math.sin(ay))
    b = k * (s.l_f * math.cos(ay) + s.w * math.sin(ay))
    c = k * (max(s.l_f, s.l_r) * math.sin(ay) + s.w * math.cos(ay))
    n, half = p.patch, p.patch // 2
    dxs = [-a * (half - i) / half for i in range(half)] + [b * i / half for i in range(half + 1)]
    dys = [-c + 2 * c * kk / (n - 1) for kk in range(n)]
    cs, sn = math.cos(stance_yaw), math.sin(stance_yaw)
    h = [[_lookup(hm, x + cs * dx - sn * dy, y + sn * dx + cs * dy) for dy in dys] for dx in dxs]
    flat = [v for row in h for v in row]
    if any(math.isnan(v) for v in flat):
        return {"accepted": False, "c1": False, "c2": False, "c3": False, "z": math.nan}
    c1 = max(flat) - min(flat) <= p.eps
    c2 = all(abs(h[i + 1][kk + 1] - h[i + 1][kk] - h[i][kk + 1] + h[i][kk]) <= p.eps for i in range(n - 1) for kk in range(n - 1))
    if p.c2 == "planar":
        for kk in range(n):  # along x: ends at −a and b
            for i in range(1, n - 1):
                line = h[0][kk] + (h[n - 1][kk] - h[0][kk]) * (dxs[i] + a) / (a + b)
                c2 = c2 and abs(h[i][kk] - line) <= p.eps
        for i in range(n):  # along y: ends at −c and c
            for kk in range(1, n - 1):
                line = h[i][0] + (h[i][n - 1] - h[i][0]) * (dys[kk] + c) / (2 * c)
                c2 = c2 and abs(h[i][kk] - line) <= p.eps
    c3 = abs(sum(flat) / len(flat) - stance_height) <= p.z_max
    return {"accepted": (c1 or c2) and c3, "c1": c1, "c2": c2, "c3": c3, "z": h[half][half]}
