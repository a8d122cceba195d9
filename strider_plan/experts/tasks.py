"""Stage 5 of the tick: the task builder. The QP's least-squares tasks from this tick's plan (CoM,
pelvis height under the leg-reach cap, pelvis and torso orientation, swing foot, posture) and the
normal-force caps of the feet about to lift or just landed."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from strider_plan.frames import mat_from_rpy
from strider_plan.polygon import convex_hull, outside_distance
from strider_plan.robots.config import SIDES

from .command import PITCH, ROLL, YAW, ExpertInput, H, Mode
from .dcm import DcmPlanner
from .geometry import OTHER, FootState, RobotGeometry, clip, mid_yaw, rotation_error, rotation_from_vector, yaw_rotation
from .phase import ContactPhase
from .swing import SwingRef
from .wbc import Task, WholeBodyQP

__all__ = ["PD", "TaskWeights", "TaskParams", "TaskBuilder", "TORSO_SITE"]

TORSO_SITE = "trunk"  #: the site whose orientation the torso task controls


@dataclass(frozen=True)
class PD:
    """Task-space PD: a_des = a_ref + kp (x_ref − x) + kd (v_ref − v)."""

    kp: float
    kd: float


@dataclass(frozen=True)
class TaskWeights:
    """Weights of the QP's least-squares tasks (rows in m/s² or rad/s²)."""

    com_xy: float = 30.0  #: horizontal CoM acceleration (through the contact forces)
    com_xy_outside_gain: float = 10.0  #: walking: com_xy × this while the commanded ZMP is outside the stance soles by > TaskParams.zmp_outside_margin (hip strategy: it outweighs the orientations)
    com_xy_step_down: float = 60.0  #: the same while a discrete step goes down by TaskParams.step_down_drop or more (current or next swing)
    pelvis_z: float = 10.0  #: pelvis height
    pelvis_rot: float = 2.0  #: pelvis orientation (level, heading)
    torso_rot: float = 2.0  #: torso orientation (roll, pitch, yaw commands)
    swing: float = 50.0  #: swing foot 6-D pose
    posture_legs: float = 0.05  #: legs toward the nominal posture
    posture_waist: float = 0.2  #: waist toward the nominal posture
    posture_arms: float = 0.5  #: arms toward the upper policy's targets (or the nominal posture)


@dataclass(frozen=True)
class TaskParams:
    """Task gains and the pelvis-height reference (lengths in m, times in s)."""

    pelvis_z: PD = PD(150.0, 25.0)  #: pelvis height
    pelvis_rot: PD = PD(150.0, 25.0)  #: pelvis orientation
    torso_rot: PD = PD(150.0, 25.0)  #: torso orientation
    swing: PD = PD(600.0, 50.0)  #: swing foot pose
    posture: PD = PD(40.0, 12.0)  #: joint posture, q̈_ref = kp (q_ref − q) − kd q̇
    leg_posture_kp_scale: float = 1.0  #: stand/walk: leg posture stiffness = this × posture.kp
    leg_posture_kp_scale_step: float = 0.25  #: the same when stepping (wide, uneven stances are far from q0)
    leg_posture_blend_time: float = 0.5  #: time constant of the scale's return to the stand/walk value
    leg_posture_kd_step: float = 35.0  #: damping (1/s) of the legs' posture task when stepping (blended with the stiffness scale)
    min_height: float = 0.45  #: commanded pelvis heights below this are clamped (the deepest balanced squat)
    reach_ratio: float = 0.975  #: hip-ankle distance ≤ this × straight-leg length (the knee stays bent)
    max_crouch: float = 0.10  #: the reach cap lowers the pelvis below the command by at most this
    pelvis_z_rate: float = 0.25  #: largest rising rate of the pelvis height reference (m/s)
    pelvis_z_rate_down: float = 1.0  #: largest lowering rate (m/s)
    walk_pelvis_z_rate_down: float = 0.25  #: the same while walking (the reach cap's drop at a touch-down took the vertical force out of the short double support)
    walk_crouch: float = 0.06  #: walking: the pelvis height reference is this far below the command (bent knees: the reach cap stays inactive, a knee-torque error moves the vertical force less)
    pelvis_z_acc: tuple[float, float] = (-4.0, 4.0)  #: bounds of the pelvis-height task's acceleration while a foot swings and throughout walking (m/s²)
    zmp_outside_margin: float = 0.02  #: ... (m)
    step_down_drop: float = 0.10  #: a swing ending this much lower than it starts uses TaskWeights.com_xy_step_down
    unload_time: float = 0.08  #: the foot about to lift is unloaded over this time
    load_time: float = 0.04  #: a landed foot takes up load over this time
    walk_fz_total_max: float = 1.5  #: walking: the stance feet's total vertical force is at most this × body weight (0: no cap)
    weights: TaskWeights = field(default_factory=TaskWeights)


class TaskBuilder:
    """Builds each tick's tasks; keeps the rate-limited pelvis height reference and the blended leg
    posture stiffness."""

    def __init__(self, params: TaskParams, qp: WholeBodyQP, geometry: RobotGeometry, phase: ContactPhase, dcm: DcmPlanner, policy_dt: float, weight: float) -> None:
        self.p, self.qp, self.geo, self.phase, self.dcm, self.dt, self.weight = params, qp, geometry, phase, dcm, policy_dt, weight
        self.reset()

    def reset(self) -> None:
        self.z_ref: float | None = None  #: rate-limited pelvis height reference
        self.leg_scale: float | None = None  #: current leg posture stiffness scale (blended)
        self._rp: tuple[float, float, np.ndarray] | None = None  #: the last torso roll/pitch command and its rotation

    def _roll_pitch(self, roll: float, pitch: float) -> np.ndarray:
        """``mat_from_rpy((roll, pitch, 0))``, kept while the command holds (it rarely moves)."""
        if self._rp is None or self._rp[0] != roll or self._rp[1] != pitch:
            self._rp = (roll, pitch, mat_from_rpy(np.array([roll, pitch, 0.0])))
        return self._rp[2]

    # ---------------------------------------------------------------- pelvis height

    def height_cap(self, pelvis_z: float, next_target: FootState | None) -> float:
        """Highest pelvis z that keeps every leg within reach (hip-ankle ≤ leg_reach): stance legs
        from their hips now; the swing leg to its target; the leg about to swing (double support)
        both on its current foot and to its target from where its hip will be at lift-off (the
        CoM over the stance foot)."""
        d, geo, ph = self.qp.data, self.geo, self.phase
        com_xy = d.subtree_com[1][:2]
        pairs: list[tuple[np.ndarray, FootState, str]] = []
        for s in SIDES:
            hip = d.xanchor[geo.hip_joint[s]]
            swinging = ph.swing is not None and ph.swing.plan.side == s
            pairs.append((hip, ph.swing.nominal if swinging else ph.feet[s], s))
            if next_target is not None and ph.swing is None and self.dcm.next_side == s:
                shifted = hip.copy()
                shifted[:2] += self.dcm.foot_centre(ph.feet[OTHER[s]]) - com_xy
                pairs += [(shifted, ph.feet[s], s), (shifted, next_target, s)]
        hips = np.array([hip for hip, _, _ in pairs])
        ankles = np.array([foot.pos for _, foot, _ in pairs]) + np.array([geo.foot_up[s] for _, _, s in pairs])
        d = hips - ankles
        cap = np.inf
        for dxy, dz in zip(np.hypot(d[:, 0], d[:, 1]).tolist(), d[:, 2].tolist()):
            cap = min(cap, pelvis_z + math.sqrt(max(geo.leg_reach**2 - dxy**2, 0.0)) - dz)
        return float(cap)

    def support_height(self, p_ref: np.ndarray) -> float:
        """Sole height under the ZMP reference (a blend of the stance feet)."""
        f, ph = self.phase.feet, self.phase
        if ph.swing is not None:
            return float(f[OTHER[ph.swing.plan.side]].pos[2])
        cl, cr = self.dcm.foot_centre(f["left"]), self.dcm.foot_centre(f["right"])
        d = cr - cl
        lam = float(clip(np.dot(p_ref - cl, d) / max(np.dot(d, d), 1e-9), 0.0, 1.0))
        return float((1.0 - lam) * f["left"].pos[2] + lam * f["right"].pos[2])

    def zmp_outside(self, mode: Mode, p_cmd: np.ndarray, stance: dict[str, bool]) -> float:
        """Walking: how far (m) the commanded ZMP lies outside the convex hull of the stance soles'
        contact points (0 in the other modes, where no task reads it)."""
        if mode != "walk" or not any(stance.values()):
            return 0.0
        pts = self.qp.support_points_world()
        n = self.qp.npts
        sel = np.concatenate([pts[i * n : (i + 1) * n, :2] for i, side in enumerate(SIDES) if stance[side]])
        return outside_distance(convex_hull(sel), p_cmd)

    def _stepping_down(self, mode: Mode) -> bool:
        """A discrete step down (by ``step_down_drop`` or more) is under way or next."""
        if mode != "step":
            return False
        tol, ph, dcm = self.p.step_down_drop, self.phase, self.dcm
        if ph.swing is not None:
            return float(ph.swing.plan.start[2] - ph.swing.plan.target[2]) >= tol
        if dcm.next_side is not None and dcm.next_target is not None:
            return float(ph.feet[dcm.next_side].pos[2] - dcm.next_target.pos[2]) >= tol
        return False

    # ---------------------------------------------------------------- tasks

    def build(
        self, inp: ExpertInput, mode: Mode, a_xy: np.ndarray, z_sup: float, swing_ref: SwingRef | None, arm_target: np.ndarray | None, f_xy: np.ndarray | None = None, zmp_outside: float = 0.0
    ) -> list[Task]:
        """This tick's tasks; ``zmp_outside``: how far (m) the commanded ZMP lies outside the stance
        support polygon (:meth:`zmp_outside`)."""
        qp, tp, ph = self.qp, self.p, self.phase
        w = tp.weights
        w_com = w.com_xy_step_down if self._stepping_down(mode) else w.com_xy
        if mode == "walk" and zmp_outside > tp.zmp_outside_margin:
            w_com *= w.com_xy_outside_gain
        tasks = [qp.com_xy_task(a_xy, w_com, f_xy)]
        # pelvis height above the support, capped by leg reach
        pel = qp.body_frame(self.geo.base_link)
        walking = mode == "walk"
        z_cmd = z_sup + max(float(inp.command[H]), tp.min_height) - (tp.walk_crouch if walking else 0.0)
        # the reach cap may lower the pelvis by at most max_crouch (a short landing beats a collapse)
        z_des = max(min(z_cmd, self.height_cap(float(pel.pos[2]), self.dcm.next_target)), z_cmd - tp.max_crouch)
        # rate-limited reference (the cap and the support height jump at contact changes)
        dt = self.dt
        if self.z_ref is None:
            self.z_ref = float(pel.pos[2])
        rate_down = tp.walk_pelvis_z_rate_down if walking else tp.pelvis_z_rate_down
        dz = float(clip(z_des - self.z_ref, -rate_down * dt, tp.pelvis_z_rate * dt))
        self.z_ref += dz
        az = tp.pelvis_z.kp * (self.z_ref - pel.pos[2]) + tp.pelvis_z.kd * (dz / dt - pel.vel[2])
        if ph.swing is not None or walking:
            az = clip(float(az), *tp.pelvis_z_acc)
        tasks.append(qp.qdd_task("pelvis_z", pel.J[2:3], pel.dJqd[2:3], np.array([az]), w.pelvis_z))
        # pelvis level, heading = mean foot yaw (the swing foot's target yaw while it swings)
        if ph.swing is not None:
            heading = mid_yaw(ph.feet[OTHER[ph.swing.plan.side]].yaw, ph.swing.plan.target_yaw)
        else:
            heading = mid_yaw(ph.feet["left"].yaw, ph.feet["right"].yaw)
        e = rotation_error(yaw_rotation(heading), pel.rot)
        a = tp.pelvis_rot.kp * e - tp.pelvis_rot.kd * pel.vel[3:]
        tasks.append(qp.qdd_task("pelvis_rot", pel.J[3:], pel.dJqd[3:], a, w.pelvis_rot))
        # torso: roll, pitch in the heading frame, yaw relative to the pelvis
        tor = qp.site(TORSO_SITE)
        R_tor = yaw_rotation(heading + float(inp.command[YAW])) @ self._roll_pitch(float(inp.command[ROLL]), float(inp.command[PITCH]))
        e = rotation_error(R_tor, tor.rot)
        a = tp.torso_rot.kp * e - tp.torso_rot.kd * tor.vel[3:]
        tasks.append(qp.qdd_task("torso_rot", tor.J[3:], tor.dJqd[3:], a, w.torso_rot))
        if swing_ref is not None:
            fs = qp.site(f"{ph.swing.plan.side}_foot")
            a_lin = swing_ref.acc + tp.swing.kp * (swing_ref.pos - fs.pos) + tp.swing.kd * (swing_ref.vel - fs.vel[:3])
            e = rotation_error(rotation_from_vector(swing_ref.tilt) @ yaw_rotation(swing_ref.yaw), fs.rot)
            w_ref = swing_ref.tilt_rate + np.array([0.0, 0.0, swing_ref.yaw_rate])
            a_ang = tp.swing.kp * e + tp.swing.kd * (w_ref - fs.vel[3:])
            tasks.append(qp.qdd_task("swing", fs.J, fs.dJqd, np.concatenate([a_lin, a_ang]), w.swing))
        tasks.extend(self._posture(mode, arm_target))
        return tasks

    def _posture(self, mode: Mode, arm_target: np.ndarray | None) -> list[Task]:
        """Legs, waist and arms toward their posture; the legs' stiffness scaled while stepping
        (their q0 is far from stance postures on uneven footholds)."""
        qp, tp, geo = self.qp, self.p, self.geo
        w = tp.weights
        q, qd = qp.q, qp.qd
        q_ref = geo.q_nominal.copy()
        if arm_target is not None:
            q_ref[geo.idx_arms] = arm_target
        qdd_ref = tp.posture.kp * (q_ref - q) - tp.posture.kd * qd
        target = tp.leg_posture_kp_scale_step if mode == "step" else tp.leg_posture_kp_scale
        if self.leg_scale is None:
            self.leg_scale = target
        # softening is immediate; stiffening back (after a step) is blended
        a = 1.0 if target < self.leg_scale else min(1.0, self.dt / tp.leg_posture_blend_time)
        self.leg_scale += a * (target - self.leg_scale)
        scale = self.leg_scale
        # damping follows the same blend between the stand/walk and the stepping values
        span = tp.leg_posture_kp_scale_step - tp.leg_posture_kp_scale
        frac = float(clip((scale - tp.leg_posture_kp_scale) / span, 0.0, 1.0)) if span != 0.0 else float(mode == "step")
        kd = tp.posture.kd + frac * (tp.leg_posture_kd_step - tp.posture.kd)
        legs = geo.idx_legs
        qdd_ref[legs] = scale * tp.posture.kp * (q_ref - q)[legs] - kd * qd[legs]
        groups = ((legs, w.posture_legs, "posture_legs"), (geo.idx_waist, w.posture_waist, "posture_waist"), (geo.idx_arms, w.posture_arms, "posture_arms"))
        return [qp.joint_task(name, idx, qdd_ref[idx], wt) for idx, wt, name in groups]

    def total_load_cap(self, mode: Mode) -> float | None:
        """Cap (N) on the stance feet's total vertical force: walking only (``walk_fz_total_max``)."""
        k = self.p.walk_fz_total_max
        return k * self.weight if mode == "walk" and k > 0.0 else None

    def load_caps(self, t: float, stance: dict[str, bool]) -> dict[str, float]:
        """Normal-force caps (N) on a foot about to lift (ramping to zero at lift-off) and on a
        foot that just landed (ramping up from touch-down)."""
        tp, dcm = self.p, self.dcm
        w = self.weight
        caps: dict[str, float] = {}
        if self.phase.swing is None and dcm.next_side is not None and dcm.next_lift is not None:
            rem = dcm.next_lift
            if 0.0 < rem < tp.unload_time:
                caps[dcm.next_side] = w * max(rem, 0.0) / tp.unload_time
        if self.phase.last_touchdown is not None:
            side, t_td = self.phase.last_touchdown
            if stance[side] and t - t_td < tp.load_time:
                caps[side] = min(caps.get(side, np.inf), w * (0.2 + 0.8 * (t - t_td) / tp.load_time))
        return caps
