"""Every observation term against an independent computation from MjData."""

import numpy as np
import pytest

from strider_plan.planning.plan import FootPose
from strider_plan.scenario import parse_scenario
from strider_plan.sim.command import CHANNELS, CommandFrame
from strider_plan.sim.config import ResetNoise, SimConfig
from strider_plan.sim.env import MujocoEnv
from strider_plan.sim.observations import (
    PAPER_ACTOR_TERMS,
    PAPER_CRITIC_TERMS,
    PAPER_UPPER_TERMS,
    ObsContext,
    ObservationBuilder,
    ObsLayoutError,
    TermSpec,
)
from strider_plan.sim.sources import ScriptedSource

SLOPE = [{"type": "slope", "start": [-1.5, 0.0], "length": 3.0, "width": 2.0, "angle_deg": 10, "yaw": 0.0}]


@pytest.fixture(scope="module")
def env():
    scen = parse_scenario({"name": "obs", "terrain": {"resolution": 0.02, "size": [4.0, 3.0], "origin": [-2.0, -1.5], "features": SLOPE}, "start": [0.0, 0.0, 0.3]})
    noise = ResetNoise(joint_pos=0.1, joint_vel=0.5, base_lin_vel=0.3)
    return MujocoEnv(scen, config=SimConfig(reset_noise=noise))


@pytest.fixture(scope="module")
def moving(env):
    """A state with non-trivial velocities, a tilted base and an active push."""
    env.reset(seed=5)
    env.push("torso", [40.0, -20.0, 5.0], duration=1.0, offset=[0.05, 0.0, 0.1])
    env.push("left_hand", [0.0, 10.0, 0.0], duration=1.0)
    for _ in range(6):
        s = env.step(env.q_nominal + 0.05 * np.sin(np.arange(env.nj)))
    return s


def command(rng):
    c = rng.normal(size=15)
    c[3] = 0.7
    R = np.stack([np.linalg.qr(rng.normal(size=(3, 3)))[0] for _ in range(2)])
    R *= np.sign(np.linalg.det(R))[:, None, None]
    return CommandFrame(t=0.0, command=c, phase=np.array([0.37, 0.0]), mode="step", hand_pos=rng.normal(size=(2, 3)), hand_R=R)


def frame_of(env, state, spec, cmd, last=None, joints=None, t=0.0):
    joints = joints or env.cfg.lower_joints
    b = ObservationBuilder([spec], env.cfg, joints, env.cfg.q0_vector)
    last = np.zeros(len(joints)) if last is None else last
    return b.frame(ObsContext(state, cmd, last, t, env.hm))


def site(env, name):
    i = env.model.site(name).id
    return env.data.site_xpos[i].copy(), env.data.site_xmat[i].reshape(3, 3).copy()


def heading(env):
    R = env.data.xmat[env.base_body].reshape(3, 3)
    y = np.arctan2(R[1, 0], R[0, 0])
    return y, np.array([[np.cos(y), -np.sin(y), 0], [np.sin(y), np.cos(y), 0], [0, 0, 1]])


def test_base_ang_vel_is_the_gyro_in_the_imu_frame(env, moving):
    d = env.data
    w_local = d.qvel[env.base_d + 3 : env.base_d + 6]  # free joint: body frame
    w_world = d.xmat[env.base_body].reshape(3, 3) @ w_local
    _, R_imu = site(env, "imu")
    got = frame_of(env, moving, TermSpec("base_ang_vel"), command(np.random.default_rng(0)))
    np.testing.assert_allclose(got, R_imu.T @ w_world, atol=1e-9)
    assert np.linalg.norm(w_world) > 0.05  # the check is not trivial


def test_projected_gravity(env, moving):
    _, R_imu = site(env, "imu")
    got = frame_of(env, moving, TermSpec("projected_gravity"), command(np.random.default_rng(0)))
    np.testing.assert_allclose(got, R_imu.T @ [0, 0, -1.0], atol=1e-12)
    assert abs(got[0]) > 1e-3  # tilted base: not the trivial (0, 0, -1)


def test_joint_terms_by_name(env, moving):
    d, m, cfg = env.data, env.model, env.cfg
    q = np.array([d.qpos[m.jnt_qposadr[m.joint(j).id]] for j in cfg.joints])
    qd = np.array([d.qvel[m.jnt_dofadr[m.joint(j).id]] for j in cfg.joints])
    cmd = command(np.random.default_rng(0))
    np.testing.assert_allclose(frame_of(env, moving, TermSpec("joint_pos"), cmd), q - cfg.q0_vector)
    np.testing.assert_allclose(frame_of(env, moving, TermSpec("joint_vel", scale=0.05), cmd), 0.05 * qd)
    up = frame_of(env, moving, TermSpec("joint_pos", joints="upper"), cmd)
    np.testing.assert_allclose(up, (q - cfg.q0_vector)[cfg.joint_index(cfg.upper_joints)])
    sel = ("right_knee_joint", "left_hip_yaw_joint")
    np.testing.assert_allclose(frame_of(env, moving, TermSpec("joint_vel", joints=sel), cmd), qd[cfg.joint_index(list(sel))])


def test_command_phase_clock_and_last_action(env, moving):
    cmd = command(np.random.default_rng(1))
    np.testing.assert_allclose(frame_of(env, moving, TermSpec("command"), cmd), cmd.command)
    ch = frame_of(env, moving, TermSpec("command", channels=("vyaw", "vx"), scale=(0.25, 2.0)), cmd)
    np.testing.assert_allclose(ch, [0.25 * cmd.command[2], 2.0 * cmd.command[0]])
    np.testing.assert_allclose(frame_of(env, moving, TermSpec("phase_sin"), cmd), np.sin(2 * np.pi * cmd.phase))
    np.testing.assert_allclose(frame_of(env, moving, TermSpec("phase_cos"), cmd), np.cos(2 * np.pi * cmd.phase))
    np.testing.assert_allclose(frame_of(env, moving, TermSpec("clock", period=0.8), cmd, t=0.3), [np.sin(2 * np.pi * 0.3 / 0.8), np.cos(2 * np.pi * 0.3 / 0.8)])
    last = np.arange(15.0)
    np.testing.assert_allclose(frame_of(env, moving, TermSpec("last_action"), cmd, last=last), last)


def test_privileged_terms(env, moving):
    d, m = env.data, env.model
    cmd = command(np.random.default_rng(2))
    yaw, H = heading(env)
    Rb = d.xmat[env.base_body].reshape(3, 3)
    pb = d.xpos[env.base_body]
    # base linear velocity: the free joint's world-frame linear velocity in the pelvis frame
    np.testing.assert_allclose(frame_of(env, moving, TermSpec("base_lin_vel"), cmd), Rb.T @ d.qvel[env.base_d : env.base_d + 3], atol=1e-9)
    # vertical foot contact force, summed over MuJoCo's contact list
    np.testing.assert_allclose(frame_of(env, moving, TermSpec("foot_contact_force_z"), cmd), env.foot_forces_from_contacts()[:, 2], atol=1e-6)
    # CoM: mass-weighted body CoMs of the robot
    rb = env.robot_bodies
    com = (m.body_mass[rb, None] * d.xipos[rb]).sum(0) / m.body_mass[rb].sum()
    np.testing.assert_allclose(frame_of(env, moving, TermSpec("com_xy"), cmd), (H.T @ (com - pb))[:2], atol=1e-9)
    # feet: sites, in the heading frame, yaw relative to the heading
    fp = []
    for s in ("left_foot", "right_foot"):
        p, R = site(env, s)
        fp += [*(H.T @ (p - pb)), (np.arctan2(R[1, 0], R[0, 0]) - yaw + np.pi) % (2 * np.pi) - np.pi]
    np.testing.assert_allclose(frame_of(env, moving, TermSpec("foot_pose"), cmd), fp, atol=1e-9)
    # external forces: the torso push at its offset point, the left-hand push at the hand site
    ext = frame_of(env, moving, TermSpec("ext_force"), cmd).reshape(3, 6)
    pt, Rt = site(env, "trunk")
    ph, _ = site(env, "left_hand")
    np.testing.assert_allclose(ext[2, :3], H.T @ (pt + Rt @ [0.05, 0.0, 0.1] - pb), atol=1e-9)
    np.testing.assert_allclose(ext[2, 3:], H.T @ [40.0, -20.0, 5.0], atol=1e-9)
    np.testing.assert_allclose(ext[0, :3], H.T @ (ph - pb), atol=1e-9)
    np.testing.assert_allclose(ext[0, 3:], H.T @ [0.0, 10.0, 0.0], atol=1e-9)
    np.testing.assert_allclose(ext[1], 0.0)


def test_height_scan_follows_the_heading_on_the_slope(env, moving):
    cmd = command(np.random.default_rng(3))
    yaw, _H = heading(env)
    pb = env.data.xpos[env.base_body]
    got = frame_of(env, moving, TermSpec("height_scan"), cmd).reshape(11, 11)
    r = (np.arange(11) - 5) * 0.1
    u, v = np.meshgrid(r, r)  # u along the heading's x (columns), v along its y (rows)
    x = pb[0] + np.cos(yaw) * u - np.sin(yaw) * v
    y = pb[1] + np.sin(yaw) * u + np.cos(yaw) * v
    want = env.terrain.height(x, y) - pb[2]
    np.testing.assert_allclose(got, want, atol=0.005)  # cell-centre sampling on a 10° slope: < 3.5 mm
    assert np.ptp(got) > 0.1  # the slope is visible


def test_hand_terms_in_the_torso_frame(env, moving):
    cmd = command(np.random.default_rng(4))
    pt, Rt = site(env, "trunk")
    got = frame_of(env, moving, TermSpec("hand_target"), cmd).reshape(2, 9)
    meas = frame_of(env, moving, TermSpec("hand_pose"), cmd).reshape(2, 9)
    for k, s in enumerate(("left_hand", "right_hand")):
        np.testing.assert_allclose(got[k, :3], Rt.T @ (cmd.hand_pos[k] - pt), atol=1e-9)
        Rr = Rt.T @ cmd.hand_R[k]
        np.testing.assert_allclose(got[k, 3:], np.r_[Rr[:, 0], Rr[:, 1]], atol=1e-9)
        ph, Rh = site(env, s)
        np.testing.assert_allclose(meas[k, :3], Rt.T @ (ph - pt), atol=1e-9)
        np.testing.assert_allclose(meas[k, 3:], np.r_[(Rt.T @ Rh)[:, 0], (Rt.T @ Rh)[:, 1]], atol=1e-9)


def test_stance_relative_step_command(env):
    """The swing foot's channels are its target in the stance foot's yaw frame."""
    s = env.reset()
    feet = [FootPose(*map(float, s.foot_pos[k]), float(s.foot_yaw[k])) for k in range(2)]
    scen = parse_scenario(
        {
            "name": "steps",
            "terrain": {"resolution": 0.02, "size": [4.0, 3.0], "origin": [-2.0, -1.5], "features": []},
            "tasks": [{"type": "footsteps", "steps": [{"side": "left", "xy": [0.3, 0.2], "yaw": 0.2}]}],
        }
    )
    feet = [FootPose(f.x, f.y, 0.0, 0.1) for f in feet]  # stance yaw 0.1
    src = ScriptedSource(scen, env.cfg, env.terrain, feet, env.policy_dt)
    c = src.frame(0.5, with_posture=False)
    stance = feet[1]
    d = np.array([0.3 - stance.x, 0.2 - stance.y])
    rel = np.array([[np.cos(0.1), np.sin(0.1)], [-np.sin(0.1), np.cos(0.1)]]) @ d
    i = CHANNELS.index("left_x")
    dz = float(env.terrain.height(np.array(0.3), np.array(0.2))) - stance.z  # target z: the terrain
    np.testing.assert_allclose(c.command[i : i + 4], [rel[0], rel[1], dz, 0.1], atol=1e-12)
    assert not c.command[CHANNELS.index("right_x") :].any()
    assert c.phase[0] == pytest.approx(0.5) and c.phase[1] == 0.0 and c.mode == "step"


def test_paper_layout_sizes_and_history(env, moving):
    cfg = env.cfg
    actor = ObservationBuilder(PAPER_ACTOR_TERMS, cfg, cfg.lower_joints, cfg.q0_vector, history=6)
    assert actor.frame_size == 3 + 3 + 15 + 29 + 29 + 15 + 2 + 2
    assert actor.size == 6 * actor.frame_size
    critic = ObservationBuilder(PAPER_CRITIC_TERMS, cfg, cfg.lower_joints, cfg.q0_vector)
    assert critic.frame_size == actor.frame_size + 3 + 2 + 2 + 18 + 8 + 121
    upper = ObservationBuilder(PAPER_UPPER_TERMS, cfg, cfg.upper_joints, cfg.q0_vector, history=6)
    assert upper.frame_size == 18 + 14 + 14 + 14
    cmd = command(np.random.default_rng(5))
    ctx = ObsContext(moving, cmd, np.zeros(15), 0.0, env.hm)
    o1 = actor.observe(ctx)
    n = actor.frame_size
    np.testing.assert_allclose(o1.reshape(6, n), np.tile(o1[:n], (6, 1)))  # filled at reset
    ctx2 = ObsContext(moving, cmd, np.ones(15), 0.02, env.hm)
    o2 = actor.observe(ctx2)
    np.testing.assert_allclose(o2[: 5 * n], o1[n:])  # shifted: oldest first
    np.testing.assert_allclose(o2[5 * n :], actor.frame(ctx2))  # newest last


def test_layout_errors_name_the_term(env):
    cfg = env.cfg
    with pytest.raises(ObsLayoutError, match=r"'command'.*size 3"):
        ObservationBuilder([TermSpec("command", size=3)], cfg, cfg.lower_joints, cfg.q0_vector)
    with pytest.raises(ObsLayoutError, match="unknown observation term 'foo'"):
        ObservationBuilder([TermSpec("foo")], cfg, cfg.lower_joints, cfg.q0_vector)
    with pytest.raises(ObsLayoutError, match=r"'joint_pos'.*scale has 2"):
        ObservationBuilder([TermSpec("joint_pos", scale=(1.0, 2.0))], cfg, cfg.lower_joints, cfg.q0_vector)
    with pytest.raises(KeyError, match="unknown command channels"):
        ObservationBuilder([TermSpec("command", channels=("vz",))], cfg, cfg.lower_joints, cfg.q0_vector)
