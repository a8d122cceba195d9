"""Model-based experts: unit checks of the pieces and short closed-loop rollouts in MuJoCo.

Rollouts use ``strider_plan.experts.rollout`` (robot + terrain, PD at 5 ms, expert at 50 Hz).
Each asserts no fall and the touch-down error of every commanded step.
"""

import mujoco
import numpy as np
import pytest

from strider_plan.experts.command import FOOT, ExpertInput, infer_mode
from strider_plan.experts.dcm import ZmpSegment, dcm_reference
from strider_plan.experts.predictive_pd import predictive_pd_target
from strider_plan.experts.rollout import Rollout, build_world
from strider_plan.experts.swing import SwingPlan
from strider_plan.robots import load_robot_config

from .conftest import make_terrain

CFG = load_robot_config("g1")
H = CFG.pelvis_height
SIM_DT = 0.005  # the sim layer's default step (SimConfig.timestep)


def _stand_cmd() -> np.ndarray:
    c = np.zeros(15)
    c[3] = H
    return c


def _stand(r: Rollout, n: int) -> None:
    for _ in range(n):
        r.tick(ExpertInput(_stand_cmd(), np.zeros(2)))
        if r.fallen:
            return


def _steps(r: Rollout, seq, T: float = 1.0) -> None:
    """Discrete steps: (side, x, y, z, yaw) in the stance-foot frame, phase 0 → 1 over T."""
    n = int(round(T / r.params.policy_dt))
    for side, *target in seq:
        c = _stand_cmd()
        c[FOOT[side]] = target
        for i in range(n):
            ph = np.zeros(2)
            ph[0 if side == "left" else 1] = i / n
            r.tick(ExpertInput(c, ph, phase_rate=1.0 / T))
            if r.fallen:
                return


# --------------------------------------------------------------------------- pieces


def test_predictive_pd_target_averages_to_tau():
    """Held q_target: the PD torque averaged along q(t) = q + q̇t + q̈t²/2 equals τ."""
    rng = np.random.default_rng(0)
    q, qd, qdd, tau = rng.normal(size=(4, 5))
    kp, kd, dt = np.full(5, 300.0), np.full(5, 6.0), 0.02
    qt = predictive_pd_target(q, qd, qdd, tau, kp, kd, dt)
    ts = np.linspace(0.0, dt, 2001)
    path = q + qd * ts[:, None] + 0.5 * qdd * ts[:, None] ** 2
    vel = qd + qdd * ts[:, None]
    torque = kp * (qt - path) - kd * vel
    np.testing.assert_allclose(np.trapezoid(torque, ts, axis=0) / dt, tau, atol=1e-6)


def test_dcm_reference_satisfies_lipm():
    """ξ_ref of a piecewise-linear ZMP plan obeys ξ̇ = ω(ξ − p) and ends at rest."""
    w = 3.8
    segs = [ZmpSegment(0.3, np.array([0.0, 0.0]), np.array([0.0, 0.1])), ZmpSegment(0.4, np.array([0.0, 0.1]), np.array([0.0, 0.1])), ZmpSegment(1.0, np.array([0.1, 0.0]), np.array([0.1, 0.0]))]
    xi0, xid0, p0 = dcm_reference(segs, w)
    np.testing.assert_allclose(xid0, w * (xi0 - p0))
    # integrate forward from ξ0 and compare with the reference one segment later
    xi, dt = xi0.copy(), 1e-4
    for k in range(int(0.3 / dt)):
        p = segs[0].p0 + (segs[0].p1 - segs[0].p0) * (k * dt / 0.3)
        xi = xi + dt * w * (xi - p)
    xi1, _, _ = dcm_reference(segs[1:], w)
    np.testing.assert_allclose(xi, xi1, atol=2e-3)
    xr, _, _ = dcm_reference([ZmpSegment(1.0, np.ones(2), np.ones(2))], w)
    np.testing.assert_allclose(xr, np.ones(2))


def test_swing_reference_endpoints_and_apex():
    plan = SwingPlan("left", np.array([0.0, 0.1, 0.0]), 0.0, np.array([0.3, 0.1, 0.1]), 0.2, 0.08, (0.0, 0.9))
    a, b = plan.ref(0.0, 2.5), plan.ref(1.0, 2.5)
    np.testing.assert_allclose(a.pos, plan.start)
    np.testing.assert_allclose(b.pos, plan.target, atol=1e-12)
    np.testing.assert_allclose(a.vel, 0.0, atol=1e-12)
    np.testing.assert_allclose(b.vel, 0.0, atol=1e-12)
    assert b.yaw == pytest.approx(0.2)
    mid = plan.ref(0.5, 2.5)
    assert mid.pos[2] == pytest.approx(0.05 + 0.08)  # eq. 11 at w = 0.5: mean height + h


def test_infer_mode():
    c = _stand_cmd()
    assert infer_mode(ExpertInput(c, np.zeros(2))) == "stand"
    assert infer_mode(ExpertInput(c, np.array([0.1, 0.6]))) == "walk"
    c2 = c.copy()
    c2[FOOT["right"]] = [0.2, -0.2, 0.0, 0.0]
    assert infer_mode(ExpertInput(c2, np.array([0.0, 0.1]))) == "step"
    with pytest.raises(ValueError, match="command"):
        ExpertInput(np.zeros(14), np.zeros(2))


def test_double_support_transfer_time_is_the_lipm_bound():
    """The shortest transfer along an axis: the CoP held at the soles' far edge (less the margin),
    |ξ − b| grows as e^{ωt}; an edge that is not behind ξ cannot drive it (inf)."""
    from strider_plan.experts.dcm import DcmParams, DcmPlanner

    half = np.array([[dx, dy] for dx in (-0.05, 0.12) for dy in (-0.03, 0.03)])
    centres = {"left": np.array([0.0, 0.1]), "right": np.array([0.3, -0.1])}
    points = np.vstack([np.c_[centres[s] + half, np.zeros(4)] for s in ("left", "right")])
    params = DcmParams()
    dcm = DcmPlanner(params, None, None, CFG.feet.sole, CFG.step_model)
    m, omega = params.ds_cop_margin, 3.5
    xi_a, xi_e = np.array([0.05, 0.08]), np.array([0.33, -0.1])
    t = dcm.transfer_time(xi_a, xi_e, 0.0, omega, points)
    lo = np.array([-0.05 + m, -0.13 + m])  # the CoP edges behind the motion: the rear one (x) ...
    hi = np.array([0.42 - m, 0.13 - m])  # ... and the left one (y)
    t_x = np.log((xi_e[0] - lo[0]) / (xi_a[0] - lo[0])) / omega
    t_y = np.log((hi[1] - xi_e[1]) / (hi[1] - xi_a[1])) / omega
    assert t == pytest.approx(max(t_x, t_y))
    outside = np.array([0.05, 0.125])  # beyond the left edge (less the margin): cannot move right
    assert dcm.transfer_time(outside, xi_e, 0.0, omega, points) == np.inf


# --------------------------------------------------------------------------- rollouts


@pytest.fixture(scope="module")
def flat_model():
    return build_world(CFG, timestep=SIM_DT)


@pytest.mark.parametrize("force", [(100.0, 0.0, 0.0), (0.0, -100.0, 0.0)])
def test_stand_survives_push(flat_model, force):
    r = Rollout(CFG, flat_model)
    _stand(r, 25)
    com0 = r.data.subtree_com[1].copy()
    r.push(np.array(force), 0.1)
    dev = 0.0
    for _ in range(75):
        _stand(r, 1)
        dev = max(dev, float(np.linalg.norm(r.data.subtree_com[1][:2] - com0[:2])))
    assert not r.fallen
    assert dev < 0.10  # peak CoM excursion (m)
    assert np.linalg.norm(r.data.subtree_com[1][:2] - com0[:2]) < 0.02  # recovered


def test_flat_steps_touchdown_error(flat_model):
    r = Rollout(CFG, flat_model)
    _stand(r, 10)
    _steps(r, [("left", 0.25, 0.22, 0.0, 0.0), ("right", 0.25, -0.22, 0.0, 0.0), ("left", 0.25, 0.22, 0.0, 0.1), ("right", 0.0, -0.22, 0.0, 0.0)])
    _stand(r, 10)
    assert not r.fallen
    assert len(r.touchdowns) == 4
    assert max(td.e2d for td in r.touchdowns) < 0.010


def test_step_up(flat_model):
    terrain = make_terrain([{"type": "box", "center": [0.75, 0.0], "size": [0.9, 1.2], "height": 0.10}], resolution=0.02)
    r = Rollout(CFG, build_world(CFG, terrain, timestep=SIM_DT))
    _stand(r, 10)
    _steps(r, [("left", 0.35, 0.24, 0.10, 0.0), ("right", 0.0, -0.24, 0.0, 0.0)])
    _stand(r, 25)
    assert not r.fallen
    assert len(r.touchdowns) == 2
    assert max(td.e3d for td in r.touchdowns) < 0.015
    assert min(r.expert.feet[s].pos[2] for s in ("left", "right")) > 0.09  # both feet up


def _step_down(height: float, stand_after: int) -> Rollout:
    """From a box `height` high, the left foot 0.30 m ahead onto the ground, the right foot
    0.10 m ahead of it, then `stand_after` standing ticks."""
    terrain = make_terrain([{"type": "box", "center": [-0.2, 0.0], "size": [0.8, 1.2], "height": height}], resolution=0.02)
    r = Rollout(CFG, build_world(CFG, terrain, timestep=SIM_DT), ground_z=height)
    _stand(r, 10)
    _steps(r, [("left", 0.30, 0.24, -height, 0.0), ("right", 0.10, -0.24, 0.0, 0.0)])
    _stand(r, stand_after)
    return r


def test_step_down(flat_model):
    r = _step_down(0.10, 25)
    assert not r.fallen
    assert len(r.touchdowns) == 2
    assert max(td.e3d for td in r.touchdowns) < 0.015
    assert max(r.expert.feet[s].pos[2] for s in ("left", "right")) < 0.01  # both feet down


def test_short_walk(flat_model):
    r = Rollout(CFG, flat_model)
    _stand(r, 10)
    period, v = 0.8, 0.3
    x0 = r.pelvis[0]
    n = int(3.2 / 0.02)
    for i in range(n):
        c = _stand_cmd()
        c[0] = v
        phl = (i * 0.02 / period) % 1.0
        r.tick(ExpertInput(c, np.array([phl, (phl + 0.5) % 1.0]), phase_rate=1.0 / period))
        assert not r.fallen, f"fell at t = {i * 0.02:.2f} s"
    _stand(r, 50)
    assert not r.fallen
    assert len(r.touchdowns) >= 6
    dist = r.pelvis[0] - x0
    assert 0.6 * v * 3.2 < dist < 1.5 * v * 3.2


def test_expert_resolves_as_policy():
    from strider_plan.sim.registry import resolve_policy

    lower = resolve_policy("expert", "lower", CFG)
    upper = resolve_policy("expert", "upper", CFG)
    assert lower.bound.n_action == len(CFG.lower_joints)
    assert upper.bound.n_action == len(CFG.upper_joints)


# --------------------------------------------------------------------------- scenarios (slow)

SCENARIOS = __import__("pathlib").Path(__file__).resolve().parents[1] / "scenarios"


@pytest.mark.slow
def test_bullet_dodge_scenario_expert():
    """Stepping stones with arm swings: no fall, wrist position MAE ≤ 2.5 cm (issue target)."""
    from strider_plan.sim.runner import RunOptions, run

    res = run(SCENARIOS / "bullet_dodge.yaml", RunOptions(lower="expert", upper="expert", progress=False))
    s = res.report["summary"]
    print("bullet_dodge summary", s)
    assert not res.report["fell"], res.report["fall_reason"]
    assert s["wrist_pos_mae_cm"] <= 2.5


@pytest.mark.slow
def test_flat_walk_scenario_expert():
    """strider-plan run scenarios/flat_walk.yaml --lower expert --upper expert: no fall."""
    from strider_plan.sim.runner import RunOptions, run

    res = run(SCENARIOS / "flat_walk.yaml", RunOptions(lower="expert", upper="expert", progress=False))
    print("flat_walk summary", res.report["summary"])
    assert not res.report["fell"], res.report["fall_reason"]


@pytest.mark.slow
def test_stepping_stones_scenario_expert():
    """Stepping stones: no fall, at least 8 steps, mean e_2D ≤ 10 mm and e_3D ≤ 15 mm (issue targets)."""
    from strider_plan.sim.runner import RunOptions, run

    res = run(SCENARIOS / "stepping_stones.yaml", RunOptions(lower="expert", upper="expert", progress=False))
    s = res.report["summary"]
    print("stepping_stones summary", s, "fell", res.report["fell"])
    assert s["steps_touched"] >= 8
    assert s["e2d_mm_mean"] <= 10.0
    assert s["e3d_mm_mean"] <= 15.0
    assert not res.report["fell"], res.report["fall_reason"]


@pytest.mark.slow
def test_stairs_box_scenario_expert():
    """stairs_box: reach stance, box picked up, 0.12 m stairs climbed with it, gap crossed; no fall."""
    from strider_plan.sim.runner import RunOptions, run

    res = run(SCENARIOS / "stairs_box.yaml", RunOptions(lower="expert", upper="expert", progress=False))
    s = res.report["summary"]
    print("stairs_box summary", s, "fell", res.report["fell"])
    assert not res.report["fell"], res.report["fall_reason"]
    assert s["steps_touched"] == s["steps_commanded"] >= 15  # the reach's stance steps and the plan over the course
    assert res.pelvis[-1, 0] > 4.0  # ends on the far platform (goal x 4.3)
    assert s["e3d_mm_mean"] <= 15.0


@pytest.mark.slow
def test_trash_pedal_scenario_expert():
    """trash_pedal: pick the bottle up, walk to the bin, step onto the pedal (a walk stopped at
    x 2.4 put a toe on the pedal's edge and that step landed 23 cm off), put it in; no fall."""
    from strider_plan.sim.runner import RunOptions, run

    res = run(SCENARIOS / "trash_pedal.yaml", RunOptions(lower="expert", upper="expert", progress=False))
    s = res.report["summary"]
    print("trash_pedal summary", s, "fell", res.report["fell"])
    assert not res.report["fell"], res.report["fall_reason"]
    assert s["steps_touched"] == s["steps_commanded"] >= 3
    assert s["e3d_mm_mean"] <= 15.0


def test_external_load_estimate(flat_model):
    """A carried weight (foot forces short of m g) is estimated and applied at the holding hands;
    a steady horizontal force only while standing."""
    from strider_plan.experts.locomotion import LocomotionExpert

    ex = LocomotionExpert(CFG, flat_model)
    d = mujoco.MjData(flat_model)
    mujoco.mj_forward(flat_model, d)
    ex.qp.update(d.qpos, d.qvel)
    ex.qp.com()
    w = ex.qp.mass * ex.gravity
    load = np.array([-20.0, 0.0, -14.7])  # weight of a 1.5 kg box, plus a 20 N push backward
    feet = np.array([[0.0, 0.0, 0.5 * w], [0.0, 0.0, 0.5 * w]]) - 0.5 * load  # static: Σf = m g − F
    ex.holding = ("left", "right")
    for k in range(40):
        f_hand, f_xy = ex.load.update(0.02 * k, np.zeros(3), feet, "stand", holding=True, known_payload=False)
    np.testing.assert_allclose(ex.load.f_ext, load, atol=0.5)
    assert f_hand == pytest.approx(-14.7, abs=0.5)
    np.testing.assert_allclose(f_xy, load[:2], atol=0.5)
    qfrc = ex.load.generalized_force(ex.qp, ex.holding, f_hand, f_xy)
    # the generalized force on the floating base carries the whole load
    np.testing.assert_allclose(qfrc[:3], load, atol=0.5)
    f_hand, f_xy = ex.load.update(0.82, np.zeros(3), feet, "step", holding=False, known_payload=False)
    assert f_hand is None and f_xy is None


def test_step_down_012_then_stand(flat_model):
    """0.12 m step down, the trailing foot 0.10 m ahead, then 2 s standing (it used to sink and fall)."""
    r = _step_down(0.12, 100)
    assert not r.fallen
    assert len(r.touchdowns) == 2
    assert max(td.e3d for td in r.touchdowns) < 0.015
    assert abs(r.pelvis[2] - H) < 0.03  # standing at the nominal height on the lower level


def test_unlabelled_ticks_advance_the_same_state(flat_model):
    """An expert that solves the QP on every third tick only (``solve=False`` on the others) gives the
    labels of one that solves on every tick, to the bit, on the ticks it labels."""
    from strider_plan.experts.locomotion import LocomotionExpert

    r = Rollout(CFG, flat_model)
    shadow = LocomotionExpert(CFG, flat_model)
    act = r.expert.act
    labelled = []

    def both(inp, data):
        k = len(labelled)
        q = shadow.act_state(inp, float(data.time), data.qpos, data.qvel, r.expert.foot_contact_force(data), solve=k % 3 == 0)
        out = act(inp, data)
        labelled.append(q is None or np.array_equal(q, out))
        return out

    r.expert.act = both
    _stand(r, 10)
    _steps(r, [("left", 0.25, 0.22, 0.0, 0.0), ("right", 0.25, -0.22, 0.0, 0.0)])
    assert not r.fallen and len(r.touchdowns) == 2
    assert all(labelled) and len(labelled) == 110


def test_swing_orientation_starts_at_the_lift_off_tilt_and_levels_by_touch_down():
    from strider_plan.experts.swing import ActiveSwing, SwingParams, SwingPlanner

    cfg = load_robot_config("g1")
    planner = SwingPlanner(SwingParams(), cfg.step_model, 0.02, 0.18)
    plan = SwingPlan("left", np.array([0.0, 0.1, 0.0]), 0.0, np.array([0.3, 0.1, 0.0]), 0.0, 0.08)
    tilt = np.array([0.05, -0.12, 0.0])
    sw = ActiveSwing(plan, 0.0, 0.4, "step", start_tilt=tilt)
    a, mid, b = planner.reference(sw, 0.0), planner.reference(sw, 0.5), planner.reference(sw, 1.0)
    np.testing.assert_allclose(a.tilt, tilt)
    np.testing.assert_allclose(a.tilt_rate, 0.0)
    np.testing.assert_allclose(mid.tilt, 0.5 * tilt)
    np.testing.assert_allclose(mid.tilt_rate, -1.5 / 0.4 * tilt)  # d/dt of (1 − w(s)) at s = 0.5
    np.testing.assert_allclose(b.tilt, 0.0, atol=1e-12)
    flat = planner.reference(ActiveSwing(plan, 0.0, 0.4, "step"), 0.0)
    np.testing.assert_allclose(flat.tilt, 0.0)  # no lift-off tilt known: level from the start


def test_walking_com_task_outweighs_the_orientations_while_the_zmp_command_is_off_the_soles(flat_model):
    """The hip strategy: walking, a commanded ZMP outside the stance soles by more than the margin
    multiplies the CoM task's weight; inside, or in another mode, it keeps its weight."""
    from strider_plan.experts.locomotion import LocomotionExpert

    ex = LocomotionExpert(CFG, flat_model)
    d = mujoco.MjData(flat_model)
    mujoco.mj_forward(flat_model, d)
    cmd = np.zeros(15)
    cmd[3] = H
    inp = ExpertInput(cmd, np.zeros(2))
    ex.act(inp, d)  # the feet and the height reference from a standing tick
    tp = ex.p.tasks
    both = {"left": True, "right": True}
    mid = 0.5 * (ex.feet["left"].pos[:2] + ex.feet["right"].pos[:2])
    assert ex.tasks.zmp_outside("walk", mid, both) == 0.0
    far = mid + np.array([0.0, 0.5])
    assert ex.tasks.zmp_outside("walk", far, both) > 0.3
    assert ex.tasks.zmp_outside("step", far, both) == 0.0

    def com_weight(mode, outside):
        tasks = ex.tasks.build(inp, mode, np.zeros(2), 0.0, None, None, None, outside)
        return next(t.weight for t in tasks if t.name == "com_xy")

    w = tp.weights.com_xy
    assert com_weight("walk", 0.0) == w
    assert com_weight("walk", tp.zmp_outside_margin + 0.01) == w * tp.weights.com_xy_outside_gain
    assert com_weight("stand", 1.0) == w
