"""Stage 1 of the tick: the contact and phase state machine.

A swing begins at its lift-off crossing (φ passing ``LIFT_OFF``) and, once begun, keeps its own
clock (the phase rate at lift-off), so a stop command mid-swing finishes the step; the expert keeps to
the command's phase clock, so the phase a student observes is the phase being executed. In step mode
an optional lift-off gate (``max_lift_delay`` > 0) holds the swing (a loaded stance sole, a small DCM
error, the double support's DCM transfer done) for at most that long. A swing ends at a detected
touch-down (from 0.8 of its progress on, or at any light contact once its time is over).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from strider_plan.planning.swing import LIFT_OFF, TOUCH_DOWN
from strider_plan.robots.config import SIDES

from .command import ExpertInput, Mode
from .geometry import OTHER, FootState
from .swing import ActiveSwing, SwingPlanner

__all__ = ["PhaseParams", "ContactPhase"]


@dataclass(frozen=True)
class PhaseParams:
    """Timing of lift-off and touch-down (times in s, forces in N)."""

    step_duration: float = 1.0  #: discrete step duration when the phase rate is unknown
    gait_period: float = 0.8  #: walking period (a left and a right swing) when the phase rate is unknown
    touchdown_force: float = 40.0  #: vertical sole force that counts as contact
    early_contact_s: float = 0.8  #: swing progress after which a detected contact ends the swing
    light_contact_force: float = 5.0  #: sole force that ends a swing once its planned time is over
    min_swing_time: float = 0.12  #: a lift-off delayed past this remaining swing time is skipped
    start_shift_time: float = 0.3  #: a walk's first swing needs this much double support after the walk command
    max_lift_delay: float = 0.0  #: step mode: the longest the lift-off gate may hold a swing past its phase (0: none, the expert keeps to the command's phase clock; 0.3 before Session 7)
    lift_gate_max_stride: float = 0.35  #: step mode: only swings moving the foot at most this far (m) wait for load and DCM error
    lift_stance_load: float = 0.6  #: step mode: fraction of the weight the stance sole carries before a lift-off
    lift_dcm_tol: tuple[float, float] = (0.04, 0.015)  #: step mode: |ξ − ξ_ref| (forward, lateral in the stance-foot frame, m) allowed at lift-off
    latest_touchdown: float = 1.0  #: step mode: a swing delayed by the gate lands by this phase of its step


class ContactPhase:
    """Which foot swings: lift-off crossings, the step-mode gate, touch-down detection; the feet's
    last known poses (``feet``) and the active swing (``swing``)."""

    def __init__(self, params: PhaseParams, weight: float, policy_dt: float) -> None:
        self.p, self.weight, self.dt = params, weight, policy_dt
        self.reset()

    def reset(self) -> None:
        self.feet: dict[str, FootState] | None = None
        self.swing: ActiveSwing | None = None
        self.prev_phase: np.ndarray | None = None
        self.prev_time: float | None = None
        self.phase_rate_est: float | None = None
        self.walk_t0: float | None = None  #: time the current walk began (from stand or step)
        self.last_mode: Mode = "stand"
        self.lift_pending = {side: False for side in SIDES}
        self.lift_cross_t: dict[str, float] = {}  #: time of each pending lift-off crossing
        self.lift_delays: list[float] = []  #: step-mode lift-off delays applied by the gate (s)
        self.last_touchdown: tuple[str, float] | None = None

    # ---------------------------------------------------------------- timing

    def period(self, inp: ExpertInput, t: float, mode: Mode) -> float:
        """The gait's period now (s): from ``inp.phase_rate``, else estimated from successive phases."""
        if mode == "walk" and self.last_mode != "walk":
            self.walk_t0 = t
        default = 1.0 / (self.p.gait_period if mode == "walk" else self.p.step_duration)
        if inp.phase_rate is not None:
            rate = float(inp.phase_rate)
        else:
            if self.prev_phase is not None and self.prev_time is not None and t > self.prev_time:
                dphi = np.maximum.reduce((inp.phase - self.prev_phase) % 1.0)
                if 0.0 < dphi < 0.5:
                    self.phase_rate_est = float(dphi / (t - self.prev_time))
            rate = self.phase_rate_est if self.phase_rate_est else default
        return 1.0 / rate

    def too_early_in_walk(self, mode: Mode, t: float, dt_lift: float) -> bool:
        """A walking lift-off ``dt_lift`` from now would leave less than ``start_shift_time`` of double
        support since the walk began: that swing is skipped (the other leg then leads)."""
        return mode == "walk" and self.walk_t0 is not None and t + dt_lift - self.walk_t0 < self.p.start_shift_time

    def delayed_step_duration(self, phi: float, period: float) -> float:
        """Swing time of a step lifted late by the gate: the nominal swing, ending by
        ``latest_touchdown`` of the step's phase."""
        p = self.p
        return max(min((TOUCH_DOWN - LIFT_OFF) * period, (p.latest_touchdown - phi) * period), p.min_swing_time)

    # ---------------------------------------------------------------- the gate

    def lift_ready(self, side: str, t: float, force: dict[str, float], target: FootState, ds_lift: float | None, last_dxi: np.ndarray) -> bool:
        """Step-mode lift-off gate: the swing of ``side`` (to ``target``) starts once the double
        support's DCM transfer is done (``ds_lift``), the stance sole carries ``lift_stance_load`` of the
        weight and the DCM error of the previous tick is within ``lift_dcm_tol``, or once it has waited
        ``max_lift_delay``."""
        p = self.p
        if t - self.lift_cross_t.get(side, t) >= p.max_lift_delay - 1e-9:
            return True
        if ds_lift is not None and t < ds_lift - 0.5 * self.dt:
            return False
        stride = float(np.hypot(*(target.pos[:2] - self.feet[side].pos[:2])))
        if stride > p.lift_gate_max_stride:
            return True  # long strides lift on time (a delay shortens their swing)
        st = self.feet[OTHER[side]]
        c, s_ = math.cos(st.yaw), math.sin(st.yaw)
        ex, ey = float(last_dxi[0]), float(last_dxi[1])
        fwd, lat = c * ex + s_ * ey, -s_ * ex + c * ey
        loaded = force[OTHER[side]] >= p.lift_stance_load * self.weight
        return loaded and abs(fwd) <= p.lift_dcm_tol[0] and abs(lat) <= p.lift_dcm_tol[1]

    # ---------------------------------------------------------------- the tick

    def update(
        self, inp: ExpertInput, mode: Mode, t: float, period: float, measured: dict[str, FootState], force: dict[str, float], planner: SwingPlanner, ds_lift: float | None, last_dxi: np.ndarray
    ) -> bool:
        """Start a swing at its lift-off (planned by ``planner``), end one at its touch-down; stance feet
        take their measured poses. True when a swing touched down this tick."""
        p = self.p
        if self.feet is None:
            self.feet = measured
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
                stance = self.feet[OTHER[side]]
                if mode == "step" and not self.lift_ready(side, t, force, planner.step_target(side, stance, inp), ds_lift, last_dxi):
                    continue  # the double support goes on
                self.lift_pending[side] = False
                # a lift-off delayed by a late touch-down keeps the gait's touch-down time; one held
                # by the step-mode gate may land as late as latest_touchdown
                end = p.latest_touchdown if mode == "step" else TOUCH_DOWN
                remaining = (end - phase_now[side]) * period
                if remaining < p.min_swing_time or self.too_early_in_walk(mode, t, 0.0):
                    continue
                plan = planner.plan(side, inp, mode, stance, measured[side], period)
                late = (phase_now[side] - LIFT_OFF) * period
                if late <= self.dt:  # on time: keep the exact clock
                    self.swing = ActiveSwing(plan, t - late, (TOUCH_DOWN - LIFT_OFF) * period, mode)
                elif mode == "step":  # delayed by the gate: the full swing, touch-down later
                    self.lift_delays.append(late)
                    self.swing = ActiveSwing(plan, t, self.delayed_step_duration(phase_now[side], period), mode)
                else:
                    self.swing = ActiveSwing(plan, t, remaining, mode)
                break
        touched = False
        if self.swing is not None:
            side = self.swing.plan.side
            s = self.swing.progress(t)
            light = force[side] > p.light_contact_force and s >= 1.0
            if (force[side] > p.touchdown_force and s >= p.early_contact_s) or light:
                self.feet[side] = measured[side]
                self.swing = None
                self.last_touchdown = (side, t)
                touched = True
        self.last_mode = mode
        for s in SIDES:  # stance feet track their measured pose (they do not slide in the model)
            if self.swing is None or self.swing.plan.side != s:
                self.feet[s] = measured[s]
        return touched

    def stance(self) -> dict[str, bool]:
        """Which feet are in stance now."""
        return {s: self.swing is None or self.swing.plan.side != s for s in SIDES}

    def end_tick(self, inp: ExpertInput, t: float) -> None:
        """Remember this tick's phases (the next tick's crossings and rate estimate)."""
        self.prev_phase = inp.phase.copy()
        self.prev_time = t
