"""Planar convex polygons (support polygons): the hull of points and how far a point lies outside it."""

from __future__ import annotations

import numpy as np

__all__ = ["convex_hull", "outside_distance"]


def convex_hull(points: np.ndarray) -> np.ndarray:
    """Convex hull (k, 2), counter-clockwise, of planar points (n, 2): Andrew's monotone chain."""
    pts = sorted(map(tuple, np.round(np.asarray(points, dtype=float)[:, :2], 12)))
    if len(pts) <= 2:
        return np.array(pts)

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list = []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    upper: list = []
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1])


def outside_distance(hull: np.ndarray, p: np.ndarray) -> float:
    """How far the point ``p`` (2,) lies outside the counter-clockwise convex polygon ``hull`` (k ≥ 3, 2):
    the largest signed distance to its edge lines (the Euclidean distance where the nearest boundary
    point lies on an edge, less where it is a vertex); 0 inside."""
    e = np.roll(hull, -1, axis=0) - hull
    n = np.stack([e[:, 1], -e[:, 0]], axis=1) / np.maximum(np.hypot(e[:, 0], e[:, 1]), 1e-12)[:, None]  # outward normals
    d = np.einsum("ij,ij->i", n, np.asarray(p, dtype=float)[None, :2] - hull)
    return max(float(d.max()), 0.0)
