"""The Euclidean distance transform with feature indices that the guided search's lanes
(`search.LaneField`) are tabulated by, in closed form where the seeds lie on one grid row.

`scipy.ndimage.distance_transform_edt(~seed, return_indices=True)` gives every cell its nearest
seed cell (the feature transform) and the distance to it, √(Δj² + Δi²) in cells from the
integer index differences. A straight lane along the grid's x axis (the straight body path of a
course walked along x, 60 % of the bench's lanes) rasterizes to one run of seed cells in one
row j0; every cell's nearest seed is then the single cell (j0, clip(i, first, last)), with no
tie, so the transform is that cell and the same float arithmetic on the same integers: the
same arrays as scipy's, for a few array operations on the grid instead of the transform's
passes (about 0.8 ms a lane).
"""

from __future__ import annotations

import numpy as np


def feature_transform(seed: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(distance in cells, nearest seed row nj, nearest seed column ni) of every cell of the
    boolean grid `seed` (ny, nx; at least one seed), as `distance_transform_edt(~seed,
    return_indices=True)` returns them."""
    rows = np.flatnonzero(seed.any(axis=1))
    if rows.size == 1:
        cols = np.flatnonzero(seed[rows[0]])
        if cols[-1] - cols[0] + 1 == cols.size:  # one contiguous run: the closed form
            ny, nx = seed.shape
            i, j = np.arange(nx), np.arange(ny)
            ni = np.clip(i, cols[0], cols[-1])
            di, dj = (ni - i).astype(np.float64), (rows[0] - j).astype(np.float64)
            dist = np.sqrt(dj[:, None] * dj[:, None] + di[None, :] * di[None, :])  # scipy's order: Δj² + Δi²
            return dist, np.full(seed.shape, rows[0]), np.broadcast_to(ni, seed.shape)
    from scipy import ndimage

    dist, (nj, ni) = ndimage.distance_transform_edt(~seed, return_indices=True)
    return dist, nj, ni
