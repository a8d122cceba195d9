"""Model-based whole-body expert: stand, walk (velocity mode) and discrete steps (foothold mode).

Each 50 Hz tick: read the privileged state (``MjData``), decide contacts and the swing from the
phases, plan the ZMP over the next steps and its DCM reference, solve the inverse-dynamics QP
(:mod:`.wbc`) and emit the predictive PD position target (:mod:`.predictive_pd`).

Timing: a swing begins only at its lift-off crossing (φ passing 0.3) and, once begun, keeps its
own clock (phase rate at lift-off), so a stop command mid-swing finishes the step. Touch-down
needs a detected contact; the swing target keeps descending past φ = 0.7 until it comes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from strider_plan.frames import (
    frame_to_world_xy,
    world_to_frame_xy,
    mat_from_rpy,
    mat_to_quat_wxyz,
    rot_z,
    wrap_angle,
    yaw_of_mat,
)
from strider_plan.planning.swing import LIFT_OFF, TOUCH_DOWN, swing_horizontal
from strider_plan.robots.config import SIDES, RobotConfig

from .command import FOOT, PITCH, ROLL, VEL, YAW, ExpertInput, H, Mode, infer_mode
from .config import ExpertParams
from .dcm import ZmpSegment, dcm_reference, lipm_omega, zmp_command
from .predictive_pd import predictive_pd_target
from .swing import SwingPlan, SwingRef, riser_window_start
from .wbc import QPFailure, Task, WbcSolution, WholeBodyQP

__all__ = ["FootState", "ActiveSwing", "LocomotionExpert", "ExpertDebug", "rotation_error"]

OTHER = {"left": "right", "right": "left"}
_LAT_SIGN = {"left": 1.0, "right": -1.0}


def _to_world_xy(x: float, y: float, origin: np.ndarray, yaw: float) -> np.ndarray:
    """Scalar :func:`strider_plan.frames.frame_to_world_xy` (hot path: no array broadcasting)."""
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([origin[0] + c * x - s * y, origin[1] + s * x + c * y])


def _clip(v: float, lo: float, hi: float) -> float:
    return lo if v < lo else hi if v > hi else v


def rotation_error(R_des: np.ndarray, R: np.ndarray) -> np.ndarray:
    """World-frame rotation vector taking ``R`` to ``R_des`` (log map of ``R_des Rᵀ``).

    Hot path: MuJoCo's C routines (``mju_mat2Quat``, ``mju_subQuat``) instead of
    :func:`strider_plan.frames.mat_to_quat_wxyz`; both use the wxyz order.
    """
    qa, qb, res = np.empty(4), np.empty(4), np.empty(3)
    mujoco.mju_mat2Quat(qa, np.ascontiguousarray(R_des, dtype=float).ravel())
    mujoco.mju_mat2Quat(qb, np.ascontiguousarray(R, dtype=float).ravel())
    mujoco.mju_subQuat(res, qa, qb)
    return R @ res


@dataclass
class FootState:
    """A foot frame (sole) in the world: position and yaw."""

    pos: np.ndarray
    yaw: float


@dataclass
class ActiveSwing:
    plan: SwingPlan
    t_lift: float  #: world time of lift-off
    duration: float  #: planned swing duration (s)
    mode: Mode
    nominal: FootState | None = None  #: target before DCM step adaptation (plans use it)

    def __post_init__(self) -> None:
        if self.nominal is None:
            self.nominal = FootState(self.plan.target.copy(), self.plan.target_yaw)

    def progress(self, t: float) -> float:
        return (t - self.t_lift) / self.duration


@dataclass
class ExpertDebug:
    """Per-tick internals, for plots and tests."""

    mode: Mode
    stance: dict[str, bool]
    p_ref: np.ndarray
    p_cmd: np.ndarray
    xi: np.ndarray
    xi_ref: np.ndarray
    com: np.ndarray
    comv: np.ndarray  #: CoM velocity (world) this tick's plan started from
    swing_ref: SwingRef | None
    solution: WbcSolution
    a_com_des: np.ndarray


class LocomotionExpert:
    """The lower-body expert (also drives the arms toward the posture the upper expert gives).

    ``act(inp, data)`` returns the 29 joint-position targets (``cfg.joints`` order) for the next
    ``params.policy_dt``. ``data`` is the simulator's ``MjData`` (read only).
    """

    def __init__(self, cfg: RobotConfig, model: mujoco.MjModel, params: ExpertParams = ExpertParams()) -> None:
        self.cfg, self.model, self.p = cfg, model, params
        self.qp = WholeBodyQP(cfg, model, params.wbc)
        self.kp, self.kd = cfg.kp, cfg.kd
        j = cfg.joints
        self.idx_legs = np.array([j.index(n) for n in cfg.groups.legs])
        self.idx_waist = np.array([j.index(n) for n in cfg.groups.waist])
        self.idx_arms = np.array([j.index(n) for n in cfg.groups.arms])
        self.q_nominal = cfg.q0_vector.copy()
        self.arm_target: np.ndarray | None = None  #: set by the upper expert (cfg.upper_joints order)
        self.hand_tasks: list[Task] = []  #: extra tasks the upper expert adds each tick
        self._sole_geoms = {s: [g for g in range(model.ngeom) if model.geom(g).name.startswith(f"{s}_sole")] for s in SIDES}
        self._geom_side = np.full(model.ngeom, -1)  #: index in SIDES of each sole geom, -1 elsewhere
        for k, s in enumerate(SIDES):
            self._geom_side[self._sole_geoms[s]] = k
        self._sole_body = {s: int(model.geom_bodyid[self._sole_geoms[s][0]]) for s in SIDES}
        # CoM below the pelvis at q0 (m): turns the pelvis-height command into ω.
        self._pelvis_com_offset = self._nominal_pelvis_com_offset()
        # Leg reach: hip = anchor of each leg's first joint, ankle = foot-link origin.
        self._hip_joint = {s: model.joint(self._leg_joints(s)[0]).id for s in SIDES}
        self._foot_body = {s: model.body(cfg.feet.side(s).link).id for s in SIDES}
        self._foot_up = {s: -np.asarray(cfg.feet.side(s).sole_offset, float) for s in SIDES}
        self.leg_reach = params.gait.reach_ratio * self._straight_leg_length()
        self._leg_idx = {s: np.array([j.index(n) for n in self._leg_joints(s)]) for s in SIDES}
        self.reset()

    # ---------------------------------------------------------------- state

    def reset(self) -> None:
        """Forget contacts, swings and timing (call at an episode start)."""
        self.feet: dict[str, FootState] | None = None
        self.swing: ActiveSwing | None = None
        self.prev_phase: np.ndarray | None = None
        self.prev_time: float | None = None
        self.phase_rate_est: float | None = None
        #: double-support DCM anchor: (time, ξ, ξ̇) where the current double support began
        self.ds_anchor: tuple[float, np.ndarray, np.ndarray] | None = None
        self.ds_next_side: str | None = None
        self.ds_lift: float | None = None  #: world time the double support's DCM transfer allows the lift-off (GaitParams.ds_time_factor)
        self.prev_mode: Mode | None = None
        self.walk_t0: float | None = None  #: time the current walk began (from stand or step)
        self.prev_xid_ref = np.zeros(2)
        self.pending_anchor = False
        self._next_side: str | None = None
        self.lift_pending = {side: False for side in SIDES}
        self.lift_cross_t: dict[str, float] = {}  #: time of each pending lift-off crossing
        self.last_dxi = np.zeros(2)  #: ξ − ξ_ref of the previous tick (the lift-off gate reads it)
        self.swing_shortened = 0  #: ticks at which timing adaptation shortened a walking swing
        self.lift_delays: list[float] = []  #: step-mode lift-off delays applied by the gate (s)
        self.v_avg: np.ndarray | None = None  #: low-passed pelvis velocity, heading frame
        self.z_ref: float | None = None  #: rate-limited pelvis height reference
        self.leg_scale: float | None = None  #: current leg posture stiffness scale (blended)
        self._next_lift: float | None = None
        self.last_touchdown: tuple[str, float] | None = None
        self._next_target: FootState | None = None
        self.last_mode: Mode = "stand"
        self.debug: ExpertDebug | None = None
        self.qp_failures = 0  #: ticks whose QP failed (the posture was held instead)
        self.holding: tuple[str, ...] = ()  #: hands holding a carried object (set by the caller each tick)
        self.payload_mass: float | None = (
            None  #: known mass (kg) of the held object (privileged; set by the caller): modelled at the holding hands in the QP's dynamics instead of the estimated vertical load
        )
        self.f_ext = np.zeros(3)  #: low-passed external force estimate on the robot (N, world)
        self._load_prev: tuple[float, np.ndarray] | None = None

    def _nominal_pelvis_com_offset(self) -> float:
        from strider_plan.robots.mujoco_model import mj_qpos_from_q0

        d = mujoco.MjData(self.model)
        d.qpos[:] = mj_qpos_from_q0(self.cfg, self.model)
        mujoco.mj_forward(self.model, d)
        return float(d.xpos[1][2] - d.subtree_com[1][2])

    def _leg_joints(self, side: str) -> list[str]:
        """Leg joints of one side: those whose body is an ancestor of the foot link."""
        m = self.model
        chain, b = set(), m.body(self.cfg.feet.side(side).link).id
        while b > 0:
            chain.add(b)
            b = int(m.body_parentid[b])
        out = [j for j in self.cfg.groups.legs if int(m.jnt_bodyid[m.joint(j).id]) in chain]
        if not out:
            raise ValueError(f"no leg joint of {self.cfg.name} moves the {side} foot link")
        return out

    def _straight_leg_length(self) -> float:
        """Hip-to-ankle distance with all leg joints at zero (a straight leg), left side."""
        from strider_plan.robots.mujoco_model import mj_qpos

        d = mujoco.MjData(self.model)
        d.qpos[:] = mj_qpos(self.cfg, self.model, np.zeros(self.cfg.nj), (0.0, 0.0, 1.0))
        mujoco.mj_kinematics(self.model, d)
        return float(np.linalg.norm(d.xanchor[self._hip_joint["left"]] - d.xpos[self._foot_body["left"]]))

    def height_cap(self, pelvis_z: float, next_target: FootState | None) -> float:
        """Highest pelvis z that keeps every leg within reach (hip-ankle ≤ leg_reach): stance legs
        from their hips now; the swing leg to its target; the leg about to swing (double support)
        both on its current foot and to its target from where its hip will be at lift-off (the
        CoM over the stance foot)."""
        d = self.qp.data
        com_xy = d.subtree_com[1][:2]
        pairs: list[tuple[np.ndarray, FootState, str]] = []
        for s in SIDES:
            hip = d.xanchor[self._hip_joint[s]]
            swinging = self.swing is not None and self.swing.plan.side == s
            pairs.append((hip, self.swing.nominal if swinging else self.feet[s], s))
            if next_target is not None and self.swing is None and self._next_side == s:
                shifted = hip.copy()
                shifted[:2] += self.foot_centre(self.feet[OTHER[s]]) - com_xy
                pairs += [(shifted, self.feet[s], s), (shifted, next_target, s)]
        cap = np.inf
        for hip, foot, s in pairs:
            ankle = foot.pos + self._foot_up[s]
            dxy = float(np.hypot(*(hip[:2] - ankle[:2])))
            dz_max = np.sqrt(max(self.leg_reach**2 - dxy**2, 0.0))
            cap = min(cap, pelvis_z + dz_max - (hip[2] - ankle[2]))
        return float(cap)

    def foot_contact_force(self, data: mujoco.MjData) -> dict[str, float]:
        """Vertical contact force (N) on each sole, from the caller's contacts."""
        out = {s: 0.0 for s in SIDES}
        if data.ncon == 0:
            return out
        side = self._geom_side[data.contact.geom[: data.ncon]].max(axis=1)  # -1: no sole in the pair
        f6 = np.zeros(6)
        for i in np.flatnonzero(side >= 0):
            mujoco.mj_contactForce(self.model, data, int(i), f6)
            out[SIDES[side[i]]] += abs(f6[0] * data.contact.frame[i][2])
        return out

    def measured_feet(self) -> dict[str, FootState]:
        out = {}
        for s in SIDES:
            fs = self.qp.site(f"{s}_foot")
            out[s] = FootState(fs.pos.copy(), float(yaw_of_mat(fs.rot)))
        return out

    # ---------------------------------------------------------------- planning helpers

    def foot_centre(self, f: FootState) -> np.ndarray:
        """ZMP reference point of a foot (xy): the sole centre ahead of the foot frame."""
        return _to_world_xy(self.p.gait.zmp_forward, 0.0, f.pos, f.yaw)

    def _phase_rate(self, inp: ExpertInput, t: float, default: float) -> float:
        if inp.phase_rate is not None:
            return float(inp.phase_rate)
        if self.prev_phase is not None and self.prev_time is not None and t > self.prev_time:
            dphi = np.max((inp.phase - self.prev_phase) % 1.0)
            if 0.0 < dphi < 0.5:
                self.phase_rate_est = float(dphi / (t - self.prev_time))
        return self.phase_rate_est if self.phase_rate_est else default

    def walk_target(self, side: str, stance: FootState, v: np.ndarray, t_half: float) -> FootState:
        """Walking foothold of ``side`` relative to the stance foot for velocity command ``v``."""
        g, sm = self.p.gait, self.cfg.step_model
        dyaw = _clip(float(v[2]) * t_half, -sm.max_yaw, sm.max_yaw)
        sgn = _LAT_SIGN[side]
        dx = _clip(float(v[0]) * t_half, -sm.max_backward, sm.max_forward)
        dy = sgn * g.stance_width + float(v[1]) * t_half
        dy = sgn * _clip(sgn * dy, sm.lateral_min, sm.lateral_max)
        xy = _to_world_xy(dx, dy, stance.pos, stance.yaw + 0.5 * dyaw)
        return FootState(np.array([xy[0], xy[1], stance.pos[2]]), float(wrap_angle(stance.yaw + dyaw)))

    def step_target(self, side: str, stance: FootState, inp: ExpertInput) -> FootState:
        """Commanded foothold (x, y, z, ψ in the stance-foot frame) in the world."""
        x, y, z, yaw = inp.foot_target(side)
        xy = _to_world_xy(float(x), float(y), stance.pos, stance.yaw)
        return FootState(np.array([xy[0], xy[1], stance.pos[2] + z]), float(wrap_angle(stance.yaw + yaw)))

    # ---------------------------------------------------------------- the tick

    def act(self, inp: ExpertInput, data: mujoco.MjData) -> np.ndarray:
        """Joint-position targets (29, ``cfg.joints`` order) for the next policy period, from
        the simulator's ``MjData`` (read only)."""
        return self.act_state(inp, float(data.time), data.qpos, data.qvel, self.foot_contact_force(data))

    def act_state(
        self,
        inp: ExpertInput,
        t: float,
        qpos: np.ndarray,
        qvel: np.ndarray,
        sole_force: dict[str, float],
        foot_force3: np.ndarray | None = None,
    ) -> np.ndarray:
        """As :meth:`act`, from a MuJoCo ``qpos``/``qvel`` of this model and the vertical contact
        force (N) on each sole. ``foot_force3`` (2, 3): total contact force on each foot (world;
        left, right) feeds the external-load estimate (:class:`~.config.LoadParams`); without it
        no load is compensated."""
        g = self.p.gait
        qp = self.qp
        qp.update(qpos, qvel)
        if self.holding and self.payload_mass:
            for side in self.holding:
                hs = qp.site(f"{side}_hand")
                qp.add_point_mass(hs.J[:3], hs.dJqd[:3], self.payload_mass / len(self.holding))
        mode = infer_mode(inp)
        self._mode = mode  #: this tick's mode (read by the task builders)
        measured = self.measured_feet()
        pel = qp.body_frame(self.cfg.base.link)
        v_head = rot_z(-float(yaw_of_mat(pel.rot)))[:2, :2] @ pel.vel[:2]
        a = min(1.0, self.p.policy_dt / g.velocity_filter_tau)
        self.v_avg = v_head.copy() if self.v_avg is None or mode != "walk" else (1.0 - a) * self.v_avg + a * v_head
        if self.feet is None:
            self.feet = measured
        contact_f = sole_force
        in_contact = {s: contact_f[s] > g.touchdown_force for s in SIDES}

        if mode == "walk" and self.last_mode != "walk":
            self.walk_t0 = t
        default_rate = 1.0 / (g.gait_period if mode == "walk" else g.step_duration)
        rate = self._phase_rate(inp, t, default_rate)
        period = 1.0 / rate

        # ---- swing start (lift-off crossing) and end (touch-down)
        phase_now = dict(zip(SIDES, inp.phase))
        phase_prev = dict(zip(SIDES, self.prev_phase)) if self.prev_phase is not None else phase_now
        for side in SIDES:
            if mode not in ("walk", "step") or (mode == "step" and side != inp.swing_side()):
                self.lift_pending[side] = False
                continue
            if phase_prev[side] < LIFT_OFF <= phase_now[side] and self.last_mode in ("walk", "step"):
                self.lift_pending[side] = True
                self.lift_cross_t[side] = t
            if not (LIFT_OFF <= phase_now[side] < TOUCH_DOWN):
                self.lift_pending[side] = False
        if self.swing is None:
            for side in SIDES:
                if not self.lift_pending[side]:
                    continue
                if mode == "step" and not self._lift_ready(side, t, contact_f, inp):
                    continue  # timing adaptation: the double support goes on
                self.lift_pending[side] = False
                # a lift-off delayed by a late touch-down keeps the gait's touch-down time; one held
                # by the step-mode gate may land as late as latest_touchdown
                end = g.latest_touchdown if mode == "step" else TOUCH_DOWN
                remaining = (end - phase_now[side]) * period
                if remaining < g.min_swing_time or self._too_early_in_walk(mode, t, 0.0):
                    continue
                stance = self.feet[OTHER[side]]
                if mode == "walk":
                    v = inp.command[VEL].copy()
                    # forward only: the lateral sway velocity does not average out over a step
                    v[0] += g.velocity_gain * (v[0] - self.v_avg[0])
                    tgt = self.walk_target(side, stance, v, 0.5 * period)
                else:
                    tgt = self.step_target(side, stance, inp)
                start = measured[side]
                dz = float(tgt.pos[2] - start.pos[2])
                rise = max(float(tgt.pos[2] - stance.pos[2]), 0.0)  # above the stance sole
                clearance = self.cfg.step_model.swing_clearance + g.rise_clearance_gain * rise
                window = (0.0, g.horizontal_end)
                trailing = rise <= g.level_tolerance  # a step-to swing onto the stance foot's level
                long_swing = (TOUCH_DOWN - LIFT_OFF) * period >= g.riser_min_swing
                if dz >= g.riser_rise and ((g.riser_trailing or long_swing) if trailing else g.riser_leading and long_swing):  # a riser ahead: the forward move waits until the sole clears it
                    dist = float(np.hypot(*(tgt.pos[:2] - start.pos[:2])))
                    z_clear = float(tgt.pos[2]) + g.riser_margin
                    s0 = riser_window_start(float(start.pos[2]), float(tgt.pos[2]), clearance, dist, g.riser_gap, z_clear, g.horizontal_end, g.riser_horizontal_max)
                    window = (s0, g.horizontal_end)
                elif rise > g.level_tolerance:  # above the stance sole: lift first, then move over the riser
                    window = (g.up_horizontal_start, g.horizontal_end)
                elif dz < -g.level_tolerance:  # step down: move over the edge, then descend
                    window = (0.0, g.down_horizontal_end)
                plan = SwingPlan(side, start.pos.copy(), start.yaw, tgt.pos, tgt.yaw, clearance, window)
                late = (phase_now[side] - LIFT_OFF) * period
                if late <= self.p.policy_dt:  # on time: keep the exact clock
                    self.swing = ActiveSwing(plan, t - late, (TOUCH_DOWN - LIFT_OFF) * period, mode)
                elif mode == "step":  # delayed by the gate: the full swing, touch-down later
                    self.lift_delays.append(late)
                    self.swing = ActiveSwing(plan, t, self._delayed_step_duration(phase_now[side], period), mode)
                else:
                    self.swing = ActiveSwing(plan, t, remaining, mode)
                break
        swing_ref = None
        if self.swing is not None:
            sw = self.swing
            s = sw.progress(t)
            light = contact_f[sw.plan.side] > g.light_contact_force and s >= 1.0
            if (in_contact[sw.plan.side] and s >= g.early_contact_s) or light:
                self._touchdown(sw.plan.side, t, measured)

        self.last_mode = mode
        stance = {s: True for s in SIDES}
        if self.swing is not None:
            stance[self.swing.plan.side] = False
        for s in SIDES:
            if stance[s] and self.swing is None:
                pass
        # stance feet track their measured pose (they do not slide in the model)
        for s in SIDES:
            if stance[s]:
                self.feet[s] = measured[s]

        # ---- ZMP plan and DCM
        com, comv = qp.com()
        h_cmd = float(inp.command[H])
        omega = lipm_omega(max(max(h_cmd, self.p.gait.min_height) - self._pelvis_com_offset, 0.3))
        xi = com[:2] + comv[:2] / omega
        if self.ds_anchor is None or mode != self.prev_mode:
            self._anchor_ds(t, xi)
        xi_ref, xid_ref, p_ref = self._dcm_plan(mode, inp, t, period, omega, xi)
        f_hand, f_xy = self._external_load(t, comv, foot_force3, mode)
        if f_xy is not None:
            # LIPM with a steady force F: c̈ = ω²(c − p) + F/m, so the DCM (and CoM) rest F/(mω²)
            # ahead of the CoP: shift the reference, the CoP stays where it was planned
            shift = -f_xy / (qp.mass * omega**2)
            n = float(np.linalg.norm(shift))
            if n > self.p.load.max_shift:
                shift *= self.p.load.max_shift / n
            xi_ref, p_ref = xi_ref + shift, p_ref + shift
        self.prev_mode = mode
        self.prev_xid_ref = xid_ref
        z_sup, z_low = self._support_height(p_ref)
        p_cmd = zmp_command(xi, xi_ref, p_ref, omega, g.dcm_gain)
        swing_ref = None
        if self.swing is not None:
            sw = self.swing
            s = sw.progress(t)
            if sw.mode == "walk" and s < g.adapt_until:
                t_rem = max(sw.t_lift + sw.duration - t, 0.0)
                ratio = self._adapt_step(sw, xi, xi_ref, p_ref, p_cmd, omega, t_rem)
                if g.adapt_timing and ratio < 1.0 - g.adapt_timing_tol:
                    self._shorten_swing(sw, t, s, t_rem, ratio, omega)
                    s = sw.progress(t)
            swing_ref = sw.plan.ref(s, 1.0 / sw.duration)
            # end below the target so the sole is loaded by the planned touch-down
            swing_ref.pos[2] -= g.touchdown_depth * float(swing_horizontal(np.clip(s, 0.0, 1.0)))
            if s > 1.0:  # late: keep descending until contact
                swing_ref.pos[2] -= g.descend_speed * (s - 1.0) * sw.duration
                swing_ref.vel[2] = -g.descend_speed
        a_xy = omega**2 * (com[:2] - p_cmd)

        tasks = self._tasks(inp, a_xy, z_sup, z_low, swing_ref, com, f_xy)
        qfrc_ext = self._load_qfrc(f_hand, f_xy)
        try:
            free = [self.idx_waist, self.idx_arms] + [self._leg_idx[s] for s in SIDES if not stance[s]]
            a_up = self.p.wbc.com_z_acc_max_swing
            fz_max = qp.mass * (9.81 + a_up) if a_up is not None and self.swing is not None else None
            sol = qp.solve(stance, tasks, np.concatenate(free), self._load_caps(t, stance), qfrc_ext, fz_max)
        except QPFailure:
            # No feasible solution (e.g. a fallen robot): hold the current posture, counted.
            self.qp_failures += 1
            z = np.zeros(self.cfg.nj)
            sol = WbcSolution(np.zeros(qp.nv), np.zeros((2, qp.npts, 3)), z, z)
            self.prev_phase, self.prev_time = inp.phase.copy(), t
            return qp.q
        q_target = predictive_pd_target(qp.q, qp.qd, sol.qdd_joints, sol.tau, self.kp, self.kd, self.p.policy_dt)
        self.debug = ExpertDebug(mode, stance, p_ref, p_cmd, xi, xi_ref, com, comv, swing_ref, sol, a_xy)
        self.last_dxi = xi - xi_ref
        self.prev_phase = inp.phase.copy()
        self.prev_time = t
        return q_target

    def _external_load(self, t: float, comv: np.ndarray, foot_force3: np.ndarray | None, mode: Mode) -> tuple[float | None, np.ndarray | None]:
        """Update the external-force estimate F = m (a_CoM − g) − Σ f_feet (low-passed); return the
        part compensated now: the vertical load at the holding hands (N, ≤ 0; None when nothing is
        held) and the horizontal force at the CoM (N; None unless standing)."""
        lp = self.p.load
        if not lp.enabled or foot_force3 is None:
            self.f_ext[:] = 0.0
            self._load_prev = None
            return None, None
        if self._load_prev is not None and t > self._load_prev[0]:
            t0, v0 = self._load_prev
            acc = (comv - v0) / (t - t0)
            raw = self.qp.mass * (acc + np.array([0.0, 0.0, 9.81])) - np.asarray(foot_force3, float).sum(axis=0)
            k = min(1.0, (t - t0) / lp.filter_tau)
            self.f_ext += k * (raw - self.f_ext)
        self._load_prev = (t, comv.copy())
        known = self.payload_mass is not None and self.payload_mass > 0.0  # in the dynamics already
        f_hand = float(np.clip(self.f_ext[2], -lp.max_vertical, 0.0)) if self.holding and not known else None
        f_xy = None
        if mode == "stand":
            f = self.f_ext[:2].copy()
            n = float(np.linalg.norm(f))
            if n > lp.horizontal_deadband:
                f *= min(1.0, lp.max_horizontal / n)
                f_xy = f
        return f_hand, f_xy

    def _load_qfrc(self, f_hand: float | None, f_xy: np.ndarray | None) -> np.ndarray | None:
        """Generalized force (nv) of the compensated external load: the carried weight split over
        the holding hands (``Jᵀ F`` at the hand sites), the horizontal force at the CoM."""
        if f_hand is None and f_xy is None:
            return None
        qp = self.qp
        out = np.zeros(qp.nv)
        if f_hand is not None:
            for side in self.holding:
                out += qp.site(f"{side}_hand").J[2] * (f_hand / len(self.holding))
        if f_xy is not None:
            out += qp.com_jacobian()[:2].T @ f_xy
        return out

    def _predict_dcm_error(self, xi: np.ndarray, xi_ref: np.ndarray, p_ref: np.ndarray, st: FootState, omega: float, t_rem: float) -> np.ndarray:
        """DCM error (ξ − ξ_ref) at touch-down, ``t_rem`` from now, predicted by the LIPM under the
        expert's own ankle law: p = p_ref + (1 + k/ω)(ξ − ξ_ref) clipped to the stance sole (less
        ``cop_margin``), ξ_ref over the constant single-support ZMP p_ref. Where the clip is inactive the
        error decays (rate k); where it saturates it grows (rate ω): the step then adapts only by what
        the ankle cannot remove (``GaitParams.adapt_predict_steps`` exact sub-steps)."""
        g, sole = self.p.gait, self.cfg.feet.sole
        n = max(1, g.adapt_predict_steps)
        E = math.exp(omega * t_rem / n)
        c, s_ = math.cos(st.yaw), math.sin(st.yaw)
        ox, oy = float(st.pos[0]), float(st.pos[1])
        m = g.cop_margin
        xlo, xhi, ylo, yhi = -sole.l_r + m, sole.l_f - m, -sole.w + m, sole.w - m
        k = 1.0 + g.dcm_gain / omega
        x, y = float(xi[0]), float(xi[1])
        xr, yr = float(xi_ref[0]), float(xi_ref[1])
        px0, py0 = float(p_ref[0]), float(p_ref[1])
        for _ in range(n):
            px, py = px0 + k * (x - xr) - ox, py0 + k * (y - yr) - oy
            fx, fy = _clip(c * px + s_ * py, xlo, xhi), _clip(-s_ * px + c * py, ylo, yhi)
            px, py = ox + c * fx - s_ * fy, oy + s_ * fx + c * fy
            x, y = px + (x - px) * E, py + (y - py) * E
            xr, yr = px0 + (xr - px0) * E, py0 + (yr - py0) * E
        return np.array([x - xr, y - yr])

    def _shorten_swing(self, sw: ActiveSwing, t: float, s: float, t_rem: float, ratio: float, omega: float) -> None:
        """DCM step adaptation in timing: the foothold could move only ``ratio`` of the predicted
        error (step limits); the error grows as e^{ω t}, so landing ln(1/ratio)/ω earlier leaves
        what the foothold can take. The swing keeps its progress s (its clock is rescaled), its
        remaining time stays ≥ ``GaitParams.min_swing_remaining``."""
        g = self.p.gait
        new_rem = max(t_rem + math.log(max(ratio, 1e-3)) / omega, g.min_swing_remaining)
        if new_rem >= t_rem or s >= 1.0:
            return
        duration = new_rem / (1.0 - s)
        sw.t_lift, sw.duration = t - s * duration, duration
        self.swing_shortened += 1

    def _adapt_step(self, sw: ActiveSwing, xi: np.ndarray, xi_ref: np.ndarray, p_ref: np.ndarray, p_cmd: np.ndarray, omega: float, t_rem: float) -> float:
        """DCM step adaptation in location: the walking foothold moves by the DCM error predicted at
        touch-down (:meth:`_predict_dcm_error`, the ankle's share removed), clipped to ``max_adapt``,
        keeping the feet from crossing. (``adapt_predict_steps = 0``: the older projection
        ``adapt_gain`` (ξ − ξ_ref) e^{ω t_rem}, which counts the error the ankle removes a second time.)
        Returns the fraction of the wanted move the limits let through (1: all of it)."""
        g, sm = self.p.gait, self.cfg.step_model
        st = self.feet[OTHER[sw.plan.side]]
        if g.adapt_predict_steps > 0:
            d = self._predict_dcm_error(xi, xi_ref, p_ref, st, omega, t_rem)
        else:
            d = g.adapt_gain * (xi - xi_ref) * np.exp(omega * t_rem)
        want = float(np.linalg.norm(d))
        if want > g.max_adapt:
            d = d * (g.max_adapt / want)
        xy = sw.nominal.pos[:2] + d
        rel = world_to_frame_xy(xy, st.pos[:2], st.yaw)
        sgn = _LAT_SIGN[sw.plan.side]
        rel[1] = sgn * float(np.clip(sgn * rel[1], sm.lateral_min, sm.lateral_max))
        rel[0] = float(np.clip(rel[0], -sm.max_backward, sm.max_forward))
        sw.plan.target[:2] = frame_to_world_xy(rel, st.pos[:2], st.yaw)
        if want < g.adapt_timing_min_error:
            return 1.0
        got = float(np.linalg.norm(sw.plan.target[:2] - sw.nominal.pos[:2]))
        return min(1.0, got / want)

    def _load_caps(self, t: float, stance: dict[str, bool]) -> dict[str, float]:
        """Normal-force caps (N) on a foot about to lift (ramping to zero at lift-off) and on a
        foot that just landed (ramping up from touch-down)."""
        g = self.p.gait
        w = self.qp.mass * 9.81
        caps: dict[str, float] = {}
        if self.swing is None and self._next_side is not None and self._next_lift is not None:
            rem = self._next_lift
            if 0.0 < rem < g.unload_time:
                caps[self._next_side] = w * max(rem, 0.0) / g.unload_time
        if self.last_touchdown is not None:
            side, t_td = self.last_touchdown
            if stance[side] and t - t_td < g.load_time:
                caps[side] = min(caps.get(side, np.inf), w * (0.2 + 0.8 * (t - t_td) / g.load_time))
        return caps

    def _touchdown(self, side: str, t: float, measured: dict[str, FootState]) -> None:
        self.feet[side] = measured[side]
        self.swing = None
        self.ds_lift = None
        self.pending_anchor = True
        self.last_touchdown = (side, t)

    # ---------------------------------------------------------------- ZMP plan

    def _future_swings(self, mode: Mode, inp: ExpertInput, t: float, period: float) -> list[tuple[str, float, float, FootState]]:
        """Upcoming swings (side, start time from now, end time from now, target), current first."""
        out: list[tuple[str, float, float, FootState]] = []
        feet = dict(self.feet)
        sw_T = (TOUCH_DOWN - LIFT_OFF) * period
        if self.swing is not None:
            sw = self.swing
            t0 = sw.t_lift - t
            out.append((sw.plan.side, t0, t0 + sw.duration, sw.nominal))
            feet[sw.plan.side] = out[-1][3]
        if mode == "step":
            side = inp.swing_side()
            if self.swing is None and side is not None:
                phi = float(inp.phase[SIDES.index(side)])
                if phi < LIFT_OFF:
                    t0 = (LIFT_OFF - phi) * period
                    out.append((side, t0, t0 + sw_T, self.step_target(side, feet[OTHER[side]], inp)))
                elif self.lift_pending[side]:  # held by the lift-off gate: lifts as soon as ready
                    out.append((side, 0.0, self._delayed_step_duration(phi, period), self.step_target(side, feet[OTHER[side]], inp)))
        elif mode == "walk":
            v = inp.command[VEL]
            # lift-off times of each leg after now (or after the current swing)
            lifts = []
            for i, side in enumerate(SIDES):
                phi = float(inp.phase[i])
                dt0 = ((LIFT_OFF - phi) % 1.0) * period
                if self.swing is not None and self.swing.plan.side == side:
                    dt0 = (1.0 + LIFT_OFF - phi) * period if phi >= LIFT_OFF else dt0
                elif self.swing is None and self._too_early_in_walk(mode, t, dt0):
                    dt0 += period  # skipped: the other leg starts the walk
                for k in range(self.p.gait.lookahead_steps):
                    lifts.append((dt0 + k * period, side))
            lifts.sort()
            for t0, side in lifts[: self.p.gait.lookahead_steps]:
                if out and t0 < out[-1][2] - 1e-9:
                    continue
                tgt = self.walk_target(side, feet[OTHER[side]], v, 0.5 * period)
                out.append((side, t0, t0 + sw_T, tgt))
                feet[side] = tgt
        return out

    def _lift_ready(self, side: str, t: float, force: dict[str, float], inp: ExpertInput) -> bool:
        """Step-mode lift-off gate (timing adaptation): the swing of ``side`` starts once the stance
        sole carries ``lift_stance_load`` of the weight and the DCM error (previous tick, stance-foot
        frame) is within ``lift_dcm_tol``, or once it has waited ``max_lift_delay``."""
        g = self.p.gait
        if t - self.lift_cross_t.get(side, t) >= g.max_lift_delay - 1e-9:
            return True
        if self.ds_lift is not None and t < self.ds_lift - 0.5 * self.p.policy_dt:
            return False  # the double support's DCM transfer is still under way
        stride = float(np.hypot(*(self.step_target(side, self.feet[OTHER[side]], inp).pos[:2] - self.feet[side].pos[:2])))
        if stride > g.lift_gate_max_stride:
            return True  # long strides lift on time (a delay shortens their swing)
        st = self.feet[OTHER[side]]
        c, s_ = math.cos(st.yaw), math.sin(st.yaw)
        ex, ey = float(self.last_dxi[0]), float(self.last_dxi[1])
        fwd, lat = c * ex + s_ * ey, -s_ * ex + c * ey
        loaded = force[OTHER[side]] >= g.lift_stance_load * self.qp.mass * 9.81
        return loaded and abs(fwd) <= g.lift_dcm_tol[0] and abs(lat) <= g.lift_dcm_tol[1]

    def _delayed_step_duration(self, phi: float, period: float) -> float:
        """Swing time of a step lifted late by the gate: the nominal swing, ending by
        ``latest_touchdown`` of the step's phase (the double support before the next step)."""
        g = self.p.gait
        return max(min((TOUCH_DOWN - LIFT_OFF) * period, (g.latest_touchdown - phi) * period), g.min_swing_time)

    def _too_early_in_walk(self, mode: Mode, t: float, dt_lift: float) -> bool:
        """A walking lift-off ``dt_lift`` from now would leave less than ``GaitParams.start_shift_time``
        of double support since the walk began: that swing is skipped (timing adaptation at a start:
        the DCM needs that long to move over the stance foot; the other leg then leads)."""
        return mode == "walk" and self.walk_t0 is not None and t + dt_lift - self.walk_t0 < self.p.gait.start_shift_time

    def _anchor_ds(self, t: float, xi: np.ndarray) -> None:
        """Start a double-support DCM interpolation at the measured ξ (re-centring)."""
        self.ds_anchor = (t, xi.copy(), self.prev_xid_ref.copy())

    def _ss_segments(self, swings: list[tuple[str, float, float, FootState]], mode: Mode, period: float, t_from: float) -> tuple[list[ZmpSegment], dict[str, FootState]]:
        """ZMP segments from ``t_from`` (s from now) through the planned swings to rest."""
        feet = dict(self.feet)
        segs: list[ZmpSegment] = []
        for k, (side, t0, t1, tgt) in enumerate(swings):
            c_st = self.foot_centre(feet[OTHER[side]])
            segs.append(ZmpSegment(max(t1 - max(t0, t_from), 1e-3), c_st, c_st))
            feet[side] = tgt
            if k + 1 < len(swings):
                nxt = swings[k + 1]
                segs.append(ZmpSegment(max(nxt[1] - t1, 1e-3), c_st, self.foot_centre(feet[OTHER[nxt[0]]])))
            else:
                mid = 0.5 * (self.foot_centre(feet["left"]) + self.foot_centre(feet["right"]))
                land = (1.0 - TOUCH_DOWN) * period if mode == "step" else 0.1 * period
                segs.append(ZmpSegment(land, c_st, mid))
        last = segs[-1].p1 if segs else 0.5 * (self.foot_centre(feet["left"]) + self.foot_centre(feet["right"]))
        segs.append(ZmpSegment(1.0, last, last))
        return segs, feet

    def _dcm_plan(self, mode: Mode, inp: ExpertInput, t: float, period: float, omega: float, xi: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(ξ_ref, ξ̇_ref, p_ref) now.

        Single support: exact backward recursion over the planned ZMP (:func:`dcm_reference`).
        Double support: a cubic Hermite DCM from the measured ξ at the start of the double
        support (anchor) to the recursion's ξ at the next lift-off (or to the feet's middle at rest);
        p_ref = ξ_ref − ξ̇_ref/ω.
        """
        swings = self._future_swings(mode, inp, t, period)
        self._next_side = swings[0][0] if swings else None
        self._next_target = swings[0][3] if swings else None
        self._next_lift = swings[0][1] if swings else None
        if self.swing is not None:
            segs, _ = self._ss_segments(swings, mode, period, 0.0)
            return dcm_reference(segs, omega)
        next_side = swings[0][0] if swings else None
        if self.pending_anchor or next_side != self.ds_next_side:
            self._anchor_ds(t, xi)
            self.pending_anchor = False
        self.ds_next_side = next_side
        t_a, xi_a, xid_a = self.ds_anchor
        if mode == "walk" and self.p.gait.walk_ds_recursion and swings and swings[0][1] > 0.0:
            # walking: the short double support keeps the exact recursion over a ZMP line from
            # the foot that carried the last swing to the next stance foot
            side = swings[0][0]
            c_from, c_to = self.foot_centre(self.feet[side]), self.foot_centre(self.feet[OTHER[side]])
            t_lift = swings[0][1]
            frac = float(np.clip((t - t_a) / max(t + t_lift - t_a, 1e-6), 0.0, 1.0))
            p_now = c_from + frac * (c_to - c_from)
            segs, _ = self._ss_segments(swings, mode, period, t_lift)
            return dcm_reference([ZmpSegment(t_lift, p_now, c_to), *segs], omega)
        if swings:
            t_lift = swings[0][1]
            segs, _ = self._ss_segments(swings, mode, period, t_lift)
            xi_e, xid_e, _ = dcm_reference(segs, omega)
            T = t + t_lift - t_a
            g = self.p.gait
            if mode == "step" and g.ds_time_factor is not None:
                # a transfer the soles' CoP range cannot make by the nominal lift-off takes longer,
                # at most until the gate's last lift-off
                side = swings[0][0]
                t_nom = self.lift_cross_t[side] if self.lift_pending[side] else t + t_lift
                T_need = g.ds_time_factor * self._transfer_time(xi_a, xi_e, self.feet[OTHER[side]].yaw, omega)
                T = max(T, min(T_need, t_nom + g.max_lift_delay - t_a))
                self.ds_lift = t_a + T
        else:
            mid = 0.5 * (self.foot_centre(self.feet["left"]) + self.foot_centre(self.feet["right"]))
            xi_e, xid_e = mid, np.zeros(2)
            T = self.p.gait.settle_time
        T = max(T, 1e-3)
        tau = float(np.clip((t - t_a) / T, 0.0, 1.0))
        h00, h10, h01, h11 = 2 * tau**3 - 3 * tau**2 + 1, tau**3 - 2 * tau**2 + tau, -2 * tau**3 + 3 * tau**2, tau**3 - tau**2
        d00, d10, d01, d11 = 6 * tau**2 - 6 * tau, 3 * tau**2 - 4 * tau + 1, -6 * tau**2 + 6 * tau, 3 * tau**2 - 2 * tau
        xi_ref = h00 * xi_a + h10 * T * xid_a + h01 * xi_e + h11 * T * xid_e
        xid_ref = (d00 * xi_a + d10 * T * xid_a + d01 * xi_e + d11 * T * xid_e) / T
        if tau >= 1.0:
            xid_ref = xid_e if swings else np.zeros(2)
        return xi_ref, xid_ref, xi_ref - xid_ref / omega

    def _transfer_time(self, xi_a: np.ndarray, xi_e: np.ndarray, yaw: float, omega: float) -> float:
        """Shortest time (s) the LIPM takes ξ from ``xi_a`` to ``xi_e`` along each axis of the frame
        at ``yaw`` with the CoP held at the far edge of both soles' extent (less
        ``GaitParams.ds_cop_margin``); the larger of the two axes (inf: that edge is not behind ξ)."""
        R = rot_z(-yaw)[:2, :2]
        pts = self.qp.support_points_world()[:, :2] @ R.T
        lo, hi = pts.min(axis=0) + self.p.gait.ds_cop_margin, pts.max(axis=0) - self.p.gait.ds_cop_margin
        a, e = R @ xi_a, R @ xi_e
        b = np.where(e > a, lo, hi)  # the CoP edge behind ξ's motion
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.abs(e - b) / np.abs(a - b)
            tt = np.where(np.sign(a - b) == np.sign(e - b), np.log(np.maximum(ratio, 1.0)) / omega, np.inf)
        return float(np.max(tt))

    def _support_height(self, p_ref: np.ndarray) -> tuple[float, float]:
        """Sole height under the ZMP reference (blend of the stance feet) and the lower foot's."""
        f = self.feet
        if self.swing is not None:
            st = f[OTHER[self.swing.plan.side]]
            return float(st.pos[2]), float(st.pos[2])
        cl, cr = self.foot_centre(f["left"]), self.foot_centre(f["right"])
        d = cr - cl
        lam = float(np.clip(np.dot(p_ref - cl, d) / max(np.dot(d, d), 1e-9), 0.0, 1.0))
        z = (1.0 - lam) * f["left"].pos[2] + lam * f["right"].pos[2]
        return float(z), float(min(f["left"].pos[2], f["right"].pos[2]))

    # ---------------------------------------------------------------- QP tasks

    def _stepping_down(self, inp: ExpertInput) -> bool:
        """A discrete step down (by ``GaitParams.step_down_drop`` or more) is under way or next."""
        if self._mode != "step":
            return False
        tol = self.p.gait.step_down_drop
        if self.swing is not None:
            return float(self.swing.plan.start[2] - self.swing.plan.target[2]) >= tol
        if self._next_side is not None and self._next_target is not None:
            return float(self.feet[self._next_side].pos[2] - self._next_target.pos[2]) >= tol
        return False

    def _tasks(self, inp: ExpertInput, a_xy: np.ndarray, z_sup: float, z_low: float, swing_ref: SwingRef | None, com: np.ndarray, f_xy: np.ndarray | None = None) -> list[Task]:
        qp, wp = self.qp, self.p.wbc
        w = wp.weights
        tasks = [qp.com_xy_task(a_xy, w.com_xy_step_down if self._stepping_down(inp) else w.com_xy, f_xy)]
        # pelvis height above the support, capped by leg reach from the lower foot
        pel = qp.body_frame(self.cfg.base.link)
        z_cmd = z_sup + max(float(inp.command[H]), self.p.gait.min_height)
        # the reach cap may lower the pelvis by at most max_crouch (a short landing beats a collapse)
        z_des = max(min(z_cmd, self.height_cap(float(pel.pos[2]), self._next_target)), z_cmd - self.p.gait.max_crouch)
        # rate-limited reference (the cap and the support height jump at contact changes)
        g, dt = self.p.gait, self.p.policy_dt
        if self.z_ref is None:
            self.z_ref = float(pel.pos[2])
        dz = float(np.clip(z_des - self.z_ref, -g.pelvis_z_rate_down * dt, g.pelvis_z_rate * dt))
        self.z_ref += dz
        az = wp.pelvis_z.kp * (self.z_ref - pel.pos[2]) + wp.pelvis_z.kd * (dz / dt - pel.vel[2])
        if self.swing is not None or not wp.pelvis_z_acc_swing_only:
            az = _clip(float(az), *wp.pelvis_z_acc)
        tasks.append(qp.qdd_task("pelvis_z", pel.J[2:3], pel.dJqd[2:3], np.array([az]), w.pelvis_z))
        # pelvis level, heading = mean foot yaw
        yl, yr = self.feet["left"].yaw, self.feet["right"].yaw
        if self.swing is not None:
            ysw = yl if self.swing.plan.side == "left" else yr
            yst = yr if self.swing.plan.side == "left" else yl
            ysw = self.swing.plan.target_yaw
            heading = yst + 0.5 * float(wrap_angle(ysw - yst))
        else:
            heading = yl + 0.5 * float(wrap_angle(yr - yl))
        R_pel = rot_z(heading)
        e = rotation_error(R_pel, pel.rot)
        a = wp.pelvis_rot.kp * e - wp.pelvis_rot.kd * pel.vel[3:]
        tasks.append(qp.qdd_task("pelvis_rot", pel.J[3:], pel.dJqd[3:], a, w.pelvis_rot))
        # torso: roll, pitch in the heading frame, yaw relative to the pelvis
        tor = qp.site("trunk")
        R_tor = rot_z(heading + float(inp.command[YAW])) @ mat_from_rpy(np.array([inp.command[ROLL], inp.command[PITCH], 0.0]))
        e = rotation_error(R_tor, tor.rot)
        a = wp.torso_rot.kp * e - wp.torso_rot.kd * tor.vel[3:]
        tasks.append(qp.qdd_task("torso_rot", tor.J[3:], tor.dJqd[3:], a, w.torso_rot))
        # swing foot
        if swing_ref is not None:
            side = self.swing.plan.side
            fs = qp.site(f"{side}_foot")
            a_lin = swing_ref.acc + wp.swing.kp * (swing_ref.pos - fs.pos) + wp.swing.kd * (swing_ref.vel - fs.vel[:3])
            e = rotation_error(rot_z(swing_ref.yaw), fs.rot)
            a_ang = wp.swing.kp * e + wp.swing.kd * (np.array([0.0, 0.0, swing_ref.yaw_rate]) - fs.vel[3:])
            tasks.append(qp.qdd_task("swing", fs.J, fs.dJqd, np.concatenate([a_lin, a_ang]), w.swing))
        # posture
        q, qd = qp.q, qp.qd
        q_ref = self.q_nominal.copy()
        if self.arm_target is not None:
            q_ref[self.idx_arms] = self.arm_target
        qdd_ref = wp.posture.kp * (q_ref - q) - wp.posture.kd * qd
        # legs: stiffness scaled (their q0 is far from stance postures on uneven footholds)
        target = wp.leg_posture_kp_scale_step if self._mode == "step" else wp.leg_posture_kp_scale
        if self.leg_scale is None:
            self.leg_scale = target
        # softening is immediate; stiffening back (after a step) is blended
        a = 1.0 if target < self.leg_scale else min(1.0, self.p.policy_dt / wp.leg_posture_blend_time)
        self.leg_scale += a * (target - self.leg_scale)
        scale = self.leg_scale
        # damping follows the same blend between the stand/walk and the stepping values
        span = wp.leg_posture_kp_scale_step - wp.leg_posture_kp_scale
        frac = float(np.clip((scale - wp.leg_posture_kp_scale) / span, 0.0, 1.0)) if span != 0.0 else float(self._mode == "step")
        kd = wp.posture.kd + frac * (wp.leg_posture_kd_step - wp.posture.kd)
        qdd_ref[self.idx_legs] = scale * wp.posture.kp * (q_ref - q)[self.idx_legs] - kd * qd[self.idx_legs]
        for idx, wt, name in ((self.idx_legs, w.posture_legs, "posture_legs"), (self.idx_waist, w.posture_waist, "posture_waist"), (self.idx_arms, w.posture_arms, "posture_arms")):
            tasks.append(qp.joint_task(name, idx, qdd_ref[idx], wt))
        if w.ang_momentum > 0.0:
            tasks.append(qp.ang_momentum_task(com, w.ang_momentum))
        tasks.extend(self.hand_tasks)
        return tasks
