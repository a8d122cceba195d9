"""Pinocchio model of a robot config, and maps between config joint order and Pinocchio q/v.

Pinocchio configuration: ``q = [p_base (3), quat_base xyzw (4), joints (model order)]``,
``v = [v_base (3, local), w_base (3, local), joint velocities]``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from strider_plan.frames import mat_to_quat_xyzw, rot_z
from strider_plan.robots.config import SIDES, RobotConfig
from strider_plan.robots.urdf import UrdfInfo, frame_transform

__all__ = [
    "ROOT_JOINT",
    "build_pinocchio",
    "pin_joint_q_idx",
    "pin_joint_v_idx",
    "pin_q_from_joint_dict",
    "pin_q",
    "pin_q0",
    "pin_joint_vector",
    "standing_pelvis_height",
    "static_stance_torques",
]

ROOT_JOINT = "root_joint"


def build_pinocchio(cfg: RobotConfig) -> pin.Model:
    """Free-flyer Pinocchio model of ``cfg``'s URDF with the operational frames added.

    Added frames (``pin.FrameType.OP_FRAME``): ``left_foot``, ``right_foot`` (sole frames),
    ``left_hand``, ``right_hand``, ``trunk``, ``imu``. Armature is set from the config.
    """
    path = cfg.urdf.resolve()
    UrdfInfo.read(path).check_config(cfg)
    model = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer(), ROOT_JOINT)
    for name, fr in cfg.operational_frames().items():
        parent_frame_id = model.getFrameId(fr.link)
        parent = model.frames[parent_frame_id]
        T = frame_transform(fr)
        placement = parent.placement * pin.SE3(T[:3, :3], T[:3, 3])
        model.addFrame(pin.Frame(name, parent.parentJoint, parent_frame_id, placement, pin.FrameType.OP_FRAME))
    model.armature[pin_joint_v_idx(cfg, model)] = cfg.armature_vector
    return model


#: ``pin_joint_q_idx`` per model: id(model) -> (model, cfg, index); the pair is kept so an id is never reused.
_Q_IDX: dict[int, tuple[pin.Model, RobotConfig, np.ndarray]] = {}


def pin_joint_q_idx(cfg: RobotConfig, model: pin.Model) -> np.ndarray:
    """Index into Pinocchio ``q`` of each config joint, in ``cfg.joints`` order (read-only, cached
    per model and config: ``pin_q`` runs every tick)."""
    hit = _Q_IDX.get(id(model))
    if hit is not None and hit[0] is model and hit[1] is cfg:
        return hit[2]
    idx = np.array([model.joints[model.getJointId(j)].idx_q for j in cfg.joints], dtype=int)
    idx.flags.writeable = False
    _Q_IDX[id(model)] = (model, cfg, idx)
    return idx


def pin_joint_v_idx(cfg: RobotConfig, model: pin.Model) -> np.ndarray:
    """Index into Pinocchio ``v`` (and ``tau``) of each config joint, in ``cfg.joints`` order."""
    return np.array([model.joints[model.getJointId(j)].idx_v for j in cfg.joints], dtype=int)


def pin_q(
    cfg: RobotConfig,
    model: pin.Model,
    joints: ArrayLike,
    base_pos: ArrayLike = (0.0, 0.0, 0.0),
    base_rot: ArrayLike | None = None,
) -> np.ndarray:
    """Pinocchio ``q`` from a joint vector in ``cfg.joints`` order and a base pose.

    ``base_rot`` is a 3x3 rotation matrix (world <- pelvis); identity if omitted.
    """
    q = pin.neutral(model)
    q[:3] = np.asarray(base_pos, dtype=float)
    if base_rot is not None:
        q[3:7] = mat_to_quat_xyzw(np.asarray(base_rot, dtype=float))
    q[pin_joint_q_idx(cfg, model)] = np.asarray(joints, dtype=float)
    return q


def pin_q_from_joint_dict(
    cfg: RobotConfig,
    model: pin.Model,
    joints: Mapping[str, float],
    base_pos: ArrayLike = (0.0, 0.0, 0.0),
    base_rot: ArrayLike | None = None,
) -> np.ndarray:
    """Pinocchio ``q`` from ``{joint name: angle}``; joints not named take their ``q0`` value."""
    unknown = [j for j in joints if j not in cfg.q0]
    if unknown:
        raise KeyError(f"unknown joints {unknown}")
    vec = np.array([joints.get(j, cfg.q0[j]) for j in cfg.joints])
    return pin_q(cfg, model, vec, base_pos, base_rot)


def pin_joint_vector(cfg: RobotConfig, model: pin.Model, q: ArrayLike, names: Sequence[str] | None = None) -> np.ndarray:
    """Joint angles of Pinocchio ``q`` in ``cfg.joints`` order (or ``names`` order)."""
    q = np.asarray(q)
    if names is None:
        return q[pin_joint_q_idx(cfg, model)]
    return q[[model.joints[model.getJointId(j)].idx_q for j in names]]


def pin_q0(cfg: RobotConfig, model: pin.Model, xy: ArrayLike = (0.0, 0.0), yaw: float = 0.0) -> np.ndarray:
    """Standing ``q``: joints at ``q0``, level pelvis at ``cfg.pelvis_height``, soles on z = 0."""
    R = rot_z(yaw)
    xy = np.asarray(xy, dtype=float)
    return pin_q(cfg, model, cfg.q0_vector, (xy[0], xy[1], cfg.pelvis_height), R)


def standing_pelvis_height(cfg: RobotConfig, model: pin.Model | None = None) -> float:
    """FK: pelvis height above the mean foot-frame height at ``q0`` with a level pelvis."""
    model = build_pinocchio(cfg) if model is None else model
    data = model.createData()
    q = pin_q(cfg, model, cfg.q0_vector)
    pin.framesForwardKinematics(model, data, q)
    zs = [data.oMf[model.getFrameId(f"{s}_foot")].translation[2] for s in SIDES]
    return float(-np.mean(zs))


def static_stance_torques(cfg: RobotConfig, model: pin.Model, q: ArrayLike, contact_frames: Sequence[str] = ("left_foot", "right_foot")) -> np.ndarray:
    """Joint torques (``cfg.joints`` order) holding ``q`` statically with the given frames in contact.

    Solves ``g(q) = S^T tau + sum_i J_i^T w_i`` with minimum-norm 6-D contact wrenches ``w_i`` at
    ``contact_frames`` (no friction-cone or CoP check). A PD feed-forward for standing:
    ``q_target = q + tau / kp``. (MuJoCo's ``qfrc_bias`` at the joints is the swing-leg, base-fixed
    gravity torque and does not carry the body weight.)
    """
    q = np.asarray(q, dtype=float)
    data = model.createData()
    g = pin.computeGeneralizedGravity(model, data, q)
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    J = np.vstack([pin.getFrameJacobian(model, data, model.getFrameId(f), pin.LOCAL_WORLD_ALIGNED) for f in contact_frames])
    base = model.joints[1].nv if model.joints[1].shortname() == "JointModelFreeFlyer" else 0
    w = np.linalg.lstsq(J[:, :base].T, g[:base], rcond=None)[0]
    return (g - J.T @ w)[pin_joint_v_idx(cfg, model)]
