"""placo robot of a robot config.

placo's humanoid tooling looks frames up by name (``left_foot``, ``right_foot``, ``trunk``), so
it loads a derived copy of the URDF with those frames added as fixed links (plus
``left_hand``, ``right_hand``, ``imu``) and absolute mesh paths, written to the user cache.
"""

from __future__ import annotations

from pathlib import Path

import placo

from strider_plan.robots.config import RobotConfig
from strider_plan.robots.urdf import UrdfInfo, cached_urdf_path, urdf_text_with_frames

__all__ = ["placo_urdf_path", "build_placo"]


def placo_urdf_path(cfg: RobotConfig) -> Path:
    """Path of the cached URDF copy with the operational frames added as fixed links."""
    src = cfg.urdf.resolve()
    UrdfInfo.read(src).check_config(cfg)
    text = urdf_text_with_frames(src, cfg.operational_frames())
    return cached_urdf_path(text, f"{cfg.name}_placo")


def build_placo(cfg: RobotConfig, *, humanoid: bool = True, load_meshes: bool = False) -> placo.RobotWrapper:
    """placo robot (``placo.HumanoidRobot`` if ``humanoid``, else ``placo.RobotWrapper``).

    Its state ``q`` follows Pinocchio's layout (free flyer, xyzw quaternion) and joint names are
    the URDF's. ``load_meshes=False`` skips collision geometry (``placo.Flags.ignore_collisions``).
    """
    flags = 0 if load_meshes else int(placo.Flags.ignore_collisions)
    cls = placo.HumanoidRobot if humanoid else placo.RobotWrapper
    return cls(str(placo_urdf_path(cfg)), flags)
