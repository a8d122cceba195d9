"""Model-based whole-body expert: stand, walk (velocity mode) and discrete steps (foothold mode).

One 50 Hz tick (:meth:`LocomotionExpert.act_state`) runs these stages in order, each a module with
its own typed parameters (:class:`~.config.ExpertParams`):

0. capture step (:mod:`.capture`): standing, a DCM outside the soles turns the input into a step;
1. contact and phase state machine (:mod:`.phase`): lift-off crossings, the step-mode gate, touch-down;
2. swing planner (:mod:`.swing`): footholds, the swing's path window and reference;
3. DCM planner and step adaptation (:mod:`.dcm`): ZMP plan → ξ_ref, the ZMP command;
4. load observer (:mod:`.load`): the external force estimate and its compensation;
5. task builder (:mod:`.tasks`): CoM, pelvis height under the reach cap, orientations, swing, posture;
6. the inverse-dynamics QP (:mod:`.wbc`);
7. the predictive PD target (:mod:`.predictive_pd`).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from strider_plan.frames import yaw_of_mat
from strider_plan.robots.config import SIDES, RobotConfig

from .capture import CaptureStep
from .command import ExpertInput, H, Mode, infer_mode
from .config import ExpertParams
from .dcm import DcmPlanner, lipm_omega, zmp_command
from .geometry import FootState, RobotGeometry, mid_yaw, rotation_error, yaw_rotation
from .load import LoadObserver
from .phase import ContactPhase
from .predictive_pd import predictive_pd_target
from .swing import ActiveSwing, SwingPlanner, SwingRef
from .tasks import TORSO_SITE, TaskBuilder
from .wbc import QPFailure, WbcSolution, WholeBodyQP

__all__ = ["FootState", "ActiveSwing", "LocomotionExpert", "ExpertDebug", "rotation_error"]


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
        self.gravity = float(-model.opt.gravity[2])  #: gravity acceleration (m/s², the model's)
        weight = self.qp.mass * self.gravity
        self.kp, self.kd = cfg.kp, cfg.kd
        self.geo = RobotGeometry.from_model(cfg, model, params.tasks.reach_ratio)
        self.idx_legs, self.idx_waist, self.idx_arms = self.geo.idx_legs, self.geo.idx_waist, self.geo.idx_arms
        self.arm_target: np.ndarray | None = None  #: set by the upper expert (cfg.upper_joints order)
        self.phase = ContactPhase(params.phase, weight, params.policy_dt)
        self.swing_planner = SwingPlanner(params.swing, cfg.step_model, params.policy_dt, cfg.feet.sole.l_r + cfg.feet.sole.l_f)
        self.dcm = DcmPlanner(params.dcm, self.phase, self.swing_planner, cfg.feet.sole, cfg.step_model)
        self.load = LoadObserver(params.load, self.qp.mass, self.qp.gravity)
        self.tasks = TaskBuilder(params.tasks, self.qp, self.geo, self.phase, self.dcm, params.policy_dt, weight)
        self.capture = CaptureStep(params.capture, cfg.feet.sole, cfg.step_model, params.policy_dt)
        self._tick_sites = (*(f"{s}_foot" for s in SIDES), TORSO_SITE)
        self.reset()

    def reset(self) -> None:
        """Forget contacts, swings and timing (call at an episode start)."""
        for stage in (self.capture, self.phase, self.swing_planner, self.dcm, self.load, self.tasks):
            stage.reset()
        self.last_dxi = np.zeros(2)  #: ξ − ξ_ref of the previous tick (the lift-off gate reads it)
        self.debug: ExpertDebug | None = None
        self.qp_failures = 0  #: ticks whose QP failed (the posture was held instead)
        self.holding: tuple[str, ...] = ()  #: hands holding a carried object (set by the caller each tick)
        self.payload_mass: float | None = None  #: known mass (kg) of the held object (privileged, set by the caller): modelled at the holding hands instead of the estimated load

    @property
    def feet(self) -> dict[str, FootState] | None:
        """The feet's last known poses (stance feet: measured this tick)."""
        return self.phase.feet

    @property
    def swing(self) -> ActiveSwing | None:
        """The swing under way."""
        return self.phase.swing

    @property
    def lift_delays(self) -> list[float]:
        """Step-mode lift-off delays applied by the gate (s)."""
        return self.phase.lift_delays

    def foot_contact_force(self, data: mujoco.MjData) -> dict[str, float]:
        """Vertical contact force (N) on each sole, from the caller's contacts."""
        out = {s: 0.0 for s in SIDES}
        if data.ncon == 0:
            return out
        side = self.geo.geom_side[data.contact.geom[: data.ncon]].max(axis=1)  # -1: no sole in the pair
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
        solve: bool = True,
    ) -> np.ndarray | None:
        """As :meth:`act`, from a MuJoCo ``qpos``/``qvel`` of this model and the vertical contact
        force (N) on each sole. ``foot_force3`` (2, 3): total contact force on each foot (world;
        left, right) feeds the external-load estimate (:mod:`.load`); without it no load is
        compensated. ``solve=False`` advances every stage's state (phases, swing, DCM anchors,
        load estimate, height reference) exactly as a labelled tick does, without the QP, and returns
        ``None``: a trainer may label a subset of the ticks of a rollout it drives itself."""
        qp, ph = self.qp, self.phase
        qp.update(qpos, qvel)
        qp.prefetch(self._tick_sites, (self.geo.base_link,))  # the frames every tick reads, in one batch
        known_payload = bool(self.holding) and bool(self.payload_mass)
        if known_payload:
            for side in self.holding:
                hs = qp.site(f"{side}_hand")
                qp.add_point_mass(hs.J[:3], hs.dJqd[:3], self.payload_mass / len(self.holding))
        com, comv = qp.com()
        h_cmd = max(float(inp.command[H]), self.p.tasks.min_height)
        omega = lipm_omega(self.gravity, max(h_cmd - self.geo.pelvis_com_offset, 0.3))
        xi = com[:2] + comv[:2] / omega

        # 0. the capture step
        inp = self.capture.input(inp, infer_mode(inp), xi, omega, ph.feet, ph.swing is not None)
        mode = infer_mode(inp)
        measured = self.measured_feet()

        # 1-2. contacts, phases and the swing
        period = ph.period(inp, t, mode)
        if ph.update(inp, mode, t, period, measured, sole_force, self.swing_planner, self.dcm.ds_lift, self.last_dxi):
            self.dcm.on_touchdown()
        stance = ph.stance()
        if ph.swing is not None and ph.swing.start_tilt is None:  # the first swing tick: the sole as it lifts
            sw = ph.swing
            sw.start_tilt = rotation_error(qp.site(f"{sw.plan.side}_foot").rot, yaw_rotation(sw.plan.start_yaw))

        # 3. ZMP plan and DCM
        xi_ref, _, p_ref = self.dcm.reference(mode, inp, t, period, omega, xi, qp.support_points_world)
        # 4. external load
        known = self.payload_mass is not None and self.payload_mass > 0.0  # in the dynamics already
        f_hand, f_xy = self.load.update(t, comv, foot_force3, mode, bool(self.holding), known)
        if f_xy is not None:
            shift = self.load.dcm_shift(f_xy, omega)
            xi_ref, p_ref = xi_ref + shift, p_ref + shift
        z_sup = self.tasks.support_height(p_ref)
        heading = mid_yaw(ph.feet["left"].yaw, ph.feet["right"].yaw)  # the feet's mean yaw
        p_cmd = zmp_command(xi, xi_ref, p_ref, omega, self.p.dcm.dcm_gain) + self.dcm.integral_term(mode, xi - xi_ref, self.p.policy_dt, heading)
        swing_ref = None
        if ph.swing is not None:
            sw = ph.swing
            s = sw.progress(t)
            if sw.mode == "walk" and s < self.p.dcm.adapt_until:
                self.dcm.adapt_step(sw, xi, xi_ref, p_ref, omega, max(sw.t_lift + sw.duration - t, 0.0))
            swing_ref = self.swing_planner.reference(sw, s)
        a_xy = omega**2 * (com[:2] - p_cmd)

        # 5-6. tasks and the QP
        tasks = self.tasks.build(inp, mode, a_xy, z_sup, swing_ref, self.arm_target, f_xy, self.tasks.zmp_outside(mode, p_cmd, stance))
        if not solve:
            self.last_dxi = xi - xi_ref
            ph.end_tick(inp, t)
            return None
        qfrc_ext = LoadObserver.generalized_force(qp, self.holding, f_hand, f_xy)
        try:
            free = [self.idx_waist, self.idx_arms] + [self.geo.leg_idx[s] for s in SIDES if not stance[s]]
            sol = qp.solve(stance, tasks, np.concatenate(free), self.tasks.load_caps(t, stance), qfrc_ext, self.tasks.total_load_cap(mode))
        except QPFailure:
            # No feasible solution (e.g. a fallen robot): hold the current posture, counted.
            self.qp_failures += 1
            ph.end_tick(inp, t)
            return qp.q
        # 7. the PD target
        q_target = predictive_pd_target(qp.q, qp.qd, sol.qdd_joints, sol.tau, self.kp, self.kd, self.p.policy_dt)
        self.debug = ExpertDebug(mode, stance, p_ref, p_cmd, xi, xi_ref, com, comv, swing_ref, sol, a_xy)
        self.last_dxi = xi - xi_ref
        ph.end_tick(inp, t)
        return q_target
