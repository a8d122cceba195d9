"""The robot in meshcat: Pinocchio's meshcat visualiser on the config's model and URDF meshes.

The G1's visual meshes hold ~290 k triangles. A browser without a GPU (software WebGL) renders
two robots of that size at a frame or two per second, so binary STL meshes are simplified by
vertex clustering (`cluster_mesh`) before they are sent; `mesh_cell=None` sends the files as they are.
"""

from __future__ import annotations

import functools
from pathlib import Path

import meshcat
import meshcat.animation
import meshcat.geometry as mg
import numpy as np
import pinocchio as pin
from pinocchio.visualize import MeshcatVisualizer

from ..robots import RobotConfig, build_pinocchio, pin_q0
from ..robots.config import resolve_package_share


def visual_model(cfg: RobotConfig, model: pin.Model) -> pin.GeometryModel:
    """Visual geometry of the config's URDF (``package://`` meshes from the installed package)."""
    package_dirs = [str(resolve_package_share(cfg.urdf.package).parent)]
    return pin.buildGeomFromUrdf(model, str(cfg.urdf.resolve()), pin.GeometryType.VISUAL, package_dirs=package_dirs)


def read_binary_stl(path: str | Path) -> np.ndarray | None:
    """Triangles (N, 3, 3) of a binary STL file; None for an ASCII one."""
    data = Path(path).read_bytes()
    if len(data) < 84:
        return None
    n = int(np.frombuffer(data, np.uint32, 1, 80)[0])
    if len(data) != 84 + 50 * n:
        return None  # ASCII STL (or a damaged file): leave it to meshcat's own loader
    rec = np.frombuffer(data, np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")]), n, 84)
    return rec["v"].astype(float)


def cluster_mesh(tris: np.ndarray, cell: float) -> tuple[np.ndarray, np.ndarray]:
    """Vertex clustering: vertices snapped to a `cell` grid merge into their mean; collapsed and
    duplicate faces are dropped. Returns vertices (V, 3) and faces (F, 3)."""
    v = tris.reshape(-1, 3)
    k = np.floor(v / cell).astype(np.int64)
    k -= k.min(axis=0)
    span = k.max(axis=0) + 1
    _, inv = np.unique(k[:, 0] + span[0] * (k[:, 1] + span[1] * k[:, 2]), return_inverse=True)  # one int key per cell
    inv = inv.ravel()
    cnt = np.bincount(inv)
    verts = np.stack([np.bincount(inv, v[:, k]) for k in range(3)], axis=1) / cnt[:, None]
    f = inv.reshape(-1, 3)
    f = f[(f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]) & (f[:, 0] != f[:, 2])]
    _, first = np.unique(np.sort(f, axis=1), axis=0, return_index=True)
    return verts, f[np.sort(first)]


class _ClusteredVisualizer(MeshcatVisualizer):
    """Pinocchio's meshcat visualiser sending simplified STL meshes."""

    mesh_cell: float = 0.005

    def loadMeshFromFile(self, geometry_object: pin.GeometryObject):  # pinocchio's MeshcatVisualizer method name
        path = geometry_object.meshPath
        if path.lower().endswith(".stl"):
            mesh = _clustered_stl(path, self.mesh_cell)
            if mesh is not None:
                return mg.TriangularMeshGeometry(*mesh)
        return super().loadMeshFromFile(geometry_object)


@functools.lru_cache(maxsize=256)
def _clustered_stl(path: str, cell: float) -> tuple[np.ndarray, np.ndarray] | None:
    tris = read_binary_stl(path)
    if tris is None or not len(tris):
        return None
    v, f = cluster_mesh(tris, cell)
    return v.astype(np.float32), f.astype(np.uint32)


class RobotView:
    """One robot drawn under a meshcat path (``strider/robot``, ``strider/ghost``, ...)."""

    def __init__(
        self,
        cfg: RobotConfig,
        vis: meshcat.Visualizer,
        root: str,
        rgba: tuple[float, float, float, float] | None = None,
        model: pin.Model | None = None,
        geom: pin.GeometryModel | None = None,
        mesh_cell: float | None = 0.005,
    ) -> None:
        self.cfg = cfg
        self.model = model if model is not None else build_pinocchio(cfg)
        geom = geom if geom is not None else visual_model(cfg, self.model)
        if mesh_cell is None:
            self.viz = MeshcatVisualizer(self.model, None, geom)
        else:
            self.viz = _ClusteredVisualizer(self.model, None, geom)
            self.viz.mesh_cell = mesh_cell
        self.viz.initViewer(viewer=vis)
        self.viz.loadViewerModel(rootNodeName=root, visual_color=None if rgba is None else list(rgba))
        self.root = root
        self.vis = vis

    def show(self, q: np.ndarray) -> None:
        """Display a Pinocchio configuration."""
        self.vis[self.root].set_property("visible", True)
        self.viz.display(np.asarray(q, dtype=float))

    def stand(self, x: float, y: float, yaw: float, z: float = 0.0) -> np.ndarray:
        """Display q0 standing with the pelvis over (x, y) on ground at height z; returns q."""
        q = pin_q0(self.cfg, self.model, (x, y), yaw)
        q[2] += z
        self.show(q)
        return q

    def animation(self, qs: list[np.ndarray], times: list[float], fps: float = 25.0) -> meshcat.animation.Animation:
        """A meshcat animation of the visual meshes through Pinocchio configurations at `times` (s)."""
        viz = self.viz
        vmodel, vdata = viz.visual_model, viz.visual_data
        anim = meshcat.animation.Animation(default_framerate=fps)
        times = np.asarray(times, dtype=float) - float(times[0])
        frames = np.round(times * fps).astype(int)
        last = -1
        for q, frame in zip(qs, frames):
            if frame == last:
                continue
            last = frame
            pin.forwardKinematics(self.model, viz.data, q)
            pin.updateGeometryPlacements(self.model, viz.data, vmodel, vdata)
            with anim.at_frame(self.vis, int(frame)) as f:
                for k, obj in enumerate(vmodel.geometryObjects):
                    node = f[viz.getViewerNodeName(obj, pin.GeometryType.VISUAL)]
                    node.set_transform(vdata.oMg[k].homogeneous)
                    node.set_property("scale", "vector3", [float(v) for v in obj.meshScale])
        return anim

    def hide(self) -> None:
        self.vis[self.root].set_property("visible", False)
