"""Quaternion / rotation / planar conventions of strider_plan.frames."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from strider_plan import frames as F

RNG = np.random.default_rng(7)


def _random_quats(n: int) -> np.ndarray:
    return F.quat_normalize(RNG.normal(size=(n, 4)))


def test_order_round_trip() -> None:
    q = _random_quats(50)
    np.testing.assert_allclose(F.xyzw_to_wxyz(F.wxyz_to_xyzw(q)), q)
    np.testing.assert_allclose(F.wxyz_to_xyzw([1.0, 2.0, 3.0, 4.0]), [2.0, 3.0, 4.0, 1.0])


def test_quat_mat_round_trip_batched() -> None:
    q = _random_quats(500).reshape(5, 100, 4)
    R = F.quat_to_mat(q)
    assert R.shape == (5, 100, 3, 3)
    np.testing.assert_allclose(R @ np.swapaxes(R, -1, -2), np.broadcast_to(np.eye(3), R.shape), atol=1e-12)
    q2 = F.mat_to_quat_wxyz(R)
    assert np.all(q2[..., 0] >= 0.0)
    np.testing.assert_allclose(np.abs(np.sum(q * q2, axis=-1)), 1.0, atol=1e-12)
    # near-pi rotations (Shepperd branch choice)
    Rpi = F.rot_z(np.pi - 1e-9) @ F.rot_x(np.array(1e-7))
    np.testing.assert_allclose(F.quat_to_mat(F.mat_to_quat_wxyz(Rpi)), Rpi, atol=1e-12)


def test_matches_pinocchio_and_xyzw() -> None:
    for q_wxyz in _random_quats(20):
        q_xyzw = F.wxyz_to_xyzw(q_wxyz)
        R_pin = pin.Quaternion(q_xyzw).toRotationMatrix()  # pin.Quaternion(coeffs) takes xyzw
        np.testing.assert_allclose(F.quat_to_mat(q_wxyz), R_pin, atol=1e-12)
        np.testing.assert_allclose(F.quat_to_mat(q_xyzw, order="xyzw"), R_pin, atol=1e-12)
        np.testing.assert_allclose(np.abs(F.mat_to_quat_xyzw(R_pin) @ q_xyzw), 1.0, atol=1e-12)


def test_quat_multiply_matches_matrices() -> None:
    a, b = _random_quats(10), _random_quats(10)
    np.testing.assert_allclose(F.quat_to_mat(F.quat_multiply(a, b)), F.quat_to_mat(a) @ F.quat_to_mat(b), atol=1e-12)
    np.testing.assert_allclose(F.quat_to_mat(F.quat_multiply(a, F.quat_conjugate(a))), np.broadcast_to(np.eye(3), (10, 3, 3)), atol=1e-12)


def test_rpy_round_trip_and_pinocchio_convention() -> None:
    rpy = RNG.uniform([-np.pi, -1.5, -np.pi], [np.pi, 1.5, np.pi], size=(200, 3))
    R = F.mat_from_rpy(rpy)
    np.testing.assert_allclose(F.rpy_from_mat(R), rpy, atol=1e-10)
    np.testing.assert_allclose(R[0], pin.rpy.rpyToMatrix(*rpy[0]), atol=1e-12)
    np.testing.assert_allclose(F.yaw_of_mat(R), rpy[:, 2], atol=1e-10)
    np.testing.assert_allclose(F.yaw_of_quat(F.mat_to_quat_wxyz(R)), rpy[:, 2], atol=1e-10)
    np.testing.assert_allclose(F.yaw_of_quat(F.mat_to_quat_xyzw(R), order="xyzw"), rpy[:, 2], atol=1e-10)


def test_heading_frame_and_gravity() -> None:
    R = F.mat_from_rpy([0.3, -0.2, 1.1])
    H = F.heading_frame(R)
    np.testing.assert_allclose(H, F.rot_z(1.1), atol=1e-12)
    np.testing.assert_allclose(F.projected_gravity(np.eye(3)), [0.0, 0.0, -1.0])
    np.testing.assert_allclose(F.projected_gravity(R), R.T @ [0.0, 0.0, -1.0], atol=1e-12)


def test_geodesic_angle() -> None:
    axis = F.quat_normalize(RNG.normal(size=3))
    for ang in [0.0, 1e-6, 0.3, 2.0, np.pi - 1e-6]:
        dq = np.concatenate([[np.cos(ang / 2)], np.sin(ang / 2) * axis])
        R1 = F.quat_to_mat(_random_quats(1)[0])
        assert F.geodesic_angle(R1, R1 @ F.quat_to_mat(dq)) == pytest.approx(ang, abs=1e-9)


def test_wrap_angle() -> None:
    a = np.array([0.0, np.pi + 0.1, -np.pi - 0.1, 7.0, -7.0])
    w = F.wrap_angle(a)
    assert np.all((w >= -np.pi) & (w < np.pi))
    np.testing.assert_allclose(np.cos(w), np.cos(a), atol=1e-12)
    np.testing.assert_allclose(np.sin(w), np.sin(a), atol=1e-12)


def test_planar_frames() -> None:
    p = RNG.normal(size=(30, 2))
    origin, yaw = np.array([1.0, -2.0]), 0.7
    local = F.world_to_frame_xy(p, origin, yaw)
    np.testing.assert_allclose(F.frame_to_world_xy(local, origin, yaw), p, atol=1e-12)
    # a point one metre along the frame's x axis
    ahead = origin + [np.cos(yaw), np.sin(yaw)]
    np.testing.assert_allclose(F.world_to_frame_xy(ahead, origin, yaw), [1.0, 0.0], atol=1e-12)
    # per-point frames (vectorised yaw)
    yaws = RNG.uniform(-3, 3, size=30)
    np.testing.assert_allclose(F.frame_to_world_xy(F.world_to_frame_xy(p, origin, yaws), origin, yaws), p, atol=1e-12)
    assert F.relative_yaw(3.0, -3.0) == pytest.approx(6.0 - 2 * np.pi)
