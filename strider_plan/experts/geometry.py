"""Small planar and rotation helpers of the expert's hot path (scalar arithmetic, no broadcasting)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from strider_plan.frames import wrap_angle
from strider_plan.robots.config import RobotConfig

__all__ = ["OTHER", "LAT_SIGN", "FootState", "RobotGeometry", "to_world_xy", "to_frame_xy", "norm", "as_index", "clip", "yaw_rotation", "mid_yaw", "mat_quat", "rotation_error", "rotation_errors"]

OTHER = {"left": "right", "right": "left"}
#: +1 for the left foot, −1 for the right: the side of the stance foot a foothold lies on.
LAT_SIGN = {"left": 1.0, "right": -1.0}


@dataclass
class FootState:
    """A foot frame (sole) in the world: position and yaw."""

    pos: np.ndarray
    yaw: float


def to_world_xy(x: float, y: float, origin: np.ndarray, yaw: float) -> np.ndarray:
    """Scalar :func:`strider_plan.frames.frame_to_world_xy` (hot path: no array broadcasting)."""
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([origin[0] + c * x - s * y, origin[1] + s * x + c * y])


def to_frame_xy(p: np.ndarray, origin: np.ndarray, yaw: float) -> tuple[float, float]:
    """Scalar :func:`strider_plan.frames.world_to_frame_xy`: the planar point ``p[:2]`` in the frame
    at ``origin[:2]`` turned by ``yaw`` (hot path: no array broadcasting)."""
    c, s = math.cos(yaw), math.sin(yaw)
    dx, dy = p[0] - origin[0], p[1] - origin[1]
    return c * dx + s * dy, -s * dx + c * dy


def norm(v: np.ndarray) -> float:
    """``np.linalg.norm`` of a vector (hot path: its ``sqrt(v·v)`` without the wrapper; the same value)."""
    return math.sqrt(v.dot(v))


def as_index(idx: np.ndarray) -> slice | np.ndarray:
    """``idx`` as a slice when it is a contiguous ascending range (a view instead of a copy)."""
    idx = np.asarray(idx)
    if len(idx) and np.array_equal(idx, np.arange(idx[0], idx[0] + len(idx))):
        return slice(int(idx[0]), int(idx[0]) + len(idx))
    return idx


def clip(v: float, lo: float, hi: float) -> float:
    """``v`` clipped to ``[lo, hi]`` (a Python float)."""
    return lo if v < lo else hi if v > hi else v


def yaw_rotation(yaw: float) -> np.ndarray:
    """:func:`strider_plan.frames.rot_z` of one yaw (hot path: the same entries, no broadcasting)."""
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def mid_yaw(a: float, b: float) -> float:
    """The yaw halfway from ``a`` to ``b`` along the shorter way round (not wrapped itself)."""
    return a + 0.5 * float(wrap_angle(b - a))


def mat_quat(R: np.ndarray) -> np.ndarray:
    """MuJoCo's ``mju_mat2Quat`` of a rotation matrix (wxyz)."""
    out = np.empty(4)
    mujoco.mju_mat2Quat(out, np.asarray(R, dtype=float).reshape(9))  # row-major, a view when R is C-ordered
    return out


def rotation_from_vector(v: np.ndarray) -> np.ndarray:
    """Rotation matrix of the rotation vector ``v`` (exp map, Rodrigues)."""
    theta = float(np.linalg.norm(v))
    if theta < 1e-12:
        return np.eye(3)
    k = v / theta
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + np.sin(theta) * K + (1.0 - np.cos(theta)) * (K @ K)


def rotation_error(R_des: np.ndarray, R: np.ndarray) -> np.ndarray:
    """World-frame rotation vector taking ``R`` to ``R_des`` (log map of ``R_des Rᵀ``), through
    MuJoCo's ``mju_mat2Quat`` / ``mju_subQuat`` (wxyz order)."""
    res = np.empty(3)
    mujoco.mju_subQuat(res, mat_quat(R_des), mat_quat(R))
    return R @ res


def rotation_errors(q_des: np.ndarray, R: np.ndarray) -> np.ndarray:
    """:func:`rotation_error` of ``k`` frames at once (``R`` (k, 3, 3) C-ordered) toward the
    quaternions ``q_des`` (k, 4) (:func:`mat_quat` of the targets): one batched product, each
    frame's the same as :func:`rotation_error`'s."""
    res, q = np.empty((len(R), 3, 1)), np.empty(4)
    for k in range(len(R)):
        mujoco.mju_mat2Quat(q, R[k].reshape(9))
        mujoco.mju_subQuat(res[k, :, 0], q_des[k], q)
    return (R @ res)[:, :, 0]


@dataclass
class RobotGeometry:
    """What the stages read of the robot model, looked up once: joint index groups (``cfg.joints``
    order), the legs' hips, soles and reach, the nominal posture."""

    base_link: str
    idx_legs: np.ndarray
    idx_waist: np.ndarray
    idx_arms: np.ndarray
    leg_idx: dict[str, np.ndarray]  #: each leg's joints
    hip_joint: dict[str, int]  #: MuJoCo joint id of each leg's first joint (the hip's anchor)
    foot_body: dict[str, int]
    foot_up: dict[str, np.ndarray]  #: foot frame (sole) to ankle (foot-link origin), world z up
    leg_reach: float  #: largest hip-ankle distance allowed (m)
    q_nominal: np.ndarray
    pelvis_com_offset: float  #: CoM below the pelvis at q0 (m): turns the pelvis-height command into ω
    sole_geoms: dict[str, list[int]]
    geom_side: np.ndarray  #: index in SIDES of each sole geom, −1 elsewhere

    @classmethod
    def from_model(cls, cfg: RobotConfig, model: mujoco.MjModel, reach_ratio: float) -> RobotGeometry:
        from strider_plan.robots.config import SIDES
        from strider_plan.robots.mujoco_model import mj_qpos, mj_qpos_from_q0

        j = cfg.joints

        def leg_joints(side: str) -> list[str]:
            chain, b = set(), model.body(cfg.feet.side(side).link).id
            while b > 0:
                chain.add(b)
                b = int(model.body_parentid[b])
            out = [n for n in cfg.groups.legs if int(model.jnt_bodyid[model.joint(n).id]) in chain]
            if not out:
                raise ValueError(f"no leg joint of {cfg.name} moves the {side} foot link")
            return out

        sole_geoms = {s: [g for g in range(model.ngeom) if model.geom(g).name.startswith(f"{s}_sole")] for s in SIDES}
        geom_side = np.full(model.ngeom, -1)
        for k, s in enumerate(SIDES):
            geom_side[sole_geoms[s]] = k
        hip_joint = {s: model.joint(leg_joints(s)[0]).id for s in SIDES}
        foot_body = {s: model.body(cfg.feet.side(s).link).id for s in SIDES}
        d = mujoco.MjData(model)
        d.qpos[:] = mj_qpos_from_q0(cfg, model)
        mujoco.mj_forward(model, d)
        pelvis_com_offset = float(d.xpos[1][2] - d.subtree_com[1][2])
        d = mujoco.MjData(model)  # a straight leg: all leg joints at zero
        d.qpos[:] = mj_qpos(cfg, model, np.zeros(cfg.nj), (0.0, 0.0, 1.0))
        mujoco.mj_kinematics(model, d)
        straight = float(np.linalg.norm(d.xanchor[hip_joint["left"]] - d.xpos[foot_body["left"]]))
        return cls(
            base_link=cfg.base.link,
            idx_legs=np.array([j.index(n) for n in cfg.groups.legs]),
            idx_waist=np.array([j.index(n) for n in cfg.groups.waist]),
            idx_arms=np.array([j.index(n) for n in cfg.groups.arms]),
            leg_idx={s: np.array([j.index(n) for n in leg_joints(s)]) for s in SIDES},
            hip_joint=hip_joint,
            foot_body=foot_body,
            foot_up={s: -np.asarray(cfg.feet.side(s).sole_offset, float) for s in SIDES},
            leg_reach=reach_ratio * straight,
            q_nominal=cfg.q0_vector.copy(),
            pelvis_com_offset=pelvis_com_offset,
            sole_geoms=sole_geoms,
            geom_side=geom_side,
        )
