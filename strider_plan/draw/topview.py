"""Top-view pictures of a height map (matplotlib, no display needed)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from ..terrain.heightmap import HeightMap


def figure_for(hm: HeightMap, width_in: float = 10.0) -> tuple[Figure, Axes]:
    """A figure whose aspect matches the map."""
    x0, y0, x1, y1 = hm.extent
    fig, ax = plt.subplots(figsize=(width_in, max(2.5, width_in * (y1 - y0) / (x1 - x0)) + 0.8))
    return fig, ax


def draw_heightmap(ax: Axes, hm: HeightMap, cmap: str = "terrain", with_colorbar: bool = True) -> None:
    """The height grid as an image in world coordinates (x right, y up)."""
    x0, y0, x1, y1 = hm.extent
    lo, hi = hm.min_height, float(np.nanmax(hm.grid))
    im = ax.imshow(hm.grid, origin="lower", extent=(x0, x1, y0, y1), cmap=cmap, vmin=lo, vmax=max(hi, lo + 1e-3), interpolation="nearest")
    if with_colorbar:
        ax.figure.colorbar(im, ax=ax, label="height (m)", fraction=0.03, pad=0.01)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_aspect("equal")


def draw_mask(ax: Axes, hm: HeightMap, mask: np.ndarray, rgba: tuple[float, float, float, float]) -> None:
    """Paint the cells where `mask` holds in one translucent colour."""
    x0, y0, x1, y1 = hm.extent
    img = np.zeros(mask.shape + (4,))
    img[mask] = rgba
    ax.imshow(img, origin="lower", extent=(x0, x1, y0, y1), interpolation="nearest")


def foot_outline(x: float, y: float, yaw: float, l_r: float, l_f: float, w: float) -> np.ndarray:
    """The sole rectangle's corners (5×2, closed) for a foot frame at (x, y, yaw)."""
    local = np.array([[-l_r, -w], [l_f, -w], [l_f, w], [-l_r, w], [-l_r, -w]])
    c, s = np.cos(yaw), np.sin(yaw)
    return np.c_[x + c * local[:, 0] - s * local[:, 1], y + s * local[:, 0] + c * local[:, 1]]


def save(fig: Figure, path: str | Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
