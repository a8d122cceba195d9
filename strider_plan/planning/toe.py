"""How far the ground rises just ahead of a foot along the way it travels: the dead-end test
of the step search's toe cost (`SearchParams.w_toe`).

A foot parked with its toe against a riser cannot lift off for its next step: eq. 11's parabola
is low near lift-off, so the sole would meet the riser's nosing unless the apex exceeded the
step model's limit. The search cannot see that until it expands the foot's next step, and on
stairs it then expanded dozens of nodes whose every candidate failed the swing check. This
module prices it in advance, for every lattice candidate of an expansion at once.

`ToeRise` precomputes, per travel direction bin θ_k (K bins over 2π), the map
M_k(p) = max over the shifts d ∈ `ahead` of the exact height at p + d·(cos θ_k, sin θ_k) (whole-
cell shifts). A foot's rise is max over its sole's 3×3 points of M_k − its height z, less a
tolerance, floored at 0.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from ..terrain.heightmap import HeightMap
from .kernels import toe_rise
from .swing import _sole_points


class ToeRise:
    """Directional max-ahead maps of one height map (see the module docstring)."""

    def __init__(self, hm: HeightMap, sole: object, ahead: tuple[float, ...], bins: int = 8) -> None:
        self.hm, self.sole, self.bins = hm, sole, bins
        ny, nx = hm.shape
        grid = np.where(np.isnan(hm.grid), -np.inf, hm.grid)
        maps = np.full((bins, ny, nx), -np.inf)
        for k in range(bins):
            u = np.array([np.cos(2 * np.pi * k / bins), np.sin(2 * np.pi * k / bins)])
            for d in ahead:
                di, dj = (int(v) for v in np.round(d * u / hm.resolution))
                # maps[k][j, i] = max(.., grid[j + dj, i + di]) where inside
                src = grid[max(dj, 0) : ny + min(dj, 0), max(di, 0) : nx + min(di, 0)]
                dst = maps[k, max(-dj, 0) : ny + min(-dj, 0), max(-di, 0) : nx + min(-di, 0)]
                np.maximum(dst, src, out=dst)
        # The highest of every bin's map within reach of a sole point of a foot in each cell (a
        # square of ± n cells: a sole point lies within r of the foot frame, so its cell within
        # r / res + 1 cells of the foot's), a trailing +inf (a foot off the map).
        n = int(np.ceil(float(np.max(np.hypot(*_sole_points(sole).T))) / hm.resolution)) + 1
        near = ndimage.maximum_filter(maps.max(axis=0), size=2 * n + 1, mode="constant", cval=-np.inf)
        self._near_max = np.append(near.ravel(), np.inf)
        # Each bin's map flattened with a trailing −inf cell (off the map: `HeightMap.flat_index`'s ny·nx).
        self._flat = np.concatenate([maps.reshape(bins, ny * nx), np.full((bins, 1), -np.inf)], axis=1).ravel()
        self._stride = ny * nx + 1
        self._pts = np.array(_sole_points(sole))  # (a writable copy: the kernel's signature)
        self._map_args = (float(hm.origin[0]), float(hm.origin[1]), 1.0 / hm.resolution, nx, ny)

    def none_rises(self, cells: np.ndarray, z: np.ndarray, tolerance: float) -> bool:
        """Whether `rise` is 0 for every foot in map cells `cells` (`HeightMap.flat_index`) at
        heights z, whatever its yaw and direction: no bin's map within reach of its sole rises
        more than `tolerance` above z (the same arithmetic on an upper bound of every value
        `rise` reads, so a True is exact; NaN z, whose rise is 0, passes)."""
        return not bool((self._near_max[cells] - z - tolerance > 0.0).any())

    def rise(self, x: np.ndarray, y: np.ndarray, yaw: np.ndarray, z: np.ndarray, direction: np.ndarray, tolerance: float) -> np.ndarray:
        """Rise ahead (m, ≥ 0, `tolerance` taken off) of feet at (x, y, yaw) and height z that
        travel toward `direction` (rad); 0 where z is unknown (`kernels.toe_rise`)."""
        x, y, yaw, z, direction = (np.asarray(a, dtype=float).ravel() for a in (x, y, yaw, z, direction))
        if direction.size != x.size:  # one direction for every foot
            direction = np.full(x.size, direction[0])
        return toe_rise(x, y, yaw, z, direction, self._pts, self.bins, self._flat, self._stride, *self._map_args, float(tolerance))
