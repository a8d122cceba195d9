"""What `strider-plan view` draws in meshcat: terrain mesh, objects, robot, footholds, swings, plans.

Everything lives under the meshcat path ``strider/``; the page raycasts clicks against
``strider/terrain`` only. Colours are data (`SceneStyle`), so the page's legend and the tests read
the same values.
"""

from __future__ import annotations

import contextlib
import io
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Protocol

import meshcat
import meshcat.geometry as mg
import meshcat.transformations as mtf
import numpy as np

from ..frames import rot_z
from ..robots import RobotConfig
from ..scenario import ObjectSpec
from ..terrain.heightmap import HeightMap

ROOT = "strider"


class FootPose(Protocol):
    """A foothold as the drawers read it (``strider_plan.planning.plan.FootPose`` is one): world x, y, z (m), yaw (rad)."""

    x: float
    y: float
    z: float
    yaw: float


@dataclass(frozen=True)
class SceneStyle:
    """Colours (0xRRGGBB) and sizes of the drawn items."""

    accepted: int = 0x2ECC40
    rejected: int = 0xE0301E
    plan: int = 0x1F77FF
    goal: int = 0xFFB000
    swing: int = 0xFFFFFF
    executed: int = 0xB000FF
    object_color: int = 0xC8A165
    #: Thickness (m) of a foothold marker (a slab of the sole's size lying on the terrain).
    marker_thickness: float = 0.012
    #: Height (m) the marker floats above its foothold so it is not hidden by the terrain mesh.
    marker_lift: float = 0.004
    #: Most vertices of the terrain mesh; a finer height map is subsampled to stay below it.
    max_terrain_vertices: int = 60_000
    ghost_rgba: tuple[float, float, float, float] = (0.3, 0.75, 1.0, 0.35)
    #: Vertex-clustering cell (m) of the robot's and the ghost's meshes; None sends the URDF meshes
    #: unchanged (`strider_plan.draw.robot`: ~290 k triangles, slow without a GPU).
    robot_mesh_cell: float | None = 0.004
    ghost_mesh_cell: float | None = 0.008


def quiet_visualizer(zmq_url: str) -> meshcat.Visualizer:
    """A meshcat client of an already running server (without meshcat's banner on stdout)."""
    with contextlib.redirect_stdout(io.StringIO()):
        return meshcat.Visualizer(zmq_url=zmq_url)


def terrain_mesh(hm: HeightMap, max_vertices: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Vertices (N, 3) at the cell centres' exact heights, faces (M, 3), vertex colours (N, 3).

    Colours shade by height (low: dark blue-grey, high: light sand) so steps read at a glance.
    """
    ny, nx = hm.shape
    stride = max(1, int(np.ceil(np.sqrt(nx * ny / max_vertices))))
    gx, gy = hm.cell_centres()
    gx, gy, gz = gx[::stride, ::stride], gy[::stride, ::stride], hm.grid[::stride, ::stride]
    h, w = gz.shape
    verts = np.c_[gx.ravel(), gy.ravel(), gz.ravel()].astype(np.float32)
    idx = np.arange(h * w).reshape(h, w)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel(), idx[1:, 1:].ravel(), idx[1:, :-1].ravel()
    faces = np.r_[np.c_[a, b, c], np.c_[a, c, d]].astype(np.uint32)
    lo, hi = float(gz.min()), float(gz.max())
    t = ((gz.ravel() - lo) / max(hi - lo, 1e-6))[:, None]
    low, high = np.array([0.32, 0.36, 0.42]), np.array([0.86, 0.80, 0.66])
    colors = (low + t * (high - low)).astype(np.float32)
    return verts, faces, colors


def pose_matrix(x: float, y: float, z: float, yaw: float) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = rot_z(yaw)
    T[:3, 3] = (x, y, z)
    return T


class SceneDrawer:
    """Draws into one meshcat client. Not thread-safe: use it from one thread."""

    def __init__(self, vis: meshcat.Visualizer, cfg: RobotConfig, style: SceneStyle = SceneStyle()) -> None:
        self.vis = vis
        self.cfg = cfg
        self.style = style
        s = cfg.feet.sole
        self._sole = (s.l_r, s.l_f, s.w)

    def node(self, *parts: object) -> meshcat.Visualizer:
        return self.vis["/".join([ROOT, *(str(p) for p in parts)])]

    # ---------------------------------------------------------------- static scene

    def draw_terrain(self, hm: HeightMap) -> None:
        v, f, c = terrain_mesh(hm, self.style.max_terrain_vertices)
        mat = mg.MeshLambertMaterial(vertexColors=True, side=2)
        self.node("terrain").set_object(mg.TriangularMeshGeometry(v, f, color=c), mat)

    def draw_objects(self, objects: Iterable[ObjectSpec]) -> None:
        for o in objects:
            n = self.node("objects", o.name)
            n.set_object(mg.Box(o.size), mg.MeshLambertMaterial(color=self.style.object_color, opacity=0.9, transparent=True))
            n.set_transform(pose_matrix(*o.pose))

    # ---------------------------------------------------------------- footholds

    def _foot_slab(self, path: meshcat.Visualizer, pose: FootPose, color: int, opacity: float = 0.95) -> None:
        l_r, l_f, w = self._sole
        t = self.style.marker_thickness
        path.set_object(mg.Box((l_r + l_f, 2 * w, t)), mg.MeshLambertMaterial(color=color, opacity=opacity, transparent=opacity < 1))
        T = pose_matrix(pose.x, pose.y, pose.z + self.style.marker_lift + t / 2, pose.yaw)
        T[:3, 3] += rot_z(pose.yaw) @ np.array([(l_f - l_r) / 2, 0.0, 0.0])
        path.set_transform(T)

    def _curve(self, path: meshcat.Visualizer, points: np.ndarray, color: int) -> None:
        if len(points) < 2:
            path.delete()
            return
        path.set_object(mg.Line(mg.PointsGeometry(np.asarray(points, dtype=np.float32).T), mg.LineBasicMaterial(color=color, linewidth=2)))

    def draw_step(self, index: int, pose: FootPose, swing: np.ndarray | None) -> None:
        """An accepted step of the clicked sequence: green sole and its swing curve."""
        self._foot_slab(self.node("sequence", index, "foot"), pose, self.style.accepted)
        if swing is not None:
            self._curve(self.node("sequence", index, "swing"), swing, self.style.swing)

    def delete_step(self, index: int) -> None:
        self.node("sequence", index).delete()

    def clear_sequence(self) -> None:
        self.node("sequence").delete()

    def draw_candidate(self, pose: FootPose | None, accepted: bool, swing: np.ndarray | None) -> None:
        """The last click: a red sole (rejected) with its swing curve; nothing once accepted."""
        n = self.node("candidate")
        n.delete()
        if pose is None or accepted:
            return
        self._foot_slab(n["foot"], pose, self.style.rejected)
        if swing is not None:
            self._curve(n["swing"], swing, self.style.rejected)

    def draw_stance(self, left: FootPose, right: FootPose) -> None:
        """The start stance as faint soles."""
        for side, p in (("left", left), ("right", right)):
            self._foot_slab(self.node("start", side), p, 0xDDDDDD, opacity=0.6)

    # ---------------------------------------------------------------- plans and playback

    def draw_plan(self, goal: FootPose, steps: list[tuple[FootPose, np.ndarray | None]]) -> None:
        """A planned sequence (blue soles and swings) to a goal (amber marker)."""
        self.node("plan").delete()
        n = self.node("plan")
        n["goal"].set_object(mg.Cylinder(0.02, 0.06), mg.MeshLambertMaterial(color=self.style.goal))
        T = pose_matrix(goal.x, goal.y, goal.z + 0.01, goal.yaw) @ mtf.rotation_matrix(np.pi / 2, [1, 0, 0])
        n["goal"].set_transform(T)
        for i, (pose, swing) in enumerate(steps):
            self._foot_slab(n["steps"][str(i)]["foot"], pose, self.style.plan, opacity=0.8)
            if swing is not None:
                self._curve(n["steps"][str(i)]["swing"], swing, self.style.plan)

    def clear_plan(self) -> None:
        self.node("plan").delete()

    def clear_executed(self) -> None:
        self.node("executed").delete()

    def draw_executed(self, footholds: list[FootPose], pelvis: np.ndarray | None = None) -> None:
        """Measured touchdown footholds of an executed run (purple soles) and its pelvis path."""
        self.node("executed").delete()
        for i, p in enumerate(footholds):
            self._foot_slab(self.node("executed", "feet", i), p, self.style.executed, opacity=0.8)
        if pelvis is not None and len(pelvis) > 1:
            self._curve(self.node("executed", "pelvis"), pelvis, self.style.executed)
