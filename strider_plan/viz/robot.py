"""The robot in meshcat: Pinocchio's meshcat visualiser on the config's model and URDF meshes."""

from __future__ import annotations

import meshcat
import numpy as np
import pinocchio as pin
from pinocchio.visualize import MeshcatVisualizer

from ..robots import RobotConfig, build_pinocchio, pin_q0
from ..robots.config import resolve_package_share


def visual_model(cfg: RobotConfig, model: pin.Model) -> pin.GeometryModel:
    """Visual geometry of the config's URDF (``package://`` meshes from the installed package)."""
    package_dirs = [str(resolve_package_share(cfg.urdf.package).parent)]
    return pin.buildGeomFromUrdf(model, str(cfg.urdf.resolve()), pin.GeometryType.VISUAL, package_dirs=package_dirs)


class RobotView:
    """One robot drawn under a meshcat path (``strider/robot``, ``strider/ghost``, ...)."""

    def __init__(self, cfg: RobotConfig, vis: meshcat.Visualizer, root: str, rgba: tuple[float, float, float, float] | None = None,
                 model: pin.Model | None = None, geom: pin.GeometryModel | None = None) -> None:
        self.cfg = cfg
        self.model = model if model is not None else build_pinocchio(cfg)
        geom = geom if geom is not None else visual_model(cfg, self.model)
        self.viz = MeshcatVisualizer(self.model, None, geom)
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

    def hide(self) -> None:
        self.vis[self.root].set_property("visible", False)
