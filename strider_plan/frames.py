"""Rotation, quaternion and planar-frame conventions: the one place they are defined.

World frame: z up, metres, radians; yaw is the rotation about world z.

Quaternions come in two orders:

* **wxyz** (scalar first): MuJoCo (``qpos``, ``xquat``, ``framequat`` sensors). The default here.
* **xyzw** (scalar last): Pinocchio (``q[3:7]`` of a free flyer, ``pin.Quaternion.coeffs()``).

Convert at the boundary with :func:`wxyz_to_xyzw` / :func:`xyzw_to_wxyz`; never index a
quaternion's components by hand elsewhere.

Euler angles are roll-pitch-yaw about fixed axes x, y, z (URDF ``rpy``), i.e.
``R = Rz(yaw) @ Ry(pitch) @ Rx(roll)``.

Every function accepts stacked inputs: quaternions as ``(..., 4)``, rotation matrices as
``(..., 3, 3)``, angles as ``(...)`` and planar points as ``(..., 2)``.
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

QuatOrder = Literal["wxyz", "xyzw"]
FloatArray = NDArray[np.float64]

__all__ = [
    "QuatOrder",
    "wxyz_to_xyzw",
    "xyzw_to_wxyz",
    "quat_normalize",
    "quat_multiply",
    "quat_conjugate",
    "quat_to_mat",
    "mat_to_quat_wxyz",
    "mat_to_quat_xyzw",
    "rot_x",
    "rot_y",
    "rot_z",
    "mat_from_rpy",
    "rpy_from_mat",
    "yaw_of_mat",
    "yaw_of_quat",
    "heading_frame",
    "projected_gravity",
    "geodesic_angle",
    "wrap_angle",
    "world_to_frame_xy",
    "frame_to_world_xy",
    "relative_yaw",
]


def _arr(x: ArrayLike) -> FloatArray:
    return np.asarray(x, dtype=np.float64)


def _to_wxyz(q: ArrayLike, order: QuatOrder) -> FloatArray:
    if order == "wxyz":
        return _arr(q)
    if order == "xyzw":
        return xyzw_to_wxyz(q)
    raise ValueError(f"quaternion order must be 'wxyz' or 'xyzw', got {order!r}")


# --------------------------------------------------------------------------- quaternions


def wxyz_to_xyzw(q: ArrayLike) -> FloatArray:
    """MuJoCo order (w, x, y, z) -> Pinocchio order (x, y, z, w)."""
    return np.roll(_arr(q), -1, axis=-1)


def xyzw_to_wxyz(q: ArrayLike) -> FloatArray:
    """Pinocchio order (x, y, z, w) -> MuJoCo order (w, x, y, z)."""
    return np.roll(_arr(q), 1, axis=-1)


def quat_normalize(q: ArrayLike) -> FloatArray:
    """Unit quaternion(s), any order (normalisation does not depend on it)."""
    q = _arr(q)
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def quat_multiply(q1: ArrayLike, q2: ArrayLike) -> FloatArray:
    """Hamilton product ``q1 * q2`` of wxyz quaternions (rotation q2 first, then q1)."""
    a, b = np.broadcast_arrays(_arr(q1), _arr(q2))
    w1, x1, y1, z1 = np.moveaxis(a, -1, 0)
    w2, x2, y2, z2 = np.moveaxis(b, -1, 0)
    return np.stack(
        [
            w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
            w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
        ],
        axis=-1,
    )


def quat_conjugate(q: ArrayLike) -> FloatArray:
    """Conjugate (= inverse for unit quaternions) of wxyz quaternion(s)."""
    q = _arr(q).copy()
    q[..., 1:] *= -1.0
    return q


def quat_to_mat(q: ArrayLike, order: QuatOrder = "wxyz") -> FloatArray:
    """Rotation matrix ``(..., 3, 3)`` of quaternion(s) ``(..., 4)``; normalises first."""
    w, x, y, z = np.moveaxis(quat_normalize(_to_wxyz(q, order)), -1, 0)
    r = np.empty(w.shape + (3, 3))
    r[..., 0, 0] = 1 - 2 * (y * y + z * z)
    r[..., 0, 1] = 2 * (x * y - z * w)
    r[..., 0, 2] = 2 * (x * z + y * w)
    r[..., 1, 0] = 2 * (x * y + z * w)
    r[..., 1, 1] = 1 - 2 * (x * x + z * z)
    r[..., 1, 2] = 2 * (y * z - x * w)
    r[..., 2, 0] = 2 * (x * z - y * w)
    r[..., 2, 1] = 2 * (y * z + x * w)
    r[..., 2, 2] = 1 - 2 * (x * x + y * y)
    return r


def _mat_to_quat_wxyz_one(R: FloatArray) -> FloatArray:
    """:func:`mat_to_quat_wxyz` of one matrix in scalar arithmetic: the same operations in the same
    order (bit-identical) and about 20× faster."""
    (m00, m01, m02), (m10, m11, m12), (m20, m21, m22) = R.tolist()
    cand = (
        (1 + m00 + m11 + m22, m21 - m12, m02 - m20, m10 - m01),
        (m21 - m12, 1 + m00 - m11 - m22, m01 + m10, m02 + m20),
        (m02 - m20, m01 + m10, 1 - m00 + m11 - m22, m12 + m21),
        (m10 - m01, m02 + m20, m12 + m21, 1 - m00 - m11 + m22),
    )
    diag = [cand[i][i] for i in range(4)]
    a, b, c, d = cand[diag.index(max(diag))]  # first maximum, as np.argmax
    n = math.sqrt(a * a + b * b + c * c + d * d)
    a, b, c, d = a / n, b / n, c / n, d / n
    return np.array((-a, -b, -c, -d) if a < 0.0 else (a, b, c, d))


def mat_to_quat_wxyz(R: ArrayLike) -> FloatArray:
    """wxyz unit quaternion(s) of rotation matrices ``(..., 3, 3)``, with ``w >= 0``. Round-off
    matters downstream (a base quaternion's last bit moves deterministic falls): a single matrix
    takes a scalar path bit-identical to the stacked one."""
    R = _arr(R)
    if R.shape == (3, 3):
        return _mat_to_quat_wxyz_one(R)
    m = R.reshape(-1, 3, 3)
    m00, m01, m02 = m[:, 0, 0], m[:, 0, 1], m[:, 0, 2]
    m10, m11, m12 = m[:, 1, 0], m[:, 1, 1], m[:, 1, 2]
    m20, m21, m22 = m[:, 2, 0], m[:, 2, 1], m[:, 2, 2]
    # Shepperd's method: build the quaternion from its largest component, per matrix.
    cand = np.stack(
        [
            [1 + m00 + m11 + m22, m21 - m12, m02 - m20, m10 - m01],
            [m21 - m12, 1 + m00 - m11 - m22, m01 + m10, m02 + m20],
            [m02 - m20, m01 + m10, 1 - m00 + m11 - m22, m12 + m21],
            [m10 - m01, m02 + m20, m12 + m21, 1 - m00 - m11 + m22],
        ],
        axis=0,
    )  # (case, component, n); row k = 4 q_k q
    k = np.argmax(np.stack([cand[i, i] for i in range(4)], axis=0), axis=0)
    q = cand[k, :, np.arange(m.shape[0])]  # (n, 4)
    q = quat_normalize(q)
    q *= np.where(q[:, :1] < 0.0, -1.0, 1.0)
    return q.reshape(R.shape[:-2] + (4,))


def mat_to_quat_xyzw(R: ArrayLike) -> FloatArray:
    """xyzw unit quaternion(s) of rotation matrices (Pinocchio order), with ``w >= 0``."""
    return wxyz_to_xyzw(mat_to_quat_wxyz(R))


# --------------------------------------------------------------------------- rotations


def _elementary(angle: ArrayLike, axis: int) -> FloatArray:
    a = _arr(angle)
    c, s = np.cos(a), np.sin(a)
    r = np.zeros(a.shape + (3, 3))
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    r[..., axis, axis] = 1.0
    r[..., i, i] = c
    r[..., j, j] = c
    r[..., i, j] = -s
    r[..., j, i] = s
    return r


def rot_x(angle: ArrayLike) -> FloatArray:
    """Rotation(s) about x by ``angle``."""
    return _elementary(angle, 0)


def rot_y(angle: ArrayLike) -> FloatArray:
    """Rotation(s) about y by ``angle``."""
    return _elementary(angle, 1)


def rot_z(yaw: ArrayLike) -> FloatArray:
    """Rotation(s) about z by ``yaw``."""
    return _elementary(yaw, 2)


def mat_from_rpy(rpy: ArrayLike) -> FloatArray:
    """``Rz(yaw) Ry(pitch) Rx(roll)`` from ``(..., 3)`` = (roll, pitch, yaw); URDF convention."""
    rpy = _arr(rpy)
    return rot_z(rpy[..., 2]) @ rot_y(rpy[..., 1]) @ rot_x(rpy[..., 0])


def rpy_from_mat(R: ArrayLike) -> FloatArray:
    """(roll, pitch, yaw) ``(..., 3)`` with ``R = Rz(yaw) Ry(pitch) Rx(roll)``, pitch in [-pi/2, pi/2]."""
    R = _arr(R)
    pitch = np.arctan2(-R[..., 2, 0], np.hypot(R[..., 0, 0], R[..., 1, 0]))
    roll = np.arctan2(R[..., 2, 1], R[..., 2, 2])
    yaw = np.arctan2(R[..., 1, 0], R[..., 0, 0])
    return np.stack([roll, pitch, yaw], axis=-1)


def yaw_of_mat(R: ArrayLike) -> FloatArray:
    """Heading of the frame's x axis projected on the ground plane (= the rpy yaw)."""
    R = _arr(R)
    return np.arctan2(R[..., 1, 0], R[..., 0, 0])


def yaw_of_quat(q: ArrayLike, order: QuatOrder = "wxyz") -> FloatArray:
    """Heading (rpy yaw) of quaternion(s)."""
    w, x, y, z = np.moveaxis(_to_wxyz(q, order), -1, 0)
    return np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def heading_frame(R: ArrayLike) -> FloatArray:
    """The yaw-only (gravity-aligned) frame of ``R``: ``rot_z(yaw_of_mat(R))``."""
    return rot_z(yaw_of_mat(R))


def projected_gravity(R: ArrayLike) -> FloatArray:
    """Unit gravity direction (world -z) expressed in the body frame ``R`` (body-to-world)."""
    R = _arr(R)
    return -R[..., 2, :]


def geodesic_angle(R1: ArrayLike, R2: ArrayLike) -> FloatArray:
    """Angle in [0, pi] of the rotation ``R1^T R2`` (accurate near 0 and pi)."""
    r = np.swapaxes(_arr(R1), -1, -2) @ _arr(R2)
    cos = 0.5 * (np.trace(r, axis1=-2, axis2=-1) - 1.0)
    v = np.stack(
        [r[..., 2, 1] - r[..., 1, 2], r[..., 0, 2] - r[..., 2, 0], r[..., 1, 0] - r[..., 0, 1]],
        axis=-1,
    )
    sin = 0.5 * np.linalg.norm(v, axis=-1)
    return np.arctan2(sin, cos)


def wrap_angle(a: ArrayLike) -> FloatArray:
    """Angle(s) wrapped to [-pi, pi)."""
    return (_arr(a) + np.pi) % (2.0 * np.pi) - np.pi


# --------------------------------------------------------------------------- planar (SE(2))


def world_to_frame_xy(p: ArrayLike, frame_xy: ArrayLike, frame_yaw: ArrayLike) -> FloatArray:
    """Planar point(s) ``(..., 2)`` from world into a frame at ``frame_xy`` turned by ``frame_yaw``."""
    d = _arr(p) - _arr(frame_xy)
    c, s = np.cos(frame_yaw), np.sin(frame_yaw)
    return np.stack([c * d[..., 0] + s * d[..., 1], -s * d[..., 0] + c * d[..., 1]], axis=-1)


def frame_to_world_xy(p: ArrayLike, frame_xy: ArrayLike, frame_yaw: ArrayLike) -> FloatArray:
    """Inverse of :func:`world_to_frame_xy`."""
    p = _arr(p)
    c, s = np.cos(frame_yaw), np.sin(frame_yaw)
    return np.stack([c * p[..., 0] - s * p[..., 1], s * p[..., 0] + c * p[..., 1]], axis=-1) + _arr(frame_xy)


def relative_yaw(yaw: ArrayLike, frame_yaw: ArrayLike) -> FloatArray:
    """Yaw(s) expressed relative to a frame's yaw, wrapped to [-pi, pi)."""
    return wrap_angle(_arr(yaw) - _arr(frame_yaw))
