"""Stage 3 of the tick: the DCM planner and step adaptation.

The ZMP is planned over the next swings (sole centres, double-support lines, rest at the end); the
divergent component of motion (DCM) reference follows from it.

LIPM: ξ = c + ċ/ω, ξ̇ = ω (ξ − p). For a ZMP moving linearly over a segment of duration T from
p0 to p1 (ṗ = (p1 − p0)/T) the exact solution is
ξ(t) = p(t) + ṗ/ω + (ξ(T) − p1 − ṗ/ω) e^{ω (t − T)}; the plan ends at rest (ξ = p), and the
recursion runs backwards to the current time. Feedback: p_cmd = p_ref + (1 + k/ω)(ξ − ξ_ref).

Single support: the exact backward recursion. Double support: a cubic Hermite DCM from the measured ξ
at its start (the anchor) to the recursion's ξ at the next lift-off (re-centring); in step mode it
lasts at least ``ds_time_factor`` × the shortest transfer the soles' CoP range allows. Walking swings
move their foothold by the DCM error predicted at touch-down (the ankle's share removed).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from strider_plan.frames import frame_to_world_xy, world_to_frame_xy
from strider_plan.planning.swing import LIFT_OFF, TOUCH_DOWN
from strider_plan.robots.config import SIDES, SoleConfig, StepModelConfig

from .command import VEL, ExpertInput, Mode
from .geometry import LAT_SIGN, OTHER, FootState, clip, norm, to_world_xy, yaw_rotation
from .phase import ContactPhase
from .swing import ActiveSwing, SwingPlanner

__all__ = ["DcmParams", "DcmPlanner", "PlannedSwing", "ZmpSegment", "dcm_reference", "zmp_command", "lipm_omega"]


@dataclass(frozen=True)
class DcmParams:
    """ZMP plan, DCM feedback and step adaptation (lengths in m, times in s)."""

    dcm_gain: float = 3.0  #: k of p_cmd = p_ref + (1 + k/ω)(ξ − ξ_ref)
    zmp_forward: float = 0.035  #: ZMP reference ahead of the foot frame (the sole centre)
    lookahead_steps: int = 4  #: walking footsteps planned ahead for the DCM reference
    settle_time: float = 0.4  #: double support to the feet's middle when no step follows
    ds_time_factor: float = 1.3  #: step mode with a lift-off gate (PhaseParams.max_lift_delay > 0): the double support lasts at least this × the shortest DCM transfer the soles' CoP range allows
    ds_cop_margin: float = 0.01  #: ... the soles' CoP extent is taken this far inside their edges
    adapt_until: float = 0.7  #: walking footholds follow the DCM error until this swing progress
    adapt_predict_steps: int = 8  #: sub-steps of the LIPM prediction of the touch-down DCM error under the clipped ankle law
    cop_margin: float = 0.015  #: ... the ankle's CoP is clipped this far inside the stance sole
    max_adapt: float = 0.25  #: largest DCM step adaptation (the step model's lateral reach and the no-crossing rule still bound the foothold)
    walk_zmp_inward: float = 0.0  #: walking: the single-support ZMP reference this far inside the sole centre, toward the other foot (less lateral sway)
    walk_zmp_roll: float = 0.0  #: walking: the single-support ZMP reference travels heel to toe by this × v_x,cmd × the swing time (1: at the commanded speed)
    walk_zmp_roll_max: float = 0.14  #: ... at most this far in all (centred on the sole centre)
    walk_dcm_integral: float = 0.0  #: walking: k_i (1/s) of an integral term on the forward DCM error, p_cmd += k_i ∫(ξ − ξ_ref)·u dt · u, u the heading (a persistent DCM error makes a velocity bias)
    walk_dcm_integral_max: float = 0.03  #: ... that term's largest size (m)


def lipm_omega(gravity: float, com_height: float) -> float:
    """ω = √(g / z_c) for gravity ``g`` (m/s²) and the CoM height above the support (m)."""
    if com_height <= 0.0:
        raise ValueError(f"CoM height above the support must be positive, got {com_height}")
    return math.sqrt(gravity / com_height)


class PlannedSwing(NamedTuple):
    """An upcoming swing: side, start and end time (s from now), target."""

    side: str
    t0: float
    t1: float
    target: FootState


@dataclass(frozen=True)
class ZmpSegment:
    """The ZMP moves linearly from ``p0`` to ``p1`` (xy, world) over ``duration`` seconds."""

    duration: float
    p0: np.ndarray
    p1: np.ndarray


def dcm_reference(segments: list[ZmpSegment], omega: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(ξ_ref, ξ̇_ref, p_ref) at the start of the first segment; the last segment ends at rest."""
    if not segments:
        raise ValueError("a ZMP plan needs at least one segment")
    # per axis in scalar arithmetic (the hot path): the vector recursion's operations, in its order
    x, y = np.asarray(segments[-1].p1, dtype=float).tolist()
    for seg in reversed(segments):
        T = max(seg.duration, 1e-9)
        E = np.exp(-omega * T)
        (a0, a1), (b0, b1) = np.asarray(seg.p0, dtype=float).tolist(), np.asarray(seg.p1, dtype=float).tolist()
        d0, d1 = (b0 - a0) / T, (b1 - a1) / T
        x, y = a0 + d0 / omega + (x - b0 - d0 / omega) * E, a1 + d1 / omega + (y - b1 - d1 / omega) * E
    xi = np.array([x, y])
    p_ref = np.asarray(segments[0].p0, dtype=float)
    return xi, omega * (xi - p_ref), p_ref


def zmp_command(xi: np.ndarray, xi_ref: np.ndarray, p_ref: np.ndarray, omega: float, gain: float) -> np.ndarray:
    """p_cmd = p_ref + (1 + k/ω)(ξ − ξ_ref)."""
    return p_ref + (1.0 + gain / omega) * (xi - xi_ref)


class DcmPlanner:
    """(ξ_ref, ξ̇_ref, p_ref) each tick from the contact state and the command; step adaptation.

    ``next_side``, ``next_target``, ``next_lift`` (s from now) describe the first planned swing after
    each :meth:`reference`; ``ds_lift`` is the world time the double support's transfer allows the
    lift-off (step mode)."""

    def __init__(self, params: DcmParams, phase: ContactPhase, planner: SwingPlanner, sole: SoleConfig, step_model: StepModelConfig) -> None:
        self.p, self.phase, self.planner, self.sole, self.sm = params, phase, planner, sole, step_model
        self.reset()

    def reset(self) -> None:
        #: double-support DCM anchor: (time, ξ, ξ̇) where the current double support began
        self.ds_anchor: tuple[float, np.ndarray, np.ndarray] | None = None
        self.ds_next_side: str | None = None
        self.ds_lift: float | None = None
        self.prev_mode: Mode | None = None
        self.prev_xid_ref = np.zeros(2)
        self.pending_anchor = False
        self.next_side: str | None = None
        self.next_target: FootState | None = None
        self.next_lift: float | None = None
        self.zmp_rate = np.zeros(2)  #: ṗ_ref of the current single support (xy, m/s; walking ZMP roll)
        self.err_int = 0.0  #: ∫(ξ − ξ_ref)·u dt while walking, u the heading (m s)
        self.cop_bias = np.zeros(2)  #: this tick's walking integral term (xy, m): the ankle law's CoP offset

    def integral_term(self, mode: Mode, err: np.ndarray, dt: float, heading: float) -> np.ndarray:
        """The walking integral term k_i ∫(ξ − ξ_ref)·u dt · u added to p_cmd, u the unit vector of
        ``heading`` (the forward DCM error only: a turning walk's lateral error alternates and would
        wind up in a frame that turns; ``walk_dcm_integral``, its size clipped to
        ``walk_dcm_integral_max``); zero and reset outside walking."""
        g = self.p
        u = np.array([math.cos(heading), math.sin(heading)])
        if mode != "walk" or g.walk_dcm_integral <= 0.0:
            self.err_int = 0.0
        else:
            lim = g.walk_dcm_integral_max / g.walk_dcm_integral
            self.err_int = clip(self.err_int + float(err @ u) * dt, -lim, lim)
        self.cop_bias = g.walk_dcm_integral * self.err_int * u
        return self.cop_bias

    def on_touchdown(self) -> None:
        """A swing landed: the next double support re-anchors its DCM."""
        self.ds_lift = None
        self.pending_anchor = True

    def foot_centre(self, f: FootState) -> np.ndarray:
        """ZMP reference point of a foot (xy): the sole centre ahead of the foot frame."""
        return to_world_xy(self.p.zmp_forward, 0.0, f.pos, f.yaw)

    def ss_points(self, side: str, f: FootState, v: np.ndarray | None, sw_T: float) -> tuple[np.ndarray, np.ndarray]:
        """Start and end (xy, world) of the single-support ZMP reference on ``side``'s sole ``f``:
        the sole centre; walking (``v`` the velocity command) ``walk_zmp_inward`` toward the other
        foot and travelling heel to toe by ``walk_zmp_roll`` × v_x × ``sw_T``."""
        g = self.p
        if v is None or (g.walk_zmp_inward == 0.0 and g.walk_zmp_roll == 0.0):
            c = self.foot_centre(f)
            return c, c
        half = 0.5 * clip(g.walk_zmp_roll * float(v[0]) * sw_T, -g.walk_zmp_roll_max, g.walk_zmp_roll_max)
        y = -LAT_SIGN[side] * g.walk_zmp_inward
        return to_world_xy(g.zmp_forward - half, y, f.pos, f.yaw), to_world_xy(g.zmp_forward + half, y, f.pos, f.yaw)

    # ---------------------------------------------------------------- ZMP plan

    def future_swings(self, mode: Mode, inp: ExpertInput, t: float, period: float) -> list[PlannedSwing]:
        """Upcoming swings, current first."""
        ph, pl = self.phase, self.planner
        out: list[PlannedSwing] = []
        feet = dict(ph.feet)
        sw_T = (TOUCH_DOWN - LIFT_OFF) * period
        if ph.swing is not None:
            sw = ph.swing
            t0 = sw.t_lift - t
            out.append(PlannedSwing(sw.plan.side, t0, t0 + sw.duration, sw.nominal))
            feet[sw.plan.side] = out[-1][3]
        if mode == "step":
            side = inp.swing_side()
            if ph.swing is None and side is not None:
                phi = float(inp.phase[SIDES.index(side)])
                if phi < LIFT_OFF:
                    t0 = (LIFT_OFF - phi) * period
                    out.append(PlannedSwing(side, t0, t0 + sw_T, pl.step_target(side, feet[OTHER[side]], inp)))
                elif ph.lift_pending[side]:  # held by the lift-off gate: lifts as soon as ready
                    out.append(PlannedSwing(side, 0.0, ph.delayed_step_duration(phi, period), pl.step_target(side, feet[OTHER[side]], inp)))
        elif mode == "walk":
            v = inp.command[VEL]
            # lift-off times of each leg after now (or after the current swing)
            lifts = []
            for i, side in enumerate(SIDES):
                phi = float(inp.phase[i])
                dt0 = ((LIFT_OFF - phi) % 1.0) * period
                if ph.swing is not None and ph.swing.plan.side == side:
                    dt0 = (1.0 + LIFT_OFF - phi) * period if phi >= LIFT_OFF else dt0
                elif ph.swing is None and ph.too_early_in_walk(mode, t, dt0):
                    dt0 += period  # skipped: the other leg starts the walk
                for k in range(self.p.lookahead_steps):
                    lifts.append((dt0 + k * period, side))
            lifts.sort()
            for t0, side in lifts[: self.p.lookahead_steps]:
                if out and t0 < out[-1][2] - 1e-9:
                    continue
                tgt = pl.walk_target(side, feet[OTHER[side]], v, 0.5 * period)
                out.append(PlannedSwing(side, t0, t0 + sw_T, tgt))
                feet[side] = tgt
        return out

    def _ss_segments(self, swings: list[PlannedSwing], mode: Mode, period: float, t_from: float, v: np.ndarray | None = None) -> list[ZmpSegment]:
        """ZMP segments from ``t_from`` (s from now) through the planned swings to rest; walking
        (``v`` the velocity command) shapes the single supports (:meth:`ss_points`)."""
        feet = dict(self.phase.feet)
        segs: list[ZmpSegment] = []
        sw_T = (TOUCH_DOWN - LIFT_OFF) * period
        for k, (side, t0, t1, tgt) in enumerate(swings):
            st = OTHER[side]
            a, b = self.ss_points(st, feet[st], v, sw_T)
            t_s = max(t0, t_from)
            if t_s > t0 and t1 > t0:  # under way: the reference starts where it is now
                a = a + (b - a) * min((t_s - t0) / (t1 - t0), 1.0)
            segs.append(ZmpSegment(max(t1 - t_s, 1e-3), a, b))
            feet[side] = tgt
            if k + 1 < len(swings):
                nxt = swings[k + 1]
                segs.append(ZmpSegment(max(nxt[1] - t1, 1e-3), b, self.ss_points(OTHER[nxt[0]], feet[OTHER[nxt[0]]], v, sw_T)[0]))
            else:
                mid = 0.5 * (self.foot_centre(feet["left"]) + self.foot_centre(feet["right"]))
                land = (1.0 - TOUCH_DOWN) * period if mode == "step" else 0.1 * period
                segs.append(ZmpSegment(land, b, mid))
        last = segs[-1].p1 if segs else 0.5 * (self.foot_centre(feet["left"]) + self.foot_centre(feet["right"]))
        segs.append(ZmpSegment(1.0, last, last))
        return segs

    def _anchor(self, t: float, xi: np.ndarray) -> None:
        """Start a double-support DCM interpolation at the measured ξ (re-centring)."""
        self.ds_anchor = (t, xi.copy(), self.prev_xid_ref.copy())

    def reference(self, mode: Mode, inp: ExpertInput, t: float, period: float, omega: float, xi: np.ndarray, support_points: Callable[[], np.ndarray]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(ξ_ref, ξ̇_ref, p_ref) now; ``support_points()`` gives both soles' contact points (world).

        Single support: exact backward recursion over the planned ZMP (:func:`dcm_reference`).
        Double support: a cubic Hermite DCM from the anchor to the recursion's ξ at the next
        lift-off (or to the feet's middle at rest); p_ref = ξ_ref − ξ̇_ref/ω.
        """
        if self.ds_anchor is None or mode != self.prev_mode:
            self._anchor(t, xi)
        out = self._reference(mode, inp, t, period, omega, xi, support_points)
        self.prev_mode = mode
        self.prev_xid_ref = out[1]
        return out

    def _reference(self, mode: Mode, inp: ExpertInput, t: float, period: float, omega: float, xi: np.ndarray, support_points: Callable[[], np.ndarray]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        ph = self.phase
        swings = self.future_swings(mode, inp, t, period)
        self.next_side = swings[0][0] if swings else None
        self.next_target = swings[0][3] if swings else None
        self.next_lift = swings[0][1] if swings else None
        v = inp.command[VEL] if mode == "walk" else None
        if ph.swing is not None:
            segs = self._ss_segments(swings, mode, period, 0.0, v)
            self.zmp_rate = (segs[0].p1 - segs[0].p0) / segs[0].duration
            return dcm_reference(segs, omega)
        self.zmp_rate = np.zeros(2)
        next_side = swings[0][0] if swings else None
        if self.pending_anchor or next_side != self.ds_next_side:
            self._anchor(t, xi)
            self.pending_anchor = False
        self.ds_next_side = next_side
        t_a, xi_a, xid_a = self.ds_anchor
        g = self.p
        if mode == "walk" and swings and swings[0][1] > 0.0:
            # walking: the short double support keeps the exact recursion over a ZMP line from the
            # foot that carried the last swing to the next stance foot, so the DCM error is not
            # forgotten at the touch-down (the next foothold's adaptation sees all of it)
            side = swings[0][0]
            sw_T = (TOUCH_DOWN - LIFT_OFF) * period
            c_from = self.ss_points(side, ph.feet[side], v, sw_T)[1]
            c_to = self.ss_points(OTHER[side], ph.feet[OTHER[side]], v, sw_T)[0]
            t_lift = swings[0][1]
            frac = float(clip((t - t_a) / max(t + t_lift - t_a, 1e-6), 0.0, 1.0))
            p_now = c_from + frac * (c_to - c_from)
            segs = self._ss_segments(swings, mode, period, t_lift, v)
            return dcm_reference([ZmpSegment(t_lift, p_now, c_to), *segs], omega)
        if swings:
            t_lift = swings[0][1]
            xi_e, xid_e, _ = dcm_reference(self._ss_segments(swings, mode, period, t_lift), omega)
            T = t + t_lift - t_a
            if mode == "step":
                # a transfer the soles' CoP range cannot make by the nominal lift-off takes longer,
                # at most until the gate's last lift-off
                side = swings[0][0]
                t_nom = ph.lift_cross_t[side] if ph.lift_pending[side] else t + t_lift
                T_need = g.ds_time_factor * self.transfer_time(xi_a, xi_e, ph.feet[OTHER[side]].yaw, omega, support_points())
                T = max(T, min(T_need, t_nom + ph.p.max_lift_delay - t_a))
                self.ds_lift = t_a + T
        else:
            mid = 0.5 * (self.foot_centre(ph.feet["left"]) + self.foot_centre(ph.feet["right"]))
            xi_e, xid_e = mid, np.zeros(2)
            T = g.settle_time
        T = max(T, 1e-3)
        tau = float(clip((t - t_a) / T, 0.0, 1.0))
        h00, h10, h01, h11 = 2 * tau**3 - 3 * tau**2 + 1, tau**3 - 2 * tau**2 + tau, -2 * tau**3 + 3 * tau**2, tau**3 - tau**2
        d00, d10, d01, d11 = 6 * tau**2 - 6 * tau, 3 * tau**2 - 4 * tau + 1, -6 * tau**2 + 6 * tau, 3 * tau**2 - 2 * tau
        xi_ref = h00 * xi_a + h10 * T * xid_a + h01 * xi_e + h11 * T * xid_e
        xid_ref = (d00 * xi_a + d10 * T * xid_a + d01 * xi_e + d11 * T * xid_e) / T
        if tau >= 1.0:
            xid_ref = xid_e if swings else np.zeros(2)
        return xi_ref, xid_ref, xi_ref - xid_ref / omega

    def transfer_time(self, xi_a: np.ndarray, xi_e: np.ndarray, yaw: float, omega: float, points: np.ndarray) -> float:
        """Shortest time (s) the LIPM takes ξ from ``xi_a`` to ``xi_e`` along each axis of the frame
        at ``yaw`` with the CoP held at the far edge of the ``points``' extent (both soles' contact
        points, less ``ds_cop_margin``); the larger of the two axes (inf: that edge is not behind ξ)."""
        R = yaw_rotation(-yaw)[:2, :2]
        pts = points[:, :2] @ R.T
        lo, hi = pts.min(axis=0) + self.p.ds_cop_margin, pts.max(axis=0) - self.p.ds_cop_margin
        a, e = R @ xi_a, R @ xi_e
        b = np.where(e > a, lo, hi)  # the CoP edge behind ξ's motion
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.abs(e - b) / np.abs(a - b)
            tt = np.where(np.sign(a - b) == np.sign(e - b), np.log(np.maximum(ratio, 1.0)) / omega, np.inf)
        return float(np.max(tt))

    # ---------------------------------------------------------------- step adaptation

    def predict_dcm_error(
        self, xi: np.ndarray, xi_ref: np.ndarray, p_ref: np.ndarray, st: FootState, omega: float, t_rem: float, zmp_rate: np.ndarray | None = None, cop_bias: np.ndarray | None = None
    ) -> np.ndarray:
        """DCM error (ξ − ξ_ref) at touch-down, ``t_rem`` from now, predicted by the LIPM under the
        expert's own ankle law: p = p_ref + (1 + k/ω)(ξ − ξ_ref) clipped to the stance sole (less
        ``cop_margin``), ξ_ref over the constant single-support ZMP p_ref (``adapt_predict_steps``
        exact sub-steps; moving at ``zmp_rate`` when given: the walking ZMP roll; the ankle law
        offset by ``cop_bias``: the walking integral term)."""
        g, sole = self.p, self.sole
        zmp_rate = np.zeros(2) if zmp_rate is None else zmp_rate
        bx, by = (0.0, 0.0) if cop_bias is None else (float(cop_bias[0]), float(cop_bias[1]))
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
        h = t_rem / n
        vx, vy = float(zmp_rate[0]), float(zmp_rate[1])
        dx, dy = vx * h, vy * h  # p_ref's move per sub-step (walking ZMP roll)
        ox_, oy_ = vx / omega, vy / omega
        for _ in range(n):
            # the CoP of the sub-step: the ankle law at its middle, clipped to the stance sole
            px, py = px0 + 0.5 * dx + bx + k * (x - xr) - ox, py0 + 0.5 * dy + by + k * (y - yr) - oy
            fx, fy = clip(c * px + s_ * py, xlo, xhi), clip(-s_ * px + c * py, ylo, yhi)
            px, py = ox + c * fx - s_ * fy, oy + s_ * fx + c * fy
            x, y = px + (x - px) * E, py + (y - py) * E
            # ξ_ref over the linear ZMP: ξ(h) = p(h) + ṗ/ω + (ξ(0) − p(0) − ṗ/ω) e^{ωh}
            xr, yr = px0 + dx + ox_ + (xr - px0 - ox_) * E, py0 + dy + oy_ + (yr - py0 - oy_) * E
            px0, py0 = px0 + dx, py0 + dy
        return np.array([x - xr, y - yr])

    def adapt_step(self, sw: ActiveSwing, xi: np.ndarray, xi_ref: np.ndarray, p_ref: np.ndarray, omega: float, t_rem: float) -> None:
        """DCM step adaptation in location: the walking foothold moves by the DCM error predicted at
        touch-down (:meth:`predict_dcm_error`), clipped to ``max_adapt``, the feet kept from crossing."""
        g, sm = self.p, self.sm
        st = self.phase.feet[OTHER[sw.plan.side]]
        d = self.predict_dcm_error(xi, xi_ref, p_ref, st, omega, t_rem, self.zmp_rate, self.cop_bias)
        want = norm(d)
        if want > g.max_adapt:
            d = d * (g.max_adapt / want)
        xy = sw.nominal.pos[:2] + d
        rel = world_to_frame_xy(xy, st.pos[:2], st.yaw)
        sgn = LAT_SIGN[sw.plan.side]
        rel[1] = sgn * float(clip(sgn * rel[1], sm.lateral_min, sm.lateral_max))
        rel[0] = float(clip(rel[0], -sm.max_backward, sm.max_forward))
        sw.plan.target[:2] = frame_to_world_xy(rel, st.pos[:2], st.yaw)
