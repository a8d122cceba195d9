"""Robot config and its Pinocchio / placo / MuJoCo builds agree with each other."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pinocchio as pin
import pytest
import yaml

from strider_plan import frames as F
from strider_plan.robots import (
    SIDES,
    RobotConfigError,
    build_mjspec,
    build_pinocchio,
    build_placo,
    load_robot_config,
    mj_actuator_ids,
    mj_dof_adr,
    mj_joint_qpos_adr,
    mj_joint_vector,
    mj_qpos,
    mj_qpos_from_q0,
    pin_joint_q_idx,
    pin_joint_v_idx,
    pin_q,
    pin_q0,
    pin_q_from_joint_dict,
    standing_pelvis_height,
    static_stance_torques,
)
from strider_plan.robots.config import ROBOTS_DIR
from strider_plan.robots.urdf import UrdfInfo

POS_TOL = 1e-3  # m
ROT_TOL = np.deg2rad(0.1)
RNG = np.random.default_rng(3)


@pytest.fixture(scope="module")
def pmodel(cfg):
    return build_pinocchio(cfg)


@pytest.fixture(scope="module")
def mspec(cfg):
    return build_mjspec(cfg, add_floor=True)


@pytest.fixture(scope="module")
def mmodel(mspec):
    return mspec.compile()


@pytest.fixture(scope="module")
def urdf_info(cfg):
    return UrdfInfo.read(cfg.urdf.resolve())


def _fk(model: pin.Model, q: np.ndarray, names: list[str]) -> dict[str, pin.SE3]:
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    return {n: data.oMf[model.getFrameId(n)].copy() for n in names}


def _random_joints(cfg, info: UrdfInfo, n: int) -> np.ndarray:
    lo = np.array([info.joints[j].lower for j in cfg.joints])
    hi = np.array([info.joints[j].upper for j in cfg.joints])
    return RNG.uniform(lo, hi, size=(n, len(lo)))


def _random_base(n: int) -> list[tuple[np.ndarray, np.ndarray]]:
    return [(RNG.uniform(-2, 2, size=3), F.quat_to_mat(F.quat_normalize(RNG.normal(size=4)))) for _ in range(n)]


# --------------------------------------------------------------------------- config


def test_config_groups(cfg) -> None:
    assert (len(cfg.groups.legs), len(cfg.groups.waist), len(cfg.groups.arms)) == (12, 3, 14)
    assert len(cfg.lower_joints) == 15 and len(cfg.upper_joints) == 14 and len(cfg.joints) == 29
    assert cfg.joints == cfg.lower_joints + cfg.upper_joints
    assert cfg.q0_vector.shape == (29,) and cfg.kp.shape == (29,) and cfg.kd.shape == (29,)
    assert np.all(cfg.kp > 0) and np.all(cfg.kd >= 0)
    assert cfg.urdf.resolve().is_file()
    assert cfg.filter.eps == 0.02 and cfg.step_model.max_forward == 0.40
    assert set(cfg.operational_frames()) == {"left_foot", "right_foot", "left_hand", "right_hand", "trunk", "imu"}


def test_gain_overrides(cfg) -> None:
    legs = cfg.joint_index(cfg.groups.legs)
    c2 = cfg.with_gains({"legs": {"kp": 100.0}})
    np.testing.assert_allclose(c2.kp[legs], 100.0)
    np.testing.assert_allclose(c2.kd, cfg.kd)  # partial override keeps kd
    j = cfg.groups.legs[3]
    c3 = cfg.with_gains({j: {"kp": 1.0, "kd": 0.1}})
    assert c3.joint_gains[j].kp == 1.0 and c3.joint_gains[j].kd == 0.1
    assert c3.joint_gains[cfg.groups.legs[0]] == cfg.joint_gains[cfg.groups.legs[0]]
    with pytest.raises(ValueError, match="nomatch"):
        cfg.with_gains({"nomatch": {"kp": 1.0}})


def _write_bad(tmp_path: Path, edit) -> Path:
    data = yaml.safe_load((ROBOTS_DIR / "g1.yaml").read_text())
    edit(data)
    p = tmp_path / "bad_robot.yaml"
    p.write_text(yaml.safe_dump(data))
    return p


def test_bad_yaml_names_file_and_field(tmp_path: Path) -> None:
    p = _write_bad(tmp_path, lambda d: d["feet"]["sole"].__setitem__("l_f", "long"))
    with pytest.raises(RobotConfigError) as e:
        load_robot_config(str(p))
    msg = str(e.value)
    assert str(p) in msg and "feet.sole.l_f" in msg and "number" in msg

    p = _write_bad(tmp_path, lambda d: d["step_model"].__setitem__("max_fwd", 0.3))
    with pytest.raises(RobotConfigError, match=r"step_model\.max_fwd: unknown key"):
        load_robot_config(p)

    p = _write_bad(tmp_path, lambda d: d["q0"].pop("left_knee_joint"))
    with pytest.raises(RobotConfigError, match=r"q0 lacks joints.*left_knee_joint"):
        load_robot_config(p)

    p = _write_bad(tmp_path, lambda d: d["pd"].__setitem__("tail", {"kp": 1.0, "kd": 0.0}))
    with pytest.raises(RobotConfigError, match="pd key 'tail'"):
        load_robot_config(p)

    with pytest.raises(RobotConfigError, match="unknown robot"):
        load_robot_config("no_such_robot")


def test_urdf_effort_and_limits_cover_config(cfg) -> None:
    info = UrdfInfo.read(cfg.urdf.resolve())
    info.check_config(cfg)
    for j, q in cfg.q0.items():
        assert info.joints[j].lower <= q <= info.joints[j].upper, j


# --------------------------------------------------------------------------- pinocchio


def test_pinocchio_model(cfg, pmodel) -> None:
    assert pmodel.nq == 7 + 29 and pmodel.nv == 6 + 29
    assert pmodel.joints[1].shortname() == "JointModelFreeFlyer"
    idx = pin_joint_q_idx(cfg, pmodel)
    assert sorted(idx) == list(range(7, 36))
    q = pin_q_from_joint_dict(cfg, pmodel, {cfg.groups.legs[3]: 1.0})
    assert q[idx[3]] == 1.0 and q[idx[0]] == cfg.q0[cfg.joints[0]]
    np.testing.assert_allclose(pmodel.armature[6:].sum(), cfg.armature_vector.sum())


def test_pelvis_height_puts_flat_soles_on_ground(cfg, pmodel) -> None:
    assert standing_pelvis_height(cfg, pmodel) == pytest.approx(cfg.pelvis_height, abs=1e-4)
    fk = _fk(pmodel, pin_q0(cfg, pmodel, xy=(0.3, -0.2), yaw=0.5), [f"{s}_foot" for s in SIDES])
    for s in SIDES:
        T = fk[f"{s}_foot"]
        assert abs(T.translation[2]) < POS_TOL, s
        assert F.geodesic_angle(F.heading_frame(T.rotation), T.rotation) < ROT_TOL, s
        assert F.yaw_of_mat(T.rotation) == pytest.approx(0.5, abs=1e-6)
    # every sole contact point is on z = 0 too
    for s in SIDES:
        T = fk[f"{s}_foot"]
        for p in cfg.feet.sole.contact_points:
            assert abs((T.act(np.asarray(p)))[2]) < POS_TOL


def test_static_stance_torques_balance_gravity(cfg, pmodel) -> None:
    q = pin_q0(cfg, pmodel)
    tau = static_stance_torques(cfg, pmodel, q)
    assert tau.shape == (29,)
    knee = cfg.joint_index([cfg.groups.legs[3]])[0]
    assert abs(tau[knee]) > 1.0  # the knees carry the body


# --------------------------------------------------------------------------- placo


def test_placo_frames_match_pinocchio(cfg, pmodel, urdf_info) -> None:
    robot = build_placo(cfg)
    assert robot.model.nq == pmodel.nq
    assert all(robot.model.names[i] == pmodel.names[i] for i in range(pmodel.njoints))
    names = ["left_foot", "right_foot", "trunk", "left_hand", "right_hand"]
    for joints, (p, R) in zip(_random_joints(cfg, urdf_info, 3), _random_base(3)):
        q = pin_q(cfg, pmodel, joints, p, R)
        robot.state.q = q.copy()
        robot.update_kinematics()
        ref = _fk(pmodel, q, names)
        for n in names:
            T = robot.get_T_world_frame(n)
            assert np.linalg.norm(T[:3, 3] - ref[n].translation) < POS_TOL, n
            assert F.geodesic_angle(T[:3, :3], ref[n].rotation) < ROT_TOL, n


# --------------------------------------------------------------------------- MuJoCo


def test_mujoco_structure(cfg, mmodel) -> None:
    m = mmodel
    assert m.nq == 7 + 29 and m.nv == 6 + 29 and m.nu == 29
    assert m.jnt_type[m.joint(cfg.base.free_joint).id] == mujoco.mjtJoint.mjJNT_FREE
    assert m.body(m.jnt_bodyid[m.joint(cfg.base.free_joint).id]).name == cfg.base.link
    assert sorted(mj_joint_qpos_adr(cfg, m)) == list(range(7, 36))
    assert sorted(mj_dof_adr(cfg, m)) == list(range(6, 35))
    for name in cfg.operational_frames():
        m.site(name)
    for name in ("imu_quat", "imu_gyro", "imu_acc", "imu_linvel", "trunk_quat", "trunk_gyro"):
        m.sensor(name)


def test_mujoco_actuators_match_config_and_urdf(cfg, mmodel, urdf_info) -> None:
    m = mmodel
    ids = mj_actuator_ids(cfg, m)
    for k, (j, a) in enumerate(zip(cfg.joints, ids)):
        assert m.actuator(a).name == j
        assert m.actuator_trnid[a, 0] == m.joint(j).id
        assert m.actuator_gainprm[a, 0] == pytest.approx(cfg.kp[k])
        np.testing.assert_allclose(m.actuator_biasprm[a, :3], [0.0, -cfg.kp[k], -cfg.kd[k]])
        eff = urdf_info.joints[j].effort
        assert m.actuator_forcelimited[a]
        np.testing.assert_allclose(m.actuator_forcerange[a], [-eff, eff])
        assert m.dof_armature[m.jnt_dofadr[m.joint(j).id]] == pytest.approx(cfg.armature_vector[k])
        np.testing.assert_allclose(m.jnt_range[m.joint(j).id], [urdf_info.joints[j].lower, urdf_info.joints[j].upper])


def test_mujoco_collision_filtering(cfg, mmodel) -> None:
    m = mmodel
    robot = [g for g in range(m.ngeom) if m.geom_bodyid[g] != 0 and (m.geom_contype[g] or m.geom_conaffinity[g])]
    col = cfg.mujoco.collision
    assert all(m.geom_contype[g] == col.contype and m.geom_conaffinity[g] == col.conaffinity for g in robot)
    # robot geoms never collide with each other, always with default (1/1) terrain geoms
    assert not (col.contype & col.conaffinity)
    assert col.contype & 1 or col.conaffinity & 1
    sole = cfg.feet.sole
    for side in SIDES:
        body = m.body(cfg.feet.side(side).link).id
        geoms = [m.geom(g).name for g in robot if m.geom_bodyid[g] == body]
        assert geoms and all(n.startswith(f"{side}_sole") for n in geoms)
    g = m.geom("left_sole0")
    np.testing.assert_allclose(2 * g.size[:2], [sole.l_f + sole.l_r, 2 * sole.w])


def _mj_site_poses(m: mujoco.MjModel, qpos: np.ndarray, names: list[str]) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    d = mujoco.MjData(m)
    d.qpos[:] = qpos
    mujoco.mj_kinematics(m, d)
    return {n: (d.site(n).xpos.copy(), d.site(n).xmat.reshape(3, 3).copy()) for n in names}


def test_pinocchio_and_mujoco_fk_agree(cfg, pmodel, mmodel, urdf_info) -> None:
    names = list(cfg.operational_frames())
    joint_sets = [cfg.q0_vector, *_random_joints(cfg, urdf_info, 5)]
    bases = [(np.array([0.0, 0.0, cfg.pelvis_height]), np.eye(3)), *_random_base(5)]
    for joints, (p, R) in zip(joint_sets, bases):
        ref = _fk(pmodel, pin_q(cfg, pmodel, joints, p, R), names)
        qpos = mj_qpos(cfg, mmodel, joints, p, R)
        np.testing.assert_allclose(mj_joint_vector(cfg, mmodel, qpos), joints)
        got = _mj_site_poses(mmodel, qpos, names)
        for n in names:
            assert np.linalg.norm(got[n][0] - ref[n].translation) < POS_TOL, n
            assert F.geodesic_angle(got[n][1], ref[n].rotation) < ROT_TOL, n


def test_mujoco_standing_keyframe(cfg, mmodel) -> None:
    m = mmodel
    qpos = mj_qpos_from_q0(cfg, m, xy=(0.4, -0.1), yaw=-0.8)
    poses = _mj_site_poses(m, qpos, [f"{s}_foot" for s in SIDES])
    for s in SIDES:
        pos, R = poses[f"{s}_foot"]
        assert abs(pos[2]) < POS_TOL
        assert F.geodesic_angle(F.heading_frame(R), R) < ROT_TOL
    key = m.key("stand")
    np.testing.assert_allclose(key.qpos, mj_qpos_from_q0(cfg, m))
    np.testing.assert_allclose(key.ctrl[mj_actuator_ids(cfg, m)], cfg.q0_vector)
    # sole collision geoms rest on z = 0 at q0
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, key.id)
    mujoco.mj_kinematics(m, d)
    for s in SIDES:
        g = m.geom(f"{s}_sole0").id
        half_height = m.geom_size[g, 2]
        assert abs(d.geom_xpos[g, 2] - half_height) < POS_TOL


def test_mujoco_gravity_torques_map_to_pinocchio(cfg, pmodel, mmodel, urdf_info) -> None:
    """Same generalized gravity at the joints in both models (joint index maps and inertias)."""
    joints = _random_joints(cfg, urdf_info, 1)[0]
    p, R = _random_base(1)[0]
    g_pin = pin.computeGeneralizedGravity(pmodel, pmodel.createData(), pin_q(cfg, pmodel, joints, p, R))
    d = mujoco.MjData(mmodel)
    d.qpos[:] = mj_qpos(cfg, mmodel, joints, p, R)
    mujoco.mj_forward(mmodel, d)
    np.testing.assert_allclose(d.qfrc_bias[mj_dof_adr(cfg, mmodel)], g_pin[pin_joint_v_idx(cfg, pmodel)], atol=1e-2)
