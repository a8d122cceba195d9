"""Stage 6 of the tick: the whole-body inverse-dynamics QP on MuJoCo's own dynamics (``mj_fullM``, ``qfrc_bias``, Jacobians).

Variables ``x = [q̈ (nv), f (3 per sole contact point, 4 per foot)]``; the joint torques are
eliminated through the actuated rows of the dynamics, ``τ = (M q̈ + h − Σ J_iᵀ f_i)[joints]``:

* equality: the floating base's rows of ``M q̈ + h = Sᵀ τ + Σ J_iᵀ f_i`` and, for each stance foot,
  ``J q̈ + J̇ q̇ = −k J q̇`` (6-D, foot site);
* inequality: 4-sided friction pyramids of coefficient μ in the foot frame, a minimum normal force,
  two-sided torque bounds on the affine ``τ(x)``; forces of feet not in contact are bounded to zero;
* cost: weighted least-squares tasks (:class:`Task`) plus small regularisers (on q̈, f and τ(x)).

Solved through qpsolvers (``QpParams.solver``: DAQP, a dense dual active set, by default; OSQP or
ProxQP): 59 variables and 18–30 equality rows instead of 88 and 47–59 with τ as variables (the same
optimum). The state comes from a private
``MjData`` (``mj_forward`` on the copied ``qpos``/``qvel``), so the caller's data is never modified.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import mujoco
import numpy as np
import qpsolvers

from strider_plan.robots.config import SIDES, RobotConfig
from strider_plan.robots.mujoco_model import mj_actuator_ids, mj_dof_adr, mj_joint_qpos_adr

from .geometry import as_index

__all__ = ["QpParams", "QP_SOLVERS", "solve_problem", "Task", "FrameState", "WbcSolution", "WholeBodyQP", "QPFailure", "skew"]


@dataclass(frozen=True)
class QpParams:
    """Contact model, limits and regularisers of the QP."""

    mu: float = 0.7  #: friction coefficient of the 4-sided pyramids (below the sim's 1.0)
    fz_min: float = 2.0  #: minimum normal force per contact point in contact (N)
    contact_kd: float = 20.0  #: contact constraint J q̈ + J̇ q̇ = −contact_kd J q̇ (1/s), removes drift
    torque_margin: float = 0.95  #: fraction of the URDF effort the QP may use
    limit_margin: float = 0.05  #: joint-range margin (rad) kept by the q̈ bounds of unconstrained joints
    limit_margin_frac: float = 0.05  #: ... at most this fraction of the joint's range
    limit_horizon: float = 0.08  #: look-ahead (s) of those bounds: q + q̇T + q̈T²/2 inside the range
    reg_qdd: float = 1e-5  #: q̈ regulariser
    reg_force: float = 1e-7  #: contact-force regulariser (N⁻²)
    reg_tau: float = 1e-6  #: torque regulariser (N⁻² m⁻²)
    solver: str = "daqp"  #: qpsolvers backend, one of QP_SOLVERS

    def __post_init__(self) -> None:
        if self.solver not in QP_SOLVERS:
            raise ValueError(f"QpParams.solver: expected one of {', '.join(QP_SOLVERS)}, got {self.solver!r}")


#: The QP backends the expert may use (qpsolvers names) and the settings each is called with: the
#: iterative ones are run to tolerances near DAQP's exact active-set solution.
QP_SOLVERS: dict[str, dict] = {
    "daqp": {},
    "osqp": {"eps_abs": 1e-6, "eps_rel": 1e-6, "max_iter": 20000, "polishing": True},
    "proxqp": {"eps_abs": 1e-6, "eps_rel": 0.0, "max_iter": 10000, "backend": "dense"},
}


def solve_problem(problem: qpsolvers.Problem, solver: str) -> np.ndarray | None:
    """The QP's solution by ``solver`` (a :data:`QP_SOLVERS` name); ``None`` when it finds none."""
    sol = qpsolvers.solve_problem(problem, solver=solver, **QP_SOLVERS[solver])
    if not sol.found or sol.x is None or not np.logical_and.reduce(np.isfinite(sol.x)):
        return None
    return sol.x


class QPFailure(RuntimeError):
    """The QP had no solution (infeasible or numerical failure)."""


#: entries (row-major) of a cross-product matrix, the component of v each takes and its sign
_SKEW_AT, _SKEW_FROM, _SKEW_SIGN = np.array([1, 2, 3, 5, 6, 7]), np.array([2, 1, 2, 0, 1, 0]), np.array([-1.0, 1.0, 1.0, -1.0, -1.0, 1.0])


def skew(v: np.ndarray) -> np.ndarray:
    """Cross-product matrices ``(..., 3, 3)`` of vectors ``(..., 3)``."""
    v = np.asarray(v, dtype=float)
    out = np.zeros(v.shape[:-1] + (9,))
    out[..., _SKEW_AT] = v[..., _SKEW_FROM] * _SKEW_SIGN
    return out.reshape(v.shape[:-1] + (3, 3))


@dataclass
class Task:
    """``w ‖A x[cols] − b‖²`` over the QP variables ``x`` (``cols``: a slice or index array).

    ``diag``: ``A`` is the identity on ``cols`` (joint-space tasks), ``A`` is then ignored.
    ``gram``: ``AᵀA`` when it is known already (a constant ``A``), else computed by the solve.
    """

    name: str
    A: np.ndarray | None
    b: np.ndarray
    weight: float
    cols: slice | np.ndarray = field(default_factory=lambda: slice(None))
    diag: bool = False
    gram: np.ndarray | None = None

    def residual(self, x: np.ndarray) -> np.ndarray:
        xs = x[self.cols]
        return (xs if self.diag else self.A @ xs) - self.b


@dataclass
class FrameState:
    """A site's pose, 6-D velocity (linear, angular; world) and Jacobian/drift (``J̇ q̇``)."""

    pos: np.ndarray
    rot: np.ndarray
    vel: np.ndarray
    J: np.ndarray
    dJqd: np.ndarray


@dataclass
class WbcSolution:
    qdd: np.ndarray  #: generalized accelerations (nv)
    forces: np.ndarray  #: (2, 4, 3) contact forces, world frame, [left, right]
    tau: np.ndarray  #: joint torques in ``cfg.joints`` order
    qdd_joints: np.ndarray  #: q̈ of the joints in ``cfg.joints`` order
    residuals: dict[str, float] | None = None  #: ‖A x − b‖ per task (with ``diagnostics``)


class WholeBodyQP:
    """The QP and the per-tick model quantities it needs."""

    def __init__(self, cfg: RobotConfig, model: mujoco.MjModel, params: QpParams = QpParams()) -> None:
        self.cfg, self.model, self.p = cfg, model, params
        self.data = mujoco.MjData(model)
        self.nv, self.nj = model.nv, cfg.nj
        self.dof = mj_dof_adr(cfg, model)
        self.qadr = mj_joint_qpos_adr(cfg, model)
        act = mj_actuator_ids(cfg, model)
        fr = model.actuator_forcerange[act, 1].copy()
        fr[~(model.actuator_forcelimited[act] > 0)] = 1e4
        self.tau_max = params.torque_margin * fr
        self.foot_site = {s: model.site(f"{s}_foot").id for s in SIDES}
        self.contact_pts = np.asarray(cfg.feet.sole.contact_points, dtype=float)  # (4, 3) foot frame
        self.npts = len(self.contact_pts)
        self.nf = 2 * self.npts * 3
        self.nx = self.nv + self.nf  #: QP variables: q̈ and the contact forces (τ is eliminated)
        self._base_dof = np.setdiff1d(np.arange(self.nv), self.dof)  #: floating-base dofs (unactuated rows)
        self.mass = float(model.body_subtreemass[1])
        self.gravity = np.asarray(model.opt.gravity, dtype=float).copy()  #: (3,) world gravity acceleration
        self._M = np.zeros((self.nv, self.nv))
        self._jcom = np.zeros((3, self.nv))
        self.frames: dict[str, FrameState] = {}
        # (row, column) of each entry of the block-diagonal friction rows: 5 × 3 per contact point,
        # and the entry of a foot's (5, 3) pyramid each takes
        self._blk_r = np.repeat(np.arange(5 * self.npts), 3)
        self._blk_c = np.tile(np.tile(np.arange(3), 5), self.npts) + np.repeat(3 * np.arange(self.npts), 15)
        self._blk_src = np.tile(np.arange(15), self.npts)
        self._h_friction = np.tile([0.0, 0.0, 0.0, 0.0, -params.fz_min], self.npts)  #: bounds of a stance foot's friction rows
        self._tangent_sign = np.array([1.0, -1.0, 1.0, -1.0])[:, None]  #: ±t1, ±t2: the pyramid's four sides
        self._reg_diag = np.concatenate([np.full(self.nv, params.reg_qdd), np.full(self.nf, params.reg_force)])
        # joint and floating-base dofs as slices where they are contiguous (the same entries, views)
        self._dof_ix, self._base_ix, self._qadr_ix = as_index(self.dof), as_index(self._base_dof), as_index(self.qadr)
        self._site_ids: dict[str, tuple[int, int]] = {}  #: site name → (site id, body id)
        self._body_ids: dict[str, int] = {}  #: body name → id
        self._row_weights: dict[tuple[tuple[float, int], ...], np.ndarray] = {}  #: √w per row of the stacked q̈ tasks, by (weight, rows) of each
        self._lb0, self._ub0 = np.full(self.nx, -1e6), np.full(self.nx, 1e6)  #: the bounds of a free variable
        self._com_xy_A = np.zeros((2, self.nf))  #: the horizontal CoM acceleration of the contact forces (constant)
        self._com_xy_A[0, 0::3] = 1.0 / self.mass
        self._com_xy_A[1, 1::3] = 1.0 / self.mass
        self._com_xy_gram = self._com_xy_A.T @ self._com_xy_A
        self.diagnostics = False  #: record per-task residuals in each solution
        self.recorded: list[qpsolvers.Problem] | None = None  #: a list: every solved problem is appended (the solver comparison)
        jr = model.jnt_range[[model.joint(j).id for j in cfg.joints]]
        margin = np.minimum(params.limit_margin, params.limit_margin_frac * (jr[:, 1] - jr[:, 0]))
        self.q_lo, self.q_hi = jr[:, 0] + margin, jr[:, 1] - margin

    # ---------------------------------------------------------------- state

    def update(self, qpos: np.ndarray, qvel: np.ndarray) -> None:
        """Recompute dynamics and frame quantities at (qpos, qvel): the stages of ``mj_forward``
        whose results the QP reads (kinematics, CoM frames and Jacobian rows, joint-space inertia,
        velocities, bias forces), the same values at about half its cost (no collision,
        constraints, actuation or acceleration)."""
        m, d = self.model, self.data
        d.qpos[:] = qpos
        d.qvel[:] = qvel
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        mujoco.mj_makeM(m, d)
        mujoco.mj_comVel(m, d)
        mujoco.mj_rne(m, d, 0, d.qfrc_bias)
        mujoco.mj_fullM(m, d, self._M)
        self.h = d.qfrc_bias.copy()
        self.frames = {}

    @property
    def q(self) -> np.ndarray:
        return self.data.qpos[self._qadr_ix].copy()

    @property
    def qd(self) -> np.ndarray:
        return self.data.qvel[self._dof_ix].copy()

    def com(self) -> tuple[np.ndarray, np.ndarray]:
        """Whole-body CoM position and velocity (world)."""
        mujoco.mj_jacSubtreeCom(self.model, self.data, self._jcom, 1)
        return self.data.subtree_com[1].copy(), self._jcom @ self.data.qvel

    def com_jacobian(self) -> np.ndarray:
        """CoM Jacobian (3, nv) at the last :meth:`com` call."""
        return self._jcom

    def site(self, name: str) -> FrameState:
        """Cached :class:`FrameState` of a site."""
        fs = self.frames.get(name)
        if fs is None:
            self.prefetch(sites=(name,))
            fs = self.frames[name]
        return fs

    def body_frame(self, name: str) -> FrameState:
        """:class:`FrameState` of a body's origin (e.g. the pelvis)."""
        fs = self.frames.get("body:" + name)
        if fs is None:
            self.prefetch(bodies=(name,))
            fs = self.frames["body:" + name]
        return fs

    def prefetch(self, sites: tuple[str, ...] = (), bodies: tuple[str, ...] = ()) -> None:
        """Compute the :class:`FrameState` of several sites and body origins at once (cached until
        the next :meth:`update`): their Jacobians in one array, J q̇ and J̇ q̇ in one batched product
        (each frame's the same gemv as alone)."""
        m, d = self.model, self.data
        todo = [(name, *self._site_point(name)) for name in sites if name not in self.frames]
        todo += [("body:" + name, *self._body_point(name)) for name in bodies if "body:" + name not in self.frames]
        if not todo:
            return
        JJ = np.empty((2, len(todo), 6, self.nv))  # each frame's J and J̇ (row blocks: contiguous)
        for k, (_, pos, _, body) in enumerate(todo):
            mujoco.mj_jac(m, d, JJ[0, k, :3], JJ[0, k, 3:], pos, body)
            mujoco.mj_jacDot(m, d, JJ[1, k, :3], JJ[1, k, 3:], pos, body)
        V = JJ @ d.qvel
        for k, (key, pos, rot, _) in enumerate(todo):
            self.frames[key] = FrameState(pos, rot, V[0, k], JJ[0, k], V[1, k])

    def _site_point(self, name: str) -> tuple[np.ndarray, np.ndarray, int]:
        """A site's position, rotation (copies) and body id."""
        ids = self._site_ids.get(name)
        if ids is None:
            sid = self.model.site(name).id
            ids = self._site_ids[name] = (sid, int(self.model.site_bodyid[sid]))
        sid, body = ids
        return self.data.site_xpos[sid].copy(), self.data.site_xmat[sid].reshape(3, 3).copy(), body

    def _body_point(self, name: str) -> tuple[np.ndarray, np.ndarray, int]:
        """A body origin's position, rotation (copies) and id."""
        b = self._body_ids.get(name)
        if b is None:
            b = self._body_ids[name] = self.model.body(name).id
        return self.data.xpos[b].copy(), self.data.xmat[b].reshape(3, 3).copy(), b

    def contact_points_world(self, side: str) -> np.ndarray:
        fs = self.site(f"{side}_foot")
        return fs.pos + self.contact_pts @ fs.rot.T

    def support_points_world(self) -> np.ndarray:
        """Both soles' contact points (world, (2 · npts, 3), ``SIDES`` order: the QP's force order)."""
        return np.vstack([self.contact_points_world(side) for side in SIDES])

    # ---------------------------------------------------------------- task helpers

    def add_point_mass(self, J: np.ndarray, dJqd: np.ndarray, mass: float) -> None:
        """A point mass rigidly held at a frame (linear Jacobian ``J`` (3, nv), ``J̇ q̇`` (3,)) in this
        tick's dynamics: M += m JᵀJ, h += m Jᵀ (J̇ q̇ − g) (a known carried payload, privileged)."""
        self._M += mass * J.T @ J
        self.h += mass * J.T @ (np.asarray(dJqd, float) - self.gravity)

    def qdd_task(self, name: str, J: np.ndarray, dJqd: np.ndarray, a_des: np.ndarray, weight: float) -> Task:
        """``J q̈ + J̇ q̇ = a_des``."""
        return Task(name, J, np.asarray(a_des, float) - dJqd, weight, slice(0, self.nv))

    def com_xy_task(self, a_des_xy: np.ndarray, weight: float, f_ext_xy: np.ndarray | None = None) -> Task:
        """Horizontal CoM acceleration through Newton's law: (Σ f_xy + f_ext_xy) / m = a_des (exact);
        ``f_ext_xy``: a known horizontal external force (N) on the robot."""
        b = np.asarray(a_des_xy, float)
        if f_ext_xy is not None:
            b = b - np.asarray(f_ext_xy, float) / self.mass
        return Task("com_xy", self._com_xy_A, b, weight, slice(self.nv, self.nv + self.nf), gram=self._com_xy_gram)

    def joint_task(self, name: str, idx: np.ndarray, qdd_des: np.ndarray, weight: float) -> Task:
        """Joint accelerations (``cfg.joints`` indices ``idx``) toward ``qdd_des``."""
        return Task(name, None, np.asarray(qdd_des, float), weight, self.dof[idx], diag=True)

    # ---------------------------------------------------------------- solve

    def solve(
        self,
        stance: dict[str, bool],
        tasks: list[Task],
        limit_joints: np.ndarray | None = None,
        fz_max: dict[str, float] | None = None,
        qfrc_ext: np.ndarray | None = None,
        fz_total_max: float | None = None,
    ) -> WbcSolution:
        """Solve the QP for the given stance feet and tasks; :class:`QPFailure` if it fails.

        ``limit_joints`` (``cfg.joints`` indices) get q̈ bounds that keep them inside their range
        (less a margin) over ``limit_horizon``; pass only joints no contact constrains (swing leg,
        waist, arms), so the bounds never contradict the contact equalities. ``fz_max`` caps the
        total normal force (N) of a stance foot (load ramps at lift-off and touch-down);
        ``fz_total_max`` caps the vertical force (N, world z) of all stance feet together.
        ``qfrc_ext`` (nv): known generalized external force (``Jᵀ F`` of a carried load or a push).
        """
        nv, npts = self.nv, self.npts
        feet = [self.site(f"{side}_foot") for side in SIDES]
        R = np.array([fs.rot for fs in feet])  # (2, 3, 3) foot frames
        Jc = self._contact_jacobian(feet, R)
        rhs = -self.h if qfrc_ext is None else qfrc_ext - self.h  # M q̈ − Jᵀ f − Sᵀ τ = rhs
        # torques as an affine map of x: τ = T x + t0 (τ is eliminated: τ = (M q̈ + h − Jᵀ f − qfrc_ext)[joints])
        T = np.empty((self.nj, self.nx))
        T[:, :nv] = self._M[self._dof_ix]
        np.negative(Jc[:, self._dof_ix].T, out=T[:, nv:])
        t0 = -rhs[self._dof_ix]
        A_eq, b_eq = self._equalities(stance, feet, Jc, rhs)
        G, h = self._inequalities(stance, R, T, t0, fz_max, fz_total_max)
        lb, ub = self._bounds(stance, limit_joints)
        P, q = self._cost(tasks, T, t0)
        problem = qpsolvers.Problem(P, q, G, h, A_eq, b_eq, lb, ub)
        if self.recorded is not None:
            self.recorded.append(problem)
        x = solve_problem(problem, self.p.solver)
        if x is None:
            raise QPFailure(f"whole-body QP failed ({self.p.solver}; stance={stance}, tasks={[t.name for t in tasks]})")
        qdd = x[:nv]
        tau = T @ x + t0
        sol = WbcSolution(qdd, x[nv:].reshape(2, npts, 3), tau, qdd[self._dof_ix])
        if self.diagnostics:
            sol.residuals = {t.name: float(np.linalg.norm(t.residual(x))) for t in tasks}
        return sol

    def _contact_jacobian(self, feet: list[FrameState], R: np.ndarray) -> np.ndarray:
        """Jacobians (nf, nv) of the 4 sole points of each foot (``SIDES`` order, rotations ``R``), both feet batched."""
        J = np.array([fs.J for fs in feet])  # (2, 6, nv)
        r = self.contact_pts @ R.transpose(0, 2, 1)  # (2, 4, 3) point offsets from the foot sites, world
        Jp = J[:, None, :3, :] - skew(r) @ J[:, None, 3:, :]  # (2, 4, 3, nv)
        return Jp.reshape(self.nf, self.nv)

    def _equalities(self, stance: dict[str, bool], feet: list[FrameState], Jc: np.ndarray, rhs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The floating base's rows of the dynamics; each stance foot's 6-D contact."""
        nv, base = self.nv, self._base_ix
        n_base = len(self._base_dof)
        sides = [i for i, side in enumerate(SIDES) if stance[side]]
        A = np.zeros((n_base + 6 * len(sides), self.nx))
        A[:n_base, :nv] = self._M[base]
        np.negative(Jc[:, base].T, out=A[:n_base, nv:])
        b = [rhs[base]]
        for k, i in enumerate(sides):
            fs = feet[i]
            A[n_base + 6 * k : n_base + 6 * (k + 1), :nv] = fs.J
            b.append(-fs.dJqd - self.p.contact_kd * fs.vel)
        return A, np.concatenate(b)

    def _inequalities(self, stance: dict[str, bool], R: np.ndarray, T: np.ndarray, t0: np.ndarray, fz_max: dict[str, float] | None, fz_total_max: float | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Upper bounds ``G x ≤ h``: two-sided torque rows on T x, then per stance foot its friction
        pyramids and minimum normal force per contact point, and its load cap; last, the cap on the
        stance feet's total vertical force."""
        p, nv, nj, npts = self.p, self.nv, self.nj, self.npts
        sides = [i for i, side in enumerate(SIDES) if stance[side]]
        capped = [fz_max is not None and SIDES[i] in fz_max for i in sides]
        total = fz_total_max is not None and bool(sides)
        G = np.zeros((2 * nj + 5 * npts * len(sides) + sum(capped) + int(total), self.nx))
        G[:nj] = T
        np.negative(T, out=G[nj : 2 * nj])
        h = [self.tau_max - t0, self.tau_max + t0]
        # each foot's pyramid rows (5, 3): ±t1 − μ n, ±t2 − μ n (foot-frame tangents t1, t2, normal n), −n
        n = R[:, :, 2]
        rows = np.empty((2, 5, 3))
        rows[:, :4] = self._tangent_sign * R[:, :, [0, 0, 1, 1]].transpose(0, 2, 1) - (p.mu * n)[:, None, :]
        rows[:, 4] = -n
        row = 2 * nj
        for i, cap in zip(sides, capped):
            k0 = nv + 3 * npts * i
            G[row + self._blk_r, k0 + self._blk_c] = rows[i].ravel()[self._blk_src]  # block-diagonal, one block per point
            h.append(self._h_friction)
            row += 5 * npts
            if cap:
                G[row, k0 : k0 + 3 * npts].reshape(npts, 3)[:] = n[i]
                h.append(np.array([max(float(fz_max[SIDES[i]]), npts * p.fz_min)]))
                row += 1
        if total:
            for i in sides:
                G[row, nv + 3 * npts * i + 2 : nv + 3 * npts * (i + 1) : 3] = 1.0  # the world-z components
            h.append(np.array([max(float(fz_total_max), len(sides) * npts * p.fz_min)]))
        return G, np.concatenate(h)

    def _bounds(self, stance: dict[str, bool], limit_joints: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
        """Bounds on x: q̈ of ``limit_joints`` inside their range over the horizon; no force on a
        foot out of contact."""
        p, nv, npts, dof = self.p, self.nv, self.npts, self.dof
        lb, ub = self._lb0.copy(), self._ub0.copy()
        if limit_joints is not None and len(limit_joints):
            Th = p.limit_horizon
            q, qd = self.data.qpos[self.qadr[limit_joints]], self.data.qvel[dof[limit_joints]]
            lo = 2.0 * (self.q_lo[limit_joints] - q - qd * Th) / Th**2
            hi = 2.0 * (self.q_hi[limit_joints] - q - qd * Th) / Th**2
            lo, hi = np.minimum(lo, hi), np.maximum(lo, hi)  # outside the range: allow the way back
            # inside the margin (a stance leg that has just lifted): stop the motion toward the
            # limit within the horizon, no harder return (the posture task brings it back)
            stop = -qd / Th  # the q̈ that ends the motion within the horizon
            lo, hi = np.minimum(lo, np.maximum(stop, 0.0)), np.maximum(hi, np.minimum(stop, 0.0))
            lb[dof[limit_joints]], ub[dof[limit_joints]] = lo, hi
        for i, side in enumerate(SIDES):
            if not stance[side]:
                sl = slice(nv + 3 * npts * i, nv + 3 * npts * (i + 1))
                lb[sl] = ub[sl] = 0.0
        return lb, ub

    def _row_weight(self, key: tuple[tuple[float, int], ...]) -> np.ndarray:
        """√w on each row (a column) of stacked tasks of (weight, rows) ``key``."""
        sw = self._row_weights.get(key)
        if sw is None:
            sw = self._row_weights[key] = np.repeat([math.sqrt(w) for w, _ in key], [n for _, n in key])[:, None]
        return sw

    def _cost(self, tasks: list[Task], T: np.ndarray, t0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``½ xᵀ P x + qᵀ x``: the weighted tasks, the regularisers on x and on τ = T x + t0."""
        p, nv, nx = self.p, self.nv, self.nx
        P = np.zeros((nx, nx))
        q = np.zeros(nx)
        # q̈ tasks (cols = all of q̈) are stacked into one product: Σ wᵢ AᵢᵀAᵢ = ÃᵀÃ, Ã = [√wᵢ Aᵢ]
        full = slice(0, nv)
        qdd = [t for t in tasks if not t.diag and isinstance(t.cols, slice) and t.cols == full]
        if qdd:
            sw = self._row_weight(tuple((t.weight, len(t.b)) for t in qdd))
            A = np.concatenate([t.A for t in qdd])
            A *= sw
            b = np.concatenate([t.b for t in qdd]) * sw[:, 0]
            P[:nv, :nv] += A.T @ A
            q[:nv] -= A.T @ b
        for t in tasks:
            c = t.cols
            if t.diag:
                P[c, c] += t.weight
                q[c] -= t.weight * t.b
            elif not (isinstance(c, slice) and c == full):
                P[c, c] += t.weight * (t.A.T @ t.A if t.gram is None else t.gram)
                q[c] -= t.weight * (t.A.T @ t.b)
        P.reshape(-1)[:: nx + 1] += self._reg_diag
        P += p.reg_tau * (T.T @ T)  # ‖τ‖² regulariser through τ = T x + t0
        q += p.reg_tau * (T.T @ t0)
        return P, q
