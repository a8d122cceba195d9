"""A height-map grid with the paper's conservative lookup (§III-B.3 a).

Stages, each explicit:
1. `grid`: the terrain height sampled at every cell centre; cell (j, i) has its centre at
   origin + ((i + ½)·res, (j + ½)·res).
2. `edge`: a cell is near an edge where the surface around it is not planar: the largest absolute
   second difference of heights along x or y in its 3×3 neighbourhood exceeds `edge_threshold`
   (default 1 cm). A plane, whatever its incline, has zero second difference, so slopes are not
   edges; a stair riser, a box side or a stone rim is.
3. `conservative`: near an edge the minimum of the 3×3 neighbouring cells, elsewhere the cell's own
   height. A foothold target read from it never sits above its support.
Lookups take the cell that contains the point (nearest cell centre): a vectorised gather with no
interpolation, so the filter can evaluate millions of samples a second. Points off the map read NaN.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

#: Second-difference magnitude (m) above which a cell counts as near an edge.
DEFAULT_EDGE_THRESHOLD = 0.01


def _neighbourhood(grid: np.ndarray) -> np.ndarray:
    """The 3×3 neighbourhood of every cell, edge-padded: shape (9, ny, nx)."""
    p = np.pad(grid, 1, mode="edge")
    ny, nx = grid.shape
    return np.stack([p[dj : dj + ny, di : di + nx] for dj in range(3) for di in range(3)])


def _second_difference(grid: np.ndarray) -> np.ndarray:
    """max(|h[i-1] - 2h[i] + h[i+1]|) along x and y at every cell (edge-padded)."""
    p = np.pad(grid, 1, mode="edge")
    ddx = np.abs(p[1:-1, :-2] - 2 * p[1:-1, 1:-1] + p[1:-1, 2:])
    ddy = np.abs(p[:-2, 1:-1] - 2 * p[1:-1, 1:-1] + p[2:, 1:-1])
    return np.maximum(ddx, ddy)


@dataclass
class HeightMap:
    """Heights on a regular grid plus their conservative version."""

    grid: np.ndarray  # (ny, nx) heights at cell centres
    origin: tuple[float, float]  # lower-left corner of cell (0, 0)
    resolution: float
    edge_threshold: float = DEFAULT_EDGE_THRESHOLD
    conservative: np.ndarray = field(init=False)
    edge: np.ndarray = field(init=False)
    min_height: float = field(init=False)  #: the lowest mapped height (m)

    def __post_init__(self) -> None:
        self.grid = np.ascontiguousarray(self.grid, dtype=float)
        curvature = np.max(_neighbourhood(_second_difference(self.grid)), axis=0)
        self.edge = curvature > self.edge_threshold
        lowest = np.min(_neighbourhood(self.grid), axis=0)
        self.conservative = np.where(self.edge, lowest, self.grid)
        # Flat copy with a trailing NaN cell that off-map lookups index, so a gather needs no mask pass.
        self._flat = np.append(self.conservative.ravel(), np.nan)
        self._flat_exact = np.append(self.grid.ravel(), np.nan)
        self.min_height = float(np.nanmin(self.grid))

    @property
    def shape(self) -> tuple[int, int]:
        return self.grid.shape

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """(x0, y0, x1, y1) of the mapped rectangle."""
        ny, nx = self.grid.shape
        return (self.origin[0], self.origin[1], self.origin[0] + nx * self.resolution, self.origin[1] + ny * self.resolution)

    def cell_centres(self) -> tuple[np.ndarray, np.ndarray]:
        """World x and y of every cell centre, each (ny, nx)."""
        ny, nx = self.grid.shape
        xs = self.origin[0] + (np.arange(nx) + 0.5) * self.resolution
        ys = self.origin[1] + (np.arange(ny) + 0.5) * self.resolution
        return np.meshgrid(xs, ys)

    def flat_index(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Index into the flattened grid of the cell holding each point; off-map points get ny·nx."""
        ny, nx = self.grid.shape
        i = np.floor((np.asarray(x) - self.origin[0]) * (1.0 / self.resolution)).astype(np.int64)
        j = np.floor((np.asarray(y) - self.origin[1]) * (1.0 / self.resolution)).astype(np.int64)
        # A negative index reads as a huge unsigned one: two comparisons test both bounds.
        inside = (i.view(np.uint64) < nx) & (j.view(np.uint64) < ny)
        return np.where(inside, j * nx + i, ny * nx)

    def lookup(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Conservative height H(x, y); NaN off the map."""
        return self._flat[self.flat_index(x, y)]

    def lookup_exact(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """The sampled height of the cell holding (x, y), without the edge minimum; NaN off the map."""
        return self._flat_exact[self.flat_index(x, y)]

    @cached_property
    def exact_floor(self) -> np.ndarray:
        """`lookup_exact`'s flattened table (its trailing off-map cell included) with −inf where a
        height is unknown (NaN): the swing check's reads, where an unknown cell is no obstacle;
        built once per map."""
        return np.where(np.isnan(self._flat_exact), -np.inf, self._flat_exact)

    @cached_property
    def hidden_rise(self) -> np.ndarray:
        """Flattened (trailing off-map cell: 0) exact minus conservative height: how far the edge
        minimum lowers each cell, i.e. the rise the conservative lookup hides there (0 off edges)."""
        return np.nan_to_num(self._flat_exact - self._flat, nan=0.0)

    def inside(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        x0, y0, x1, y1 = self.extent
        x, y = np.asarray(x), np.asarray(y)
        return (x >= x0) & (x < x1) & (y >= y0) & (y < y1)

    def local_grid(self, x: float, y: float, yaw: float, n: int = 11, spacing: float = 0.1) -> np.ndarray:
        """An n×n patch of conservative heights around (x, y), axes turned by `yaw` (the critic's map)."""
        r = (np.arange(n) - (n - 1) / 2) * spacing
        u, v = np.meshgrid(r, r)
        c, s = np.cos(yaw), np.sin(yaw)
        return self.lookup(x + c * u - s * v, y + s * u + c * v)
