"""Analytic terrain features, evaluated vectorised at arbitrary (x, y).

Each feature answers, for arrays of points, which points lie in its footprint and what height it
writes there (`Footprint.values`), or, for `rough`, what it adds (`Footprint.add`). Features are
applied in scenario order on top of the ground (z = 0). The same functions feed the height map and
the MuJoCo scene, so both describe one surface.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..scenario import (
    BoxFeature,
    GapFeature,
    HeightfieldFeature,
    RoughFeature,
    SlopeFeature,
    StairsFeature,
    StonesFeature,
)

AnyFeature = StairsFeature | BoxFeature | GapFeature | SlopeFeature | StonesFeature | RoughFeature | HeightfieldFeature


@dataclass(frozen=True)
class Footprint:
    """Where a feature acts and what it does there."""

    mask: np.ndarray  # bool, True inside the footprint
    values: np.ndarray  # height written (mode "set") or added (mode "add") inside the mask
    add: bool = False


def to_local(x: np.ndarray, y: np.ndarray, anchor: tuple[float, float], yaw: float) -> tuple[np.ndarray, np.ndarray]:
    """World points into a feature frame at `anchor` turned by `yaw` (u along yaw, v across)."""
    dx, dy = x - anchor[0], y - anchor[1]
    c, s = np.cos(yaw), np.sin(yaw)
    return c * dx + s * dy, -s * dx + c * dy


def _stairs(f: StairsFeature, x: np.ndarray, y: np.ndarray) -> Footprint:
    u, v = to_local(x, y, f.start, f.yaw)
    k = np.floor(u / f.tread) + 1.0  # step index 1..steps over [(k-1)·tread, k·tread)
    mask = (u >= 0) & (k <= f.steps) & (np.abs(v) <= f.width / 2)
    return Footprint(mask, k * f.riser)


def _box(f: BoxFeature, x: np.ndarray, y: np.ndarray) -> Footprint:
    u, v = to_local(x, y, f.center, f.yaw)
    mask = (np.abs(u) <= f.size[0] / 2) & (np.abs(v) <= f.size[1] / 2)
    return Footprint(mask, np.full(np.shape(x), f.height))


def _gap(f: GapFeature, x: np.ndarray, y: np.ndarray) -> Footprint:
    u, v = to_local(x, y, f.center, f.yaw)
    mask = (np.abs(u) <= f.length / 2) & (np.abs(v) <= f.width / 2)
    return Footprint(mask, np.full(np.shape(x), f.floor))


def _slope(f: SlopeFeature, x: np.ndarray, y: np.ndarray) -> Footprint:
    u, v = to_local(x, y, f.start, f.yaw)
    mask = (u >= 0) & (u <= f.length) & (np.abs(v) <= f.width / 2)
    return Footprint(mask, u * np.tan(np.radians(f.angle_deg)))


def _stones(f: StonesFeature, x: np.ndarray, y: np.ndarray) -> Footprint:
    c = np.asarray(f.centers, dtype=float)  # (n, 3)
    d2 = (x[..., None] - c[:, 0]) ** 2 + (y[..., None] - c[:, 1]) ** 2
    inside = d2 <= f.radius**2
    # Overlapping stones: the later one in the list wins, as features do.
    last = np.where(inside, np.arange(len(c)), -1).max(axis=-1)
    mask = last >= 0
    return Footprint(mask, np.where(mask, c[np.maximum(last, 0), 2], 0.0))


def rough_lattice(f: RoughFeature) -> np.ndarray:
    """The seeded lattice of bump heights in [0, amplitude], (ny, nx) over [min, max]."""
    nx = int(np.ceil((f.max[0] - f.min[0]) / f.cell)) + 1
    ny = int(np.ceil((f.max[1] - f.min[1]) / f.cell)) + 1
    return np.random.default_rng(f.seed).uniform(0.0, f.amplitude, size=(ny, nx))


def _bilinear(grid: np.ndarray, origin: tuple[float, float], res: float, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Bilinear interpolation of a grid whose node (j, i) sits at origin + (i, j)·res."""
    gx = np.clip((x - origin[0]) / res, 0, grid.shape[1] - 1)
    gy = np.clip((y - origin[1]) / res, 0, grid.shape[0] - 1)
    i0 = np.minimum(np.floor(gx).astype(int), grid.shape[1] - 2) if grid.shape[1] > 1 else np.zeros_like(gx, int)
    j0 = np.minimum(np.floor(gy).astype(int), grid.shape[0] - 2) if grid.shape[0] > 1 else np.zeros_like(gy, int)
    i1 = np.minimum(i0 + 1, grid.shape[1] - 1)
    j1 = np.minimum(j0 + 1, grid.shape[0] - 1)
    tx, ty = gx - i0, gy - j0
    return grid[j0, i0] * (1 - tx) * (1 - ty) + grid[j0, i1] * tx * (1 - ty) + grid[j1, i0] * (1 - tx) * ty + grid[j1, i1] * tx * ty


def _rough(f: RoughFeature, x: np.ndarray, y: np.ndarray) -> Footprint:
    mask = (x >= f.min[0]) & (x <= f.max[0]) & (y >= f.min[1]) & (y <= f.max[1])
    return Footprint(mask, _bilinear(rough_lattice(f), f.min, f.cell, x, y), add=True)


def load_heightfield(path: Path) -> np.ndarray:
    """Read a heightfield `.npy`: a finite 2-D float array (rows along y, columns along x)."""
    try:
        grid = np.load(path, allow_pickle=False)
    except (OSError, ValueError) as e:
        raise ValueError(f"{path}: cannot read as .npy ({e})") from None
    if grid.ndim != 2 or min(grid.shape) < 2 or not np.issubdtype(grid.dtype, np.number):
        raise ValueError(f"{path}: expected a 2-D numeric array of at least 2×2, got shape {grid.shape}")
    if not np.all(np.isfinite(grid)):
        raise ValueError(f"{path}: heights must be finite")
    return grid.astype(float)


def heightfield_extent(f: HeightfieldFeature, grid: np.ndarray) -> tuple[float, float, float, float]:
    """(x0, y0, x1, y1) covered by a heightfield grid whose nodes start at `origin`."""
    x0, y0 = f.origin
    return x0, y0, x0 + (grid.shape[1] - 1) * f.resolution, y0 + (grid.shape[0] - 1) * f.resolution


def _heightfield(f: HeightfieldFeature, grid: np.ndarray, x: np.ndarray, y: np.ndarray) -> Footprint:
    x0, y0, x1, y1 = heightfield_extent(f, grid)
    mask = (x >= x0) & (x <= x1) & (y >= y0) & (y <= y1)
    return Footprint(mask, _bilinear(grid, f.origin, f.resolution, x, y))


def footprint(f: AnyFeature, x: np.ndarray, y: np.ndarray, heightfields: dict[int, np.ndarray]) -> Footprint:
    """Dispatch on the feature type; `heightfields` maps id(feature) to its loaded grid."""
    if isinstance(f, StairsFeature):
        return _stairs(f, x, y)
    if isinstance(f, BoxFeature):
        return _box(f, x, y)
    if isinstance(f, GapFeature):
        return _gap(f, x, y)
    if isinstance(f, SlopeFeature):
        return _slope(f, x, y)
    if isinstance(f, StonesFeature):
        return _stones(f, x, y)
    if isinstance(f, RoughFeature):
        return _rough(f, x, y)
    if isinstance(f, HeightfieldFeature):
        return _heightfield(f, heightfields[id(f)], x, y)
    raise TypeError(f"unknown terrain feature {type(f).__name__}")
