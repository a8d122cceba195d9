"""The MuJoCo scene of a scenario: robot (``build_mjspec``) + terrain (``add_terrain``) + objects.

Objects are boxes with the scenario's mass and friction. A free object gets a free joint; a
``fixed`` one is a body without joints, i.e. welded to the world. Every free object also gets
one weld equality per hand (``carry/<object>/<side>``), inactive at start: :meth:`MujocoEnv.attach`
sets its relative pose to the current one and activates it (``MjData.eq_active``), which is how
an object is carried.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from strider_plan.robots import SIDES, RobotConfig, build_mjspec
from strider_plan.robots.mujoco_model import STAND_KEY
from strider_plan.scenario import Scenario
from strider_plan.terrain.heightmap import HeightMap
from strider_plan.terrain.mujoco_scene import add_terrain, sole_terrain_style
from strider_plan.terrain.terrain import Terrain

__all__ = ["SceneInfo", "build_scene", "carry_weld_name", "OBJECT_RGBA"]

OBJECT_RGBA = (0.85, 0.6, 0.25, 1.0)
#: Geom group of terrain and objects. Robot collision meshes are group 0 and its visual meshes
#: group 1, so a renderer can hide group 0 and draw the robot once (the video does).
SCENE_GROUP = 2


def carry_weld_name(obj: str, side: str) -> str:
    return f"carry/{obj}/{side}"


@dataclass
class SceneInfo:
    """What :func:`build_scene` added, by name."""

    objects: list[str]
    free_objects: list[str]
    hand_bodies: dict[str, str]  # side -> MuJoCo body carrying the hand site


def _hand_bodies(spec: mujoco.MjSpec) -> dict[str, str]:
    out = {}
    for side in SIDES:
        site = spec.site(f"{side}_hand")
        out[side] = site.parent.name
    return out


def build_scene(cfg: RobotConfig, scen: Scenario, terrain: Terrain, hm: HeightMap, timestep: float | None, grasp_solref: tuple[float, float]) -> tuple[mujoco.MjSpec, SceneInfo]:
    """Editable spec of the whole scene; ``grasp_solref`` is the carry welds' MuJoCo solref."""
    spec = build_mjspec(cfg)
    spec.delete(spec.key(STAND_KEY))  # its qpos no longer fits once objects have free joints
    if timestep is not None:
        spec.option.timestep = float(timestep)
    add_terrain(spec, terrain, hm, sole_terrain_style(cfg.feet.sole))
    for g in spec.geoms:
        if g.name.startswith("terrain/"):
            g.group = SCENE_GROUP
    spec.worldbody.add_light(pos=[0.0, 0.0, 4.0], dir=[0.0, 0.0, -1.0], type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL, diffuse=[0.7, 0.7, 0.7])
    spec.visual.headlight.ambient = [0.35, 0.35, 0.35]
    spec.visual.global_.offwidth = 1280
    spec.visual.global_.offheight = 960
    hands = _hand_bodies(spec)
    free = []
    for o in scen.objects:
        x, y, z, yaw = o.pose
        body = spec.worldbody.add_body(name=f"object/{o.name}", pos=[x, y, z], quat=[np.cos(yaw / 2), 0, 0, np.sin(yaw / 2)])
        if not o.fixed:
            body.add_freejoint(name=f"object/{o.name}")
            free.append(o.name)
        body.add_geom(
            name=f"object/{o.name}",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[s / 2 for s in o.size],
            mass=float(o.mass),
            friction=[float(o.friction), 0.005, 0.0001],
            rgba=list(OBJECT_RGBA),
            group=SCENE_GROUP,
        )
        if not o.fixed:
            for side in SIDES:
                spec.add_equality(
                    name=carry_weld_name(o.name, side),
                    type=mujoco.mjtEq.mjEQ_WELD,
                    objtype=mujoco.mjtObj.mjOBJ_BODY,
                    name1=hands[side],
                    name2=f"object/{o.name}",
                    active=False,
                    solref=list(grasp_solref),
                )
    return spec, SceneInfo([o.name for o in scen.objects], free, hands)
