"""MuJoCo model of a robot config, built with ``MjSpec`` from the same URDF as Pinocchio/placo.

What the URDF import is given / changed:

* a free joint (``cfg.base.free_joint``) at the root link (``cfg.base.link``);
* absolute mesh paths; visual geoms kept (group 1, no contacts);
* collision: every robot collision geom gets ``cfg.mujoco.collision`` contype/conaffinity
  (defaults: robot geoms touch terrain and objects, never each other); each foot's URDF
  contact spheres are replaced by ``cfg.feet.sole.collision`` geoms (one thin box spanning
  the sole rectangle [-l_r, l_f] x [-w, w] with its bottom on the sole plane, or spheres at
  the contact points with bottoms on it);
* sites at the operational frames (``left_foot``, ``right_foot``, ``left_hand``,
  ``right_hand``, ``trunk``, ``imu``), placed through fixed joints that MuJoCo fused;
* a position actuator per config joint, named like the joint, ``force = kp (target - q) - kd qdot``
  clamped to the URDF effort; joint armature from the config;
* IMU sensors (``imu_quat``, ``imu_gyro``, ``imu_acc``, ``imu_linvel``) and ``trunk_quat``,
  ``trunk_gyro``;
* a keyframe ``stand`` (q0, soles on z = 0, ctrl = q0).

MuJoCo configuration: ``qpos = [p_base (3), quat_base wxyz (4), joints (model order)]``; use the
index maps below to read joints in ``cfg.joints`` order.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

import mujoco
import numpy as np
from numpy.typing import ArrayLike

from strider_plan.frames import mat_to_quat_wxyz, rot_z
from strider_plan.robots.config import SIDES, RobotConfig
from strider_plan.robots.urdf import UrdfInfo, frame_transform, urdf_tree_with_frames

__all__ = [
    "STAND_KEY",
    "IMU_SENSORS",
    "mujoco_urdf_text",
    "build_mjspec",
    "build_mjmodel",
    "mj_joint_qpos_adr",
    "mj_dof_adr",
    "mj_actuator_ids",
    "mj_base_qpos_adr",
    "mj_base_dof_adr",
    "mj_qpos",
    "mj_qpos_from_q0",
    "mj_joint_vector",
]

STAND_KEY = "stand"
IMU_SENSORS = ("imu_quat", "imu_gyro", "imu_acc", "imu_linvel")
_SOLE_GEOM = "{side}_sole{i}"
_FLOOR = "floor"


def mujoco_urdf_text(cfg: RobotConfig) -> str:
    """The config's URDF with absolute mesh paths, a floating joint at the root and MuJoCo
    compiler options (visual geoms kept, inertias balanced, static links fused)."""
    src = cfg.urdf.resolve()
    info = UrdfInfo.read(src)
    info.check_config(cfg)
    root = urdf_tree_with_frames(src).getroot()
    ext = ET.Element("mujoco")
    ET.SubElement(
        ext,
        "compiler",
        {"balanceinertia": "true", "discardvisual": "false", "strippath": "false", "fusestatic": "true"},
    )
    root.insert(0, ext)
    world = ET.Element("link", {"name": "world"})
    joint = ET.Element("joint", {"name": cfg.base.free_joint, "type": "floating"})
    ET.SubElement(joint, "parent", {"link": "world"})
    ET.SubElement(joint, "child", {"link": cfg.base.link})
    root.insert(1, world)
    root.insert(2, joint)
    return ET.tostring(root, encoding="unicode")


def _is_collision(g: mujoco.MjsGeom) -> bool:
    return g.contype != 0 or g.conaffinity != 0


def _add_sole_geoms(cfg: RobotConfig, spec: mujoco.MjSpec) -> None:
    sole = cfg.feet.sole
    col = cfg.mujoco.collision
    for side in SIDES:
        foot = cfg.feet.side(side)
        body = spec.body(foot.link)
        for g in [g for g in spec.geoms if g.parent.name == foot.link and _is_collision(g)]:
            spec.delete(g)
        o = np.asarray(foot.sole_offset, dtype=float)
        if sole.collision.shape == "box":
            t = sole.collision.thickness
            geoms = [
                dict(
                    type=mujoco.mjtGeom.mjGEOM_BOX,
                    pos=o + [(sole.l_f - sole.l_r) / 2.0, 0.0, t / 2.0],
                    size=[(sole.l_f + sole.l_r) / 2.0, sole.w, t / 2.0],
                )
            ]
        else:
            r = sole.collision.sphere_radius
            geoms = [dict(type=mujoco.mjtGeom.mjGEOM_SPHERE, pos=o + np.asarray(p) + [0.0, 0.0, r], size=[r, 0.0, 0.0]) for p in sole.contact_points]
        for i, kw in enumerate(geoms):
            body.add_geom(
                name=_SOLE_GEOM.format(side=side, i=i),
                contype=col.contype,
                conaffinity=col.conaffinity,
                friction=list(cfg.mujoco.friction),
                group=3,
                rgba=[0.8, 0.3, 0.2, 0.6],
                **kw,
            )


def _add_sites(cfg: RobotConfig, spec: mujoco.MjSpec, info: UrdfInfo) -> None:
    for name, fr in cfg.operational_frames().items():
        body_link, T_body_link = info.rigid_ancestor(fr.link, lambda ln: spec.body(ln) is not None)
        T = T_body_link @ frame_transform(fr)
        spec.body(body_link).add_site(name=name, pos=T[:3, 3], quat=mat_to_quat_wxyz(T[:3, :3]), size=[0.01, 0.01, 0.01], group=4)


def _add_actuators(cfg: RobotConfig, spec: mujoco.MjSpec, info: UrdfInfo) -> None:
    arm = cfg.armature_vector
    for j, kp, kd, a in zip(cfg.joints, cfg.kp, cfg.kd, arm):
        spec.joint(j).armature = float(a)
        effort = info.joints[j].effort
        act = spec.add_actuator(name=j, target=j, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        act.gaintype = mujoco.mjtGain.mjGAIN_FIXED
        act.biastype = mujoco.mjtBias.mjBIAS_AFFINE
        act.gainprm[0] = float(kp)
        act.biasprm[:3] = [0.0, -float(kp), -float(kd)]
        if effort is not None:
            act.forcerange = [-effort, effort]
            act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        act.ctrllimited = mujoco.mjtLimited.mjLIMITED_FALSE


def _add_sensors(spec: mujoco.MjSpec) -> None:
    site = mujoco.mjtObj.mjOBJ_SITE
    S = mujoco.mjtSensor
    for name, typ, obj in [
        ("imu_quat", S.mjSENS_FRAMEQUAT, "imu"),
        ("imu_gyro", S.mjSENS_GYRO, "imu"),
        ("imu_acc", S.mjSENS_ACCELEROMETER, "imu"),
        ("imu_linvel", S.mjSENS_VELOCIMETER, "imu"),
        ("trunk_quat", S.mjSENS_FRAMEQUAT, "trunk"),
        ("trunk_gyro", S.mjSENS_GYRO, "trunk"),
    ]:
        spec.add_sensor(name=name, type=typ, objtype=site, objname=obj)


def build_mjspec(cfg: RobotConfig, *, add_floor: bool = False) -> mujoco.MjSpec:
    """Editable MuJoCo spec of the robot (see module docstring); ``add_floor`` adds a z = 0 plane."""
    info = UrdfInfo.read(cfg.urdf.resolve())
    spec = mujoco.MjSpec.from_string(mujoco_urdf_text(cfg))
    spec.modelname = cfg.name
    spec.option.timestep = cfg.mujoco.timestep
    spec.option.integrator = getattr(mujoco.mjtIntegrator, f"mjINT_{cfg.mujoco.integrator.upper()}")
    col = cfg.mujoco.collision
    for g in spec.geoms:
        if _is_collision(g):
            g.contype, g.conaffinity = col.contype, col.conaffinity
            g.friction = list(cfg.mujoco.friction)
    _add_sole_geoms(cfg, spec)
    _add_sites(cfg, spec, info)
    _add_actuators(cfg, spec, info)
    _add_sensors(spec)
    if add_floor:
        spec.worldbody.add_geom(
            name=_FLOOR,
            type=mujoco.mjtGeom.mjGEOM_PLANE,
            size=[cfg.mujoco.floor_size, cfg.mujoco.floor_size, 0.05],
            friction=list(cfg.mujoco.friction),
            rgba=[0.5, 0.55, 0.6, 1.0],
        )
        spec.worldbody.add_light(pos=[0.0, 0.0, 3.0], dir=[0.0, 0.0, -1.0], type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL)
    # Keyframe: compile once to learn the qpos layout.
    model = spec.compile()
    qpos = mj_qpos_from_q0(cfg, model)
    spec.add_key(name=STAND_KEY, qpos=qpos, ctrl=cfg.q0_vector[np.argsort(mj_actuator_ids(cfg, model))])
    return spec


def build_mjmodel(cfg: RobotConfig, *, add_floor: bool = False) -> mujoco.MjModel:
    """Compiled :func:`build_mjspec`."""
    return build_mjspec(cfg, add_floor=add_floor).compile()


# --------------------------------------------------------------------------- index maps


def mj_joint_qpos_adr(cfg: RobotConfig, model: mujoco.MjModel) -> np.ndarray:
    """qpos address of each config joint, in ``cfg.joints`` order."""
    return np.array([model.jnt_qposadr[model.joint(j).id] for j in cfg.joints], dtype=int)


def mj_dof_adr(cfg: RobotConfig, model: mujoco.MjModel) -> np.ndarray:
    """qvel / qfrc address of each config joint, in ``cfg.joints`` order."""
    return np.array([model.jnt_dofadr[model.joint(j).id] for j in cfg.joints], dtype=int)


def mj_actuator_ids(cfg: RobotConfig, model: mujoco.MjModel) -> np.ndarray:
    """ctrl index of each config joint's actuator, in ``cfg.joints`` order."""
    return np.array([model.actuator(j).id for j in cfg.joints], dtype=int)


def mj_base_qpos_adr(cfg: RobotConfig, model: mujoco.MjModel) -> int:
    """qpos address of the free joint (position 3, then quaternion wxyz 4)."""
    return int(model.jnt_qposadr[model.joint(cfg.base.free_joint).id])


def mj_base_dof_adr(cfg: RobotConfig, model: mujoco.MjModel) -> int:
    """qvel address of the free joint (linear velocity world 3, angular velocity local 3)."""
    return int(model.jnt_dofadr[model.joint(cfg.base.free_joint).id])


def mj_qpos(
    cfg: RobotConfig,
    model: mujoco.MjModel,
    joints: ArrayLike,
    base_pos: ArrayLike = (0.0, 0.0, 0.0),
    base_rot: ArrayLike | None = None,
) -> np.ndarray:
    """MuJoCo qpos from a joint vector in ``cfg.joints`` order and a base pose (3x3 rotation)."""
    qpos = model.qpos0.copy()
    b = mj_base_qpos_adr(cfg, model)
    qpos[b : b + 3] = np.asarray(base_pos, dtype=float)
    qpos[b + 3 : b + 7] = [1.0, 0.0, 0.0, 0.0] if base_rot is None else mat_to_quat_wxyz(np.asarray(base_rot))
    qpos[mj_joint_qpos_adr(cfg, model)] = np.asarray(joints, dtype=float)
    return qpos


def mj_qpos_from_q0(cfg: RobotConfig, model: mujoco.MjModel, xy: ArrayLike = (0.0, 0.0), yaw: float = 0.0) -> np.ndarray:
    """Standing qpos: joints at ``q0``, level pelvis at ``cfg.pelvis_height``, soles on z = 0."""
    xy = np.asarray(xy, dtype=float)
    return mj_qpos(cfg, model, cfg.q0_vector, (xy[0], xy[1], cfg.pelvis_height), rot_z(yaw))


def mj_joint_vector(cfg: RobotConfig, model: mujoco.MjModel, qpos: ArrayLike) -> np.ndarray:
    """Joint angles of ``qpos`` in ``cfg.joints`` order."""
    return np.asarray(qpos)[mj_joint_qpos_adr(cfg, model)]
