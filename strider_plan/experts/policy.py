"""The experts behind the sim layer's policy protocol (``strider_plan.sim.policy.Policy``).

``make_policy(role, cfg)`` gives the lower expert (``role="lower"``: legs + waist from the
whole-body QP, :class:`LowerExpertPolicy`) or the upper expert (``role="upper"``: arms by
damped-least-squares IK on the commanded hand poses, :class:`UpperExpertPolicy`). Both read only
``privileged`` (SimState + CommandFrame), so they can label any state a student visits (DAgger).
``strider-plan run --lower expert --upper expert`` resolves them through the registration in
``strider_plan.experts.__init__``.

Each expert keeps a private robot-only ``MjModel`` (``robots.build_mjmodel``): the scene's extra
bodies (terrain, free objects) do not change the robot's rigid-body dynamics, and the state is
mapped into it from ``SimState`` (base pose and twist, joints, sole forces).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Literal

import mujoco
import numpy as np

from strider_plan.frames import mat_to_quat_wxyz
from strider_plan.robots import RobotConfig
from strider_plan.robots.config import SIDES
from strider_plan.robots.mujoco_model import build_mjmodel, mj_base_dof_adr, mj_base_qpos_adr, mj_dof_adr, mj_joint_qpos_adr

from .command import ExpertInput
from .config import ExpertParams
from .geometry import as_index, mat_quat, rotation_errors
from .locomotion import LocomotionExpert
from .trace import record as trace_row

try:  # np.linalg.solve's gufunc (LAPACK gesv per matrix), see _solve
    from numpy.linalg._umath_linalg import solve as _gesv
except ImportError:  # pragma: no cover - numpy without it: the public wrapper
    _gesv = None

__all__ = ["LowerExpertPolicy", "UpperExpertPolicy", "make_policy", "state_to_mj", "StateMap", "ArmIKParams", "LIVE", "TickCounter"]


@dataclass
class TickCounter:
    """Process time spent in one expert policy's ``act`` and its number of calls."""

    role: str
    cpu_s: float = 0.0
    ticks: int = 0


#: The counter of every expert policy created in this process, oldest first (the seeds sweep reads
#: the ones a run created: per-tick CPU of the experts alone).
LIVE: list[TickCounter] = []

Role = Literal["lower", "upper"]


def _card(role: Role):
    from strider_plan.sim.builtin import builtin_card

    card = builtin_card("expert", role)
    return card.model_copy(update={"notes": "model-based expert (whole-body inverse-dynamics QP / arm IK)"})


class StateMap:
    """Maps a :class:`~strider_plan.sim.state.SimState` into ``qpos``/``qvel`` of the robot-only
    ``model`` (addresses looked up once: the per-tick path does no name lookups)."""

    def __init__(self, cfg: RobotConfig, model: mujoco.MjModel) -> None:
        self.qpos0 = model.qpos0.copy()
        self.nv = model.nv
        self.b, self.bv = mj_base_qpos_adr(cfg, model), mj_base_dof_adr(cfg, model)
        self.qadr, self.dof = mj_joint_qpos_adr(cfg, model), mj_dof_adr(cfg, model)
        self._qadr_ix, self._dof_ix = as_index(self.qadr), as_index(self.dof)

    def __call__(self, state) -> tuple[np.ndarray, np.ndarray]:
        qpos = self.qpos0.copy()
        qvel = np.zeros(self.nv)
        b, bv = self.b, self.bv
        qpos[b : b + 3] = state.base_pos
        qpos[b + 3 : b + 7] = mat_to_quat_wxyz(state.base_R)
        qpos[self._qadr_ix] = state.q
        qvel[bv : bv + 3] = state.base_lin_vel
        qvel[bv + 3 : bv + 6] = state.base_ang_vel
        qvel[self._dof_ix] = state.qd
        return qpos, qvel


def _solve(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``np.linalg.solve(A, b)`` for stacked ``A`` (k, n, n), ``b`` (k, n, m): its own LAPACK gufunc
    without its Python wrapper (about 20 µs a call, the IK's largest cost); the same results,
    and a singular system still raises (through ``np.linalg.solve``)."""
    if _gesv is not None:
        x = _gesv(A, b, signature="dd->d")
        if np.isfinite(x).all():
            return x
    return np.linalg.solve(A, b)


def state_to_mj(cfg: RobotConfig, model: mujoco.MjModel, state) -> tuple[np.ndarray, np.ndarray]:
    """``qpos``/``qvel`` of the robot-only ``model`` from a :class:`~strider_plan.sim.state.SimState`."""
    return StateMap(cfg, model)(state)


class _ExpertBase:
    def __init__(self, cfg: RobotConfig, role: Role) -> None:
        from strider_plan.sim.card import bind_card

        self.cfg = cfg
        self.bound = bind_card(_card(role), cfg)
        self.model = build_mjmodel(cfg)
        self.state_map = StateMap(cfg, self.model)
        self.counter = TickCounter(role)
        LIVE.append(self.counter)

    def _count(self, c0: float) -> None:
        self.counter.cpu_s += time.process_time() - c0
        self.counter.ticks += 1

    @property
    def card(self):
        return self.bound.card


class LowerExpertPolicy(_ExpertBase):
    """Stand / walk / step expert: :class:`~strider_plan.experts.locomotion.LocomotionExpert`.

    The QP also plans the arms: it assumes they follow the upper policy's targets in
    ``SimState.ctrl``, so the legs compensate whatever the arms do. The runner lets the upper
    policy act first and hands over its new targets; with last tick's (the lower acting first)
    the deterministic bullet_dodge fell at 12.7 s, and noisy falls were the same within noise.
    """

    def __init__(self, cfg: RobotConfig, params: ExpertParams = ExpertParams()) -> None:
        super().__init__(cfg, "lower")
        self.expert = LocomotionExpert(cfg, self.model, params)
        self.expert.kp, self.expert.kd = self.bound.kp, self.bound.kd
        self._arms = self.expert.idx_arms
        self.trace: list[dict] | None = None  #: per-tick internals (:mod:`.trace`) once :meth:`start_trace` is called

    def start_trace(self) -> list[dict]:
        """Record one :func:`strider_plan.experts.trace.record` row per tick from now on."""
        self.trace = []
        return self.trace

    def reset(self) -> None:
        self.expert.reset()

    def act(self, obs: np.ndarray, privileged) -> np.ndarray:
        return self._tick(privileged, solve=True)

    def advance(self, obs: np.ndarray, privileged) -> None:
        """Advance the expert's phase, swing, DCM and filter state on this tick as :meth:`act` would,
        without solving the QP (no label): label a subset of a rollout's ticks cheaply."""
        self._tick(privileged, solve=False)

    def _tick(self, privileged, solve: bool) -> np.ndarray | None:
        c0 = time.process_time()
        s, c = privileged.state, privileged.command
        qpos, qvel = self.state_map(s)
        self.expert.arm_target = np.asarray(s.ctrl)[self._arms]
        inp = ExpertInput(c.command, c.phase, mode=c.mode if c.mode in ("stand", "walk", "step") else None)
        forces = {side: float(s.foot_force[k, 2]) for k, side in enumerate(SIDES)}
        self.expert.holding = tuple(sorted({h for hands in c.attach.values() for h in hands}))
        q_t = self.expert.act_state(inp, float(s.t), qpos, qvel, forces, np.asarray(s.foot_force, float), solve=solve)
        if q_t is None:
            self._count(c0)
            return None
        out = self.bound.action_for(q_t[self.bound.idx])
        self._count(c0)
        if self.trace is not None:
            self.trace.append(trace_row(self.expert, float(s.t), inp.phase, inp.command, forces))
        return out


class ArmIKParams:
    """Damped least squares on each arm: ``iters`` steps of gain ``gain`` with damping ``damping``;
    orientation errors weighted by ``rot_weight`` (m/rad); gravity compensation added as τ/kp."""

    iters: int = 3
    gain: float = 1.0
    damping: float = 0.05
    rot_weight: float = 0.3
    max_step: float = 0.3  #: largest joint change per iteration (rad)


class UpperExpertPolicy(_ExpertBase):
    """Hand-pose tracking with the 14 arm joints: IK toward the commanded world hand poses
    (``CommandFrame.hand_pos``/``hand_R``), from the measured body pose, plus the static torque
    of the arm over kp; the nominal arm posture when no hand target is given."""

    def __init__(self, cfg: RobotConfig, params: ArmIKParams | None = None) -> None:
        super().__init__(cfg, "upper")
        self.p = params if params is not None else ArmIKParams()
        self.data = mujoco.MjData(self.model)
        self.dof, self.qadr = self.state_map.dof, self.state_map.qadr
        j = cfg.joints
        self.arm = {}
        self._hand_site = {side: self.model.site(f"{side}_hand").id for side in SIDES}
        for side in SIDES:
            sid = self._hand_site[side]
            chain, b = set(), int(self.model.site_bodyid[sid])
            while b > 0:
                chain.add(b)
                b = int(self.model.body_parentid[b])
            self.arm[side] = np.array([j.index(n) for n in cfg.upper_joints if int(self.model.jnt_bodyid[self.model.joint(n).id]) in chain])
        self._sites = np.array([self._hand_site[side] for side in SIDES])
        if len({len(a) for a in self.arm.values()}) != 1:
            raise ValueError(f"{cfg.name}: the arm IK expects arms of the same joint count, got {[len(a) for a in self.arm.values()]}")
        nv = self.model.nv
        self._jac = np.zeros((len(SIDES), 6, nv))  #: each hand site's Jacobian: translation rows, rotation rows
        # flat indices of each arm's columns of its hand's Jacobian, (arm, joint, row): the arm's
        # (6, joints) Jacobian is column-major, the layout (and BLAS calls, so the round-off) of
        # the ``[jacp[:, cols]; jacr[:, cols]]`` it replaced
        arm_dof = np.stack([self.dof[self.arm[side]] for side in SIDES])
        self._jac_take = (np.arange(len(SIDES))[:, None, None] * 6 + np.arange(6)[None, None, :]) * nv + arm_dof[:, :, None]
        self._arm_idx = as_index(np.concatenate([self.arm[side] for side in SIDES]))  #: both arms' joints (``cfg.joints`` indices)
        self._jac_rows = [(self._jac[k, :3], self._jac[k, 3:]) for k in range(len(SIDES))]  #: mj_jacSite's outputs
        self._sites_ix, self._qadr_ix, self._dof_ix = as_index(self._sites), as_index(self.qadr), as_index(self.dof)
        self._row_weight = np.array([1.0, 1.0, 1.0, self.p.rot_weight, self.p.rot_weight, self.p.rot_weight])[:, None]
        self._bias = np.zeros(self.model.nv)
        self._q_lo, self._q_hi = self.model.jnt_range[[self.model.joint(n).id for n in cfg.joints]].T.copy()
        self._damping_eye = self.p.damping**2 * np.eye(6)

    def reset(self) -> None:
        pass

    def solve_ik(self, state, hand_pos: np.ndarray | None, hand_R: np.ndarray | None) -> np.ndarray:
        """Arm joints (``cfg.joints`` vector) reaching the hand targets from ``state``."""
        return self._ik(self.state_map(state)[0], state.q, hand_pos, hand_R)

    def _ik(self, qpos: np.ndarray, q_state: np.ndarray, hand_pos: np.ndarray | None, hand_R: np.ndarray | None) -> np.ndarray:
        """:meth:`solve_ik` from the state's ``qpos`` (this model) and joint vector ``q_state``."""
        m, d, p = self.model, self.data, self.p
        q = np.asarray(q_state, float).copy()
        if hand_pos is None:
            q[self.bound.idx] = self.cfg.q0_vector[self.bound.idx]
            return q
        d.qpos[:] = qpos
        q_des = np.array([mat_quat(R) for R in hand_R]) if hand_R is not None else None  # the targets' quaternions, once
        err = np.zeros((len(SIDES), 6, 1))  # per arm: position error, weighted orientation error (a column)
        for _ in range(p.iters):
            d.qpos[self._qadr_ix] = q
            mujoco.mj_kinematics(m, d)
            mujoco.mj_comPos(m, d)
            for sid, (jacp, jacr) in zip(self._sites, self._jac_rows):
                mujoco.mj_jacSite(m, d, jacp, jacr, sid)
            err[:, :3, 0] = hand_pos - d.site_xpos[self._sites_ix]
            if q_des is not None:
                err[:, 3:, 0] = p.rot_weight * rotation_errors(q_des, d.site_xmat[self._sites_ix].reshape(-1, 3, 3))
            # damped least squares, both arms batched: dq = Jᵀ (J Jᵀ + λ² I)⁻¹ gain · err, each step clipped
            J = self._jac.take(self._jac_take).transpose(0, 2, 1)  # (arm, 6, joints)
            J *= self._row_weight
            Jt = J.transpose(0, 2, 1)
            dq = Jt @ _solve(J @ Jt + self._damping_eye, p.gain * err)
            q[self._arm_idx] += np.minimum(np.maximum(dq, -p.max_step), p.max_step).ravel()
        return np.minimum(np.maximum(q, self._q_lo), self._q_hi)

    def act(self, obs: np.ndarray, privileged) -> np.ndarray:
        return self._tick(privileged, solve=True)

    def advance(self, obs: np.ndarray, privileged) -> None:
        """Advance the expert's phase, swing, DCM and filter state on this tick as :meth:`act` would,
        without solving the QP (no label): label a subset of a rollout's ticks cheaply."""
        self._tick(privileged, solve=False)

    def _tick(self, privileged, solve: bool) -> np.ndarray | None:
        c0 = time.process_time()
        s, c = privileged.state, privileged.command
        qpos, _ = self.state_map(s)
        q = self._ik(qpos, s.q, c.hand_pos, c.hand_R)
        # gravity (and velocity) torque at the target posture over kp, so the PD settles there
        m, d = self.model, self.data
        d.qpos[:] = qpos
        d.qpos[self._qadr_ix] = q
        d.qvel[:] = 0.0
        # static bias torques at the target: RNE without acceleration (= qfrc_bias at q̇ = 0)
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        mujoco.mj_comVel(m, d)
        mujoco.mj_rne(m, d, 0, self._bias)
        tau = self._bias[self._dof_ix]
        q_t = q + tau / self.bound.kp
        out = self.bound.action_for(q_t[self.bound.idx])
        self._count(c0)
        return out


def make_policy(role: str, cfg: RobotConfig, **kw):
    """The expert policy for ``role`` (lower | upper)."""
    if role == "lower":
        return LowerExpertPolicy(cfg, **kw)
    if role == "upper":
        return UpperExpertPolicy(cfg, **kw)
    raise ValueError(f"expert: role must be 'lower' or 'upper', got {role!r}")
