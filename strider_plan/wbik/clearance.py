"""Leg clearance of a whole-body pose against the height map: the thighs and shins, not only the soles.

The foothold filter judges where a sole stands; it cannot see a knee that bends forward into a
table the robot stands in front of (stairs_box: the squatting knee hit the table's side and
pushed G1 over backwards). This module checks the legs' collision meshes at an IK configuration:

* the points are the vertices of the MuJoCo collision meshes of the leg links named in
  :attr:`LegClearanceParams.links` (the same meshes the simulator collides), subsampled, placed
  by the IK's link frames (MuJoCo body frames are the URDF link frames, as Pinocchio/placo's);
* the terrain near a point is the highest exact map height within ``margin`` horizontally;
* terrain counts as an obstacle only where it rises more than ``ground_tolerance`` above the
  higher sole (the ground the feet stand on is the filter's business);
* the clearance of a point over an obstacle is its height above it; the pose is clear when the
  smallest clearance is at least ``margin``.

:func:`leg_clearance` returns the smallest clearance (``+inf`` with no obstacle near any leg
point) and the link where it occurs.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ..robots import SIDES, RobotConfig
from ..terrain.heightmap import HeightMap

__all__ = ["LegClearanceParams", "LegClearance", "leg_points", "leg_clearance"]


@dataclass(frozen=True)
class LegClearanceParams:
    #: Leg links (without the side prefix) whose collision meshes are checked: thigh and shin. The
    #: ankle links and the sole are left to the foothold filter (they sit a few cm over the ground).
    links: tuple[str, ...] = ("hip_roll_link", "hip_yaw_link", "knee_link")
    #: Clearance required between any leg point and an obstacle, horizontally and vertically (m):
    #: covers the IK-to-execution tracking error of the knee (a few cm while stepping).
    margin: float = 0.04
    #: Terrain at most this much above the higher sole is ground, not an obstacle (m).
    ground_tolerance: float = 0.03
    #: Mesh vertices kept per link (evenly subsampled): enough to cover a link's surface at ~2 cm.
    points_per_link: int = 160


@dataclass(frozen=True)
class LegClearance:
    #: Smallest height of a leg point above the obstacle next to it (m); +inf with none near.
    clearance: float
    #: Link of that point ("left_knee_link"), "" with no obstacle near.
    link: str
    ok: bool


@lru_cache(maxsize=4)
def _link_points(robot_name: str, links: tuple[str, ...], per_link: int) -> dict[str, np.ndarray]:
    """Collision-mesh vertices of each leg link in its body frame, (P, 3) per ``side_link``."""
    import mujoco

    from ..robots import build_mjmodel, load_robot_config

    m = build_mjmodel(load_robot_config(robot_name))
    out: dict[str, list[np.ndarray]] = {}
    names = {f"{s}_{link}" for s in SIDES for link in links}
    for g in range(m.ngeom):
        body = m.body(m.geom_bodyid[g]).name
        if body not in names or m.geom_type[g] != mujoco.mjtGeom.mjGEOM_MESH or not (m.geom_contype[g] or m.geom_conaffinity[g]):
            continue
        k = m.geom_dataid[g]
        v = m.mesh_vert[m.mesh_vertadr[k] : m.mesh_vertadr[k] + m.mesh_vertnum[k]].astype(float)
        R = np.zeros(9)
        mujoco.mju_quat2Mat(R, m.geom_quat[g])
        out.setdefault(body, []).append(v @ R.reshape(3, 3).T + m.geom_pos[g])
    missing = names - set(out)
    if missing:
        raise ValueError(f"leg clearance: robot {robot_name!r} has no collision mesh on link(s) {sorted(missing)}")
    res = {}
    for body, parts in out.items():
        pts = np.concatenate(parts)
        idx = np.linspace(0, len(pts) - 1, min(per_link, len(pts))).astype(int)
        res[body] = pts[idx]
    return res


def leg_points(cfg: RobotConfig, frame: Callable[[str], np.ndarray], params: LegClearanceParams = LegClearanceParams(), sides: tuple[str, ...] = SIDES) -> tuple[np.ndarray, np.ndarray]:
    """World points (N, 3) of the leg links of ``sides`` at the configuration ``frame`` (name → 4x4)
    reads, and the link name of each point (N,)."""
    local = _link_points(cfg.name, params.links, params.points_per_link)
    pts, names = [], []
    for body, P in local.items():
        if not body.startswith(tuple(f"{s}_" for s in sides)):
            continue
        T = frame(body)
        pts.append(P @ T[:3, :3].T + T[:3, 3])
        names += [body] * len(P)
    return np.concatenate(pts), np.array(names)


def _disk(resolution: float, radius: float) -> np.ndarray:
    n = int(np.ceil(radius / resolution))
    u, v = np.meshgrid(np.arange(-n, n + 1) * resolution, np.arange(-n, n + 1) * resolution)
    keep = u * u + v * v <= radius * radius + 1e-12
    return np.stack([u[keep], v[keep]], axis=1)


def leg_clearance(
    cfg: RobotConfig, frame: Callable[[str], np.ndarray], hm: HeightMap, sole_z: float, params: LegClearanceParams = LegClearanceParams(), sides: tuple[str, ...] = SIDES
) -> LegClearance:
    """Clearance of the legs of ``sides`` at the configuration ``frame`` reads (see the module
    docstring); ``sole_z`` is the higher sole's height (terrain up to ``ground_tolerance`` above it
    is ground)."""
    P, names = leg_points(cfg, frame, params, sides)
    D = _disk(hm.resolution, params.margin)
    h = hm.lookup_exact(P[:, 0:1] + D[None, :, 0], P[:, 1:2] + D[None, :, 1])
    h = np.where(np.isnan(h), -np.inf, h).max(axis=1)
    obstacle = h > sole_z + params.ground_tolerance
    if not obstacle.any():
        return LegClearance(float("inf"), "", True)
    c = np.where(obstacle, P[:, 2] - h, np.inf)
    i = int(np.argmin(c))
    return LegClearance(float(c[i]), str(names[i]), bool(c[i] >= params.margin))
