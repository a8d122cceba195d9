"""The terrain of a scenario: ordered analytic features over a flat ground at z = 0."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..scenario import HeightfieldFeature, Scenario, ScenarioError, TerrainSpec
from .features import AnyFeature, footprint, load_heightfield
from .heightmap import DEFAULT_EDGE_THRESHOLD, HeightMap


class Terrain:
    """Evaluates the terrain surface exactly at any point; samples it into a `HeightMap`."""

    def __init__(self, spec: TerrainSpec, base_dir: Path = Path(".")) -> None:
        self.spec = spec
        self.features: tuple[AnyFeature, ...] = tuple(spec.features)
        self.heightfields: dict[int, np.ndarray] = {}
        for k, f in enumerate(self.features):
            if isinstance(f, HeightfieldFeature):
                path = Path(f.file) if Path(f.file).is_absolute() else base_dir / f.file
                try:
                    self.heightfields[id(f)] = load_heightfield(path)
                except ValueError as e:
                    raise ScenarioError(f"terrain.features.{k}.file: {e}") from None

    @classmethod
    def from_scenario(cls, scen: Scenario) -> Terrain:
        return cls(scen.terrain, scen.base_dir)

    def height(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Exact surface height at world points (any matching shapes)."""
        x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        z = np.zeros(x.shape)
        for f in self.features:
            fp = footprint(f, x, y, self.heightfields)
            z = np.where(fp.mask, z + fp.values if fp.add else fp.values, z)
        return z

    def heightmap(self, resolution: float | None = None, edge_threshold: float = DEFAULT_EDGE_THRESHOLD) -> HeightMap:
        """Sample the surface at the cell centres of the scenario's map (or at `resolution`)."""
        res = resolution or self.spec.resolution
        nx = round(self.spec.size[0] / res)
        ny = round(self.spec.size[1] / res)
        xs = self.spec.origin[0] + (np.arange(nx) + 0.5) * res
        ys = self.spec.origin[1] + (np.arange(ny) + 0.5) * res
        gx, gy = np.meshgrid(xs, ys)
        return HeightMap(self.height(gx, gy), self.spec.origin, res, edge_threshold)

    @property
    def lowest(self) -> float:
        """A height below every surface of the scene (the bottom of the MuJoCo solids)."""
        hm = self.heightmap()
        return min(0.0, hm.min_height) - 0.1
