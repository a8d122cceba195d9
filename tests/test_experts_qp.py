"""The whole-body QP with the torques eliminated: its solution satisfies the full rigid-body
dynamics (all nv rows, MuJoCo's M and bias), the torque bounds and the contact model."""

import mujoco
import numpy as np
import pytest

from strider_plan.experts.wbc import QpParams, WholeBodyQP
from strider_plan.robots import build_mjmodel, load_robot_config
from strider_plan.robots.config import SIDES
from strider_plan.robots.mujoco_model import mj_qpos_from_q0

CFG = load_robot_config("g1")


@pytest.fixture(scope="module")
def qp() -> WholeBodyQP:
    model = build_mjmodel(CFG)
    qp = WholeBodyQP(CFG, model, QpParams())
    rng = np.random.default_rng(3)
    qpos = mj_qpos_from_q0(CFG, model)
    qvel = np.zeros(model.nv)
    qvel[6:] = rng.uniform(-0.3, 0.3, model.nv - 6)  # bias forces with velocity terms
    qp.update(qpos, qvel)
    return qp


def _contact_jacobian(qp: WholeBodyQP) -> np.ndarray:
    rows = []
    for side in SIDES:
        fs = qp.site(f"{side}_foot")
        for p in qp.contact_pts:
            r = fs.rot @ p
            rows.append(fs.J[:3] - np.cross(r, fs.J[3:].T).T)
    return np.vstack(rows)


@pytest.mark.parametrize("stance", [{"left": True, "right": True}, {"left": True, "right": False}])
def test_solution_satisfies_full_dynamics_and_bounds(qp: WholeBodyQP, stance: dict[str, bool]) -> None:
    _com, _ = qp.com()  # computes the CoM terms the tasks read
    pel = qp.body_frame(CFG.base.link)
    tasks = [qp.com_xy_task(np.array([0.5, -0.3]), 30.0), qp.qdd_task("pelvis_z", pel.J[2:3], pel.dJqd[2:3], np.array([1.0]), 10.0), qp.joint_task("posture", np.arange(CFG.nj), -0.5 * qp.qd, 0.05)]
    sol = qp.solve(stance, tasks)
    M = np.zeros((qp.nv, qp.nv))
    mujoco.mj_fullM(qp.model, qp.data, M)
    tau_full = np.zeros(qp.nv)
    tau_full[qp.dof] = sol.tau
    f = sol.forces.reshape(-1)
    residual = M @ sol.qdd + qp.data.qfrc_bias - tau_full - _contact_jacobian(qp).T @ f
    assert np.abs(residual).max() < 1e-6 * max(1.0, np.abs(qp.data.qfrc_bias).max())
    assert np.all(np.abs(sol.tau) <= qp.tau_max + 1e-6)
    for i, side in enumerate(SIDES):
        F = sol.forces[i]
        if not stance[side]:
            assert np.abs(F).max() < 1e-9
            continue
        n = qp.site(f"{side}_foot").rot[:, 2]
        fn = F @ n
        assert np.all(fn >= qp.p.fz_min - 1e-6)
        ft = np.linalg.norm(F - np.outer(fn, n), axis=1)
        assert np.all(ft <= np.sqrt(2.0) * qp.p.mu * fn + 1e-6)  # inside the 4-sided pyramid
    # the stance feet do not accelerate (contact equality, up to the drift term)
    for side in SIDES:
        if stance[side]:
            fs = qp.site(f"{side}_foot")
            acc = fs.J @ sol.qdd + fs.dJqd
            assert np.allclose(acc, -qp.p.contact_kd * fs.vel, atol=1e-6)


def test_backends_agree(qp: WholeBodyQP) -> None:
    """The same QP through qpsolvers' DAQP (the default) and OSQP: the same optimum."""
    from strider_plan.experts.wbc import solve_problem

    pel = qp.body_frame(CFG.base.link)
    qp.com()
    tasks = [qp.com_xy_task(np.array([0.5, -0.3]), 30.0), qp.qdd_task("pelvis_z", pel.J[2:3], pel.dJqd[2:3], np.array([1.0]), 10.0), qp.joint_task("posture", np.arange(CFG.nj), -0.5 * qp.qd, 0.05)]
    qp.recorded = []
    ref = qp.solve({"left": True, "right": True}, tasks)
    problem, qp.recorded = qp.recorded[0], None
    x = solve_problem(problem, "osqp")
    assert x is not None
    np.testing.assert_allclose(x[: qp.nv], ref.qdd, atol=1e-2)
    # the split over a sole's four points is weakly determined (a 1e-7 regulariser): compare each foot's total
    np.testing.assert_allclose(x[qp.nv :].reshape(2, -1, 3).sum(axis=1), ref.forces.sum(axis=1), atol=5.0)  # OSQP at 1e-6 tolerances
    with pytest.raises(ValueError, match=r"QpParams\.solver"):
        QpParams(solver="cplex")


def test_joint_limit_bounds_stop_the_motion_but_never_force_a_return(qp: WholeBodyQP) -> None:
    """A swing leg that lifts with a joint inside the limit margin: the q̈ bound asks at most
    that the motion toward the limit stops within the horizon."""
    j = CFG.joints.index("left_ankle_pitch_joint")
    idx = np.array([j])
    adr, dof = qp.qadr[j], qp.dof[j]
    qpos0, qvel0 = qp.data.qpos.copy(), qp.data.qvel.copy()
    Th = qp.p.limit_horizon
    try:
        for qd, expected in ((0.0, 0.0), (-0.5, 0.5 / Th)):
            qp.data.qpos[adr] = qp.q_lo[j] - 0.02  # 2 cm inside the margin, at rest or moving on
            qp.data.qvel[dof] = qd
            lb, ub = qp._bounds({"left": True, "right": True}, idx)
            assert lb[dof] == pytest.approx(expected)
            assert ub[dof] > 100.0
        qp.data.qpos[adr] = 0.5 * (qp.q_lo[j] + qp.q_hi[j])  # mid-range: far from either bound
        qp.data.qvel[dof] = 0.0
        lb, ub = qp._bounds({"left": True, "right": True}, idx)
        assert lb[dof] < -100.0 < 100.0 < ub[dof]
    finally:
        qp.data.qpos[:], qp.data.qvel[:] = qpos0, qvel0


@pytest.mark.parametrize("stance", [{"left": True, "right": True}, {"left": True, "right": False}])
def test_total_vertical_force_cap(qp: WholeBodyQP, stance: dict[str, bool]) -> None:
    """``fz_total_max`` bounds the stance feet's summed world-z force: a pelvis task asking for
    a 10 m/s² rise gets about 2 body weights uncapped, at most the cap with it."""
    qp.com()
    pel = qp.body_frame(CFG.base.link)
    tasks = [qp.qdd_task("pelvis_z", pel.J[2:3], pel.dJqd[2:3], np.array([10.0]), 100.0), qp.joint_task("posture", np.arange(CFG.nj), -0.5 * qp.qd, 0.05)]
    weight = qp.mass * float(np.linalg.norm(qp.gravity))
    free = qp.solve(stance, tasks).forces[..., 2].sum()
    capped = qp.solve(stance, tasks, fz_total_max=1.3 * weight).forces[..., 2].sum()
    assert free > 1.6 * weight
    assert capped <= 1.3 * weight + 1e-6
    assert capped > 1.2 * weight  # the cap binds, it does not zero the support
