"""MujocoEnv: standing with `hold`, falls, pushes, carrying, randomisation, latency, batch."""

import numpy as np
import pytest

from strider_plan.scenario import parse_scenario
from strider_plan.sim.batch import BatchEnv
from strider_plan.sim.builtin import HoldPolicy
from strider_plan.sim.command import CommandFrame
from strider_plan.sim.config import DomainRandomization, ResetNoise, SimConfig
from strider_plan.sim.env import MujocoEnv, SimError
from strider_plan.sim.policy import Controller
from strider_plan.sim.scene import carry_weld_name

SLOPE_10 = [{"type": "slope", "start": [-1.5, 0.0], "length": 3.0, "width": 2.0, "angle_deg": 10, "yaw": 0.0}]
#: The same incline rising to the robot's left (feet at different heights).
SLOPE_10_ACROSS = [{"type": "slope", "start": [0.0, -1.4], "length": 2.8, "width": 3.0, "angle_deg": 10, "yaw": 1.5708}]


def scenario(features=(), objects=(), start=(0.0, 0.0, 0.0)):
    return parse_scenario(
        {
            "name": "t",
            "terrain": {"resolution": 0.02, "size": [4.0, 3.0], "origin": [-2.0, -1.5], "features": list(features)},
            "objects": list(objects),
            "start": list(start),
        }
    )


@pytest.fixture(scope="module")
def flat_env():
    return MujocoEnv(scenario())


def hold_run(env: MujocoEnv, seconds: float):
    pol = HoldPolicy(env.cfg, "whole")
    b = pol.bound
    env.set_gains(b.kp[b.idx], b.kd[b.idx], b.joints)  # the card's gains, as the runner sets them
    ctl = Controller(pol, env.hm)
    s = env.reset()
    ctl.reset(s.t)
    start = s
    for _ in range(round(seconds / env.policy_dt)):
        idx, q = ctl.act(s, CommandFrame.standing(s.t, env.cfg.pelvis_height))
        target = s.q_nominal.copy()
        target[idx] = q
        s = env.step(target)
    return start, s


@pytest.mark.parametrize("features", [[], SLOPE_10, SLOPE_10_ACROSS], ids=["flat", "slope10", "slope10_across"])
def test_hold_stands_10_s(features):
    env = MujocoEnv(scenario(features))
    start, end = hold_run(env, 10.0)
    assert not end.fallen, end.fall_reason
    assert end.contact.all()
    assert np.linalg.norm(end.base_pos[:2] - start.base_pos[:2]) < 0.1
    assert abs(end.base_pos[2] - start.base_pos[2]) < 0.02
    # gravity compensation: the joints settle on the reset posture
    assert np.max(np.abs(end.q - end.q_nominal)) < 0.01
    # the feet carry the robot's weight
    weight = env.model.body_subtreemass[env.base_body] * 9.81
    assert end.foot_force[:, 2].sum() == pytest.approx(weight, rel=0.05)


def test_flat_reset_is_q0():
    env = MujocoEnv(scenario())
    s = env.reset()
    np.testing.assert_allclose(s.q_nominal, env.cfg.q0_vector, atol=1e-9)


@pytest.mark.parametrize(
    "features,normal", [(SLOPE_10, (-np.sin(np.radians(10)), 0.0, np.cos(np.radians(10)))), (SLOPE_10_ACROSS, (0.0, -np.sin(np.radians(10)), np.cos(np.radians(10))))], ids=["along", "across"]
)
def test_slope_reset_puts_soles_flat_on_the_incline(features, normal):
    env = MujocoEnv(scenario(features, start=(0.0, 0.0, 0.4)))
    s = env.reset()
    normal = np.asarray(normal)
    assert abs(s.base_yaw - 0.4) < 1e-9 and abs(s.base_R[2, 2] - 1.0) < 1e-12  # level pelvis
    for k in range(2):
        assert s.foot_R[k][:, 2] @ normal == pytest.approx(1.0, abs=1e-4)
        ground = env.terrain.height(np.array(s.foot_pos[k, 0]), np.array(s.foot_pos[k, 1]))
        assert s.foot_pos[k, 2] - ground == pytest.approx(0.001, abs=2e-3)


def test_foot_forces_agree_with_the_contact_list(flat_env):
    flat_env.reset()
    for _ in range(20):
        flat_env.step(flat_env.q_nominal)
    np.testing.assert_allclose(flat_env.foot_forces(), flat_env.foot_forces_from_contacts(), atol=1e-6)


def test_fall_is_detected_with_its_time():
    env = MujocoEnv(scenario())
    env.set_gains(1.0, 0.1)
    env.reset()
    for _ in range(200):
        s = env.step(env.q_nominal)
        if s.fallen:
            break
    assert s.fallen and env.fall_time is not None and 0.0 < env.fall_time <= s.t
    assert "pelvis" in s.fall_reason or "tilt" in s.fall_reason
    env.restore_nominal()


def test_push_is_applied_reported_and_expires(flat_env):
    s = flat_env.reset()
    flat_env.push("torso", [150.0, 0.0, 0.0], duration=0.1, offset=[0.0, 0.0, 0.1])
    s1 = flat_env.step(flat_env.q_nominal)
    k = 2  # EXT_FORCE_BODIES index of torso
    np.testing.assert_allclose(s1.ext_force[k], [150.0, 0.0, 0.0])
    np.testing.assert_allclose(s1.ext_point[k], s1.torso_pos + s1.torso_R @ [0.0, 0.0, 0.1], atol=1e-9)
    for _ in range(10):
        s2 = flat_env.step(flat_env.q_nominal)
    assert not s2.ext_force.any()
    assert s2.base_pos[0] - s.base_pos[0] > 0.005  # pushed forward
    with pytest.raises(SimError, match="unknown body"):
        flat_env.push("head", [1, 0, 0], 0.1)


def test_attach_carries_and_detach_releases():
    env = MujocoEnv(scenario(objects=[{"name": "box", "size": [0.1, 0.1, 0.1], "mass": 0.3, "pose": [0.35, 0.25, 0.05, 0.0]}]))
    env.reset()
    bid = env.model.body("object/box").id
    hand = env.hand_body[0]

    def rel():
        d = env.data
        return d.xmat[hand].reshape(3, 3).T @ (d.xpos[bid] - d.xpos[hand])

    env.attach("box", "left")
    r0 = rel()
    target = env.q_nominal.copy()
    target[env.cfg.joints.index("left_shoulder_pitch_joint")] -= 0.6  # raise the arm
    for _ in range(50):
        env.step(target)
    assert env.data.xpos[bid][2] > 0.08  # lifted off the ground (resting centre 0.05)
    np.testing.assert_allclose(rel(), r0, atol=0.01)
    assert env.attached("box") == ["left"]
    env.detach("box")
    for _ in range(100):
        env.step(target)
    assert env.data.xpos[bid][2] < 0.06  # fell back down and settled
    with pytest.raises(SimError, match="unknown or fixed object"):
        env.attach("table")


def test_carry_welds_take_the_grasp_compliance_of_the_sim_config():
    box = {"name": "box", "size": [0.2, 0.2, 0.1], "mass": 1.0, "pose": [0.35, 0.0, 0.05, 0.0]}
    for solref in (SimConfig().grasp_solref, (0.03, 0.9)):
        env = MujocoEnv(scenario(objects=[box]), config=SimConfig(grasp_solref=solref))
        for side in ("left", "right"):
            np.testing.assert_allclose(env.model.eq_solref[env.model.equality(carry_weld_name("box", side)).id], solref)


def test_randomize_and_restore(flat_env):
    dr = DomainRandomization(friction=(0.5, 0.6), link_mass=(0.9, 1.1), kp=(0.8, 0.9), kd=(1.1, 1.2), latency_steps=(2, 2))
    kp0, m0, f0 = flat_env.kp, flat_env.model.body_mass.copy(), flat_env.model.geom_friction[:, 0].copy()
    drawn = flat_env.randomize(dr, np.random.default_rng(1))
    assert 0.5 <= drawn["friction"][0] <= 0.6
    np.testing.assert_allclose(flat_env.model.geom_friction[:, 0], f0 * drawn["friction"][0])
    assert np.all((flat_env.kp / kp0 >= 0.8 - 1e-12) & (flat_env.kp / kp0 <= 0.9 + 1e-12))
    assert flat_env.latency_steps == 2
    rb = flat_env.robot_bodies
    np.testing.assert_allclose(flat_env.model.body_mass[rb] / m0[rb], drawn["link_mass"])
    flat_env.restore_nominal()
    np.testing.assert_allclose(flat_env.kp, kp0)
    np.testing.assert_allclose(flat_env.model.body_mass, m0)
    assert flat_env.latency_steps == 0


def test_latency_delays_targets(flat_env):
    flat_env.reset()
    new = flat_env.q_nominal + 0.01
    flat_env.latency_steps = 6  # more than one policy step (4 sim steps)
    flat_env.step(new)
    assert not np.allclose(flat_env.data.ctrl[flat_env.act], new)
    flat_env.step(new)
    np.testing.assert_allclose(flat_env.data.ctrl[flat_env.act], new)
    flat_env.latency_steps = 0


def test_reset_noise_is_seeded():
    env = MujocoEnv(scenario(), config=SimConfig(reset_noise=ResetNoise(joint_pos=0.05, joint_vel=0.1, base_xy=0.05, base_yaw=0.1)))
    a = env.reset(seed=3)
    b = env.reset(seed=3)
    c = env.reset(seed=4)
    np.testing.assert_array_equal(a.q, b.q)
    assert not np.allclose(a.q, c.q)
    assert np.abs(a.q - a.q_nominal).max() <= 0.05 and np.abs(a.q - a.q_nominal).max() > 0


def test_kinematic_step_writes_the_posture(flat_env):
    s = flat_env.reset()
    q = flat_env.q_nominal.copy()
    q[flat_env.cfg.joints.index("left_elbow_joint")] += 0.3
    p = s.base_pos + [0.02, 0.0, 0.0]
    s1 = flat_env.step_kinematic(p, s.base_R, q)
    np.testing.assert_allclose(s1.q, q, atol=1e-9)
    np.testing.assert_allclose(s1.base_pos, p - [0, 0, flat_env.config.kinematic_sink], atol=1e-9)
    assert s1.contact.all()  # resting soles are loaded in kinematic mode
    np.testing.assert_allclose(s1.base_lin_vel[0], 0.02 / flat_env.policy_dt, rtol=1e-6)


def test_batch_matches_single_envs():
    scen = scenario()
    b = BatchEnv(scen, 3, threads=2)
    b.reset(seeds=[0, 1, 2])
    single = MujocoEnv(scen, b.cfg)
    single.reset(seed=1)
    q = np.tile(single.q_nominal, (3, 1))
    q[1] += 0.02
    for _ in range(5):
        states = b.step(q)
        ref = single.step(q[1])
    np.testing.assert_allclose(states[1].q, ref.q, atol=1e-12)
    assert not np.allclose(states[0].q, states[1].q)
    with pytest.raises(SimError, match="q_targets"):
        b.step(q[:2])
    b.close()


def test_step_rejects_a_wrong_size(flat_env):
    with pytest.raises(SimError, match=r"shape \(29,\)"):
        flat_env.step(np.zeros(15))


#: Rough ground under the feet, its lattice (0.15 m) much coarser than the map's 0.01 m samples.
ROUGH = [{"type": "rough", "min": [-1.0, -1.0], "max": [1.0, 1.0], "amplitude": 0.03, "seed": 3, "cell": 0.15}]


def test_soles_on_rough_ground_keep_every_contact():
    env = MujocoEnv(scenario(ROUGH))
    _, end = hold_run(env, 1.0)
    assert env.contact_cap_ticks == 0
    assert end.contact.all()
    weight = env.model.body_subtreemass[env.base_body] * 9.81
    assert end.foot_force[:, 2].sum() == pytest.approx(weight, rel=0.1)


def test_contact_cap_is_counted(monkeypatch):
    """Without the sole's height-field spacing (the map's 0.01 m samples) a sole pair reaches
    MuJoCo's per-pair cap, and the env counts it."""
    from strider_plan.sim import scene
    from strider_plan.terrain.mujoco_scene import TerrainStyle

    monkeypatch.setattr(scene, "sole_terrain_style", lambda sole: TerrainStyle())
    env = MujocoEnv(scenario(ROUGH))
    hold_run(env, 1.0)
    assert env.contact_cap_ticks > 0
    env.reset()
    assert env.contact_cap_ticks == 0
