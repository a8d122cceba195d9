"""Robot config and its Pinocchio / placo / MuJoCo builds agree with each other."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import yaml

from strider_plan import frames as F
from strider_plan.robots import (
    SIDES,
    RobotConfigError,
    build_pinocchio,
    load_robot_config,
    pin_joint_q_idx,
    pin_q,
    pin_q0,
    pin_q_from_joint_dict,
    standing_pelvis_height,
)
from strider_plan.robots.config import ROBOTS_DIR
from strider_plan.robots.urdf import UrdfInfo

POS_TOL = 1e-3  # m
ROT_TOL = np.deg2rad(0.1)
RNG = np.random.default_rng(3)


@pytest.fixture(scope="module")
def cfg():
    return load_robot_config("g1")


@pytest.fixture(scope="module")
def pmodel(cfg):
    return build_pinocchio(cfg)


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
    with pytest.raises(RobotConfigError, match=r"step_model\.max_fwd: unknown field"):
        load_robot_config(p)

    p = _write_bad(tmp_path, lambda d: d["q0"].pop("left_knee_joint"))
    with pytest.raises(RobotConfigError, match="q0 lacks joints.*left_knee_joint"):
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
