"""The generator's actions: the units a task expands into (stand, walk, steps, pose, emit, clip), each advanced once a tick.

An action's ``start(g, fr)`` runs when it becomes current, ``tick(g, fr)`` once a policy step
(True: finished); both read the measured :class:`~strider_plan.commands.state.BodyFrames` ``fr``
and set the generator's command state (mode, velocity, posture and hand targets, swing).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from ..frames import frame_to_world_xy, rot_z, wrap_angle
from ..planning.plan import FootPose, FootstepPlan, StanceRelative
from ..planning.swing import LIFT_OFF, TOUCH_DOWN, swing_height, swing_horizontal, swing_progress
from .clips import Clip
from .context import GeneratorContext
from .footsteps import clamp_step, stance_relative
from .state import BodyFrames, Event, StepRecord, SwingReference, foot_pose_of

__all__ = ["GAIT_START", "Action", "Stand", "Walk", "Steps", "Pose", "Emit", "ClipPlay", "rate_limit", "blend_pose", "pose_close", "other_side"]

#: Gait phase φ_L at which walking starts and stops: both feet down (left landed, right before lift-off).
#: Midway between the left touchdown (φ_L = 0.7) and the right lift-off (φ_R = φ_L − 0.5 = 0.3).
GAIT_START = 0.5 * (TOUCH_DOWN + (LIFT_OFF + 0.5))


def rate_limit(cur: np.ndarray, tgt: np.ndarray, max_step: np.ndarray) -> np.ndarray:
    return cur + np.clip(tgt - cur, -max_step, max_step)


def blend_pose(cur: np.ndarray, tgt: np.ndarray, dp: float, dr: float) -> np.ndarray:
    out = np.eye(4)
    d = tgt[:3, 3] - cur[:3, 3]
    n = float(np.linalg.norm(d))
    out[:3, 3] = cur[:3, 3] + (d if n <= dp else d * dp / n)
    w = pin.log3(cur[:3, :3].T @ tgt[:3, :3])
    a = float(np.linalg.norm(w))
    out[:3, :3] = cur[:3, :3] @ pin.exp3(w if a <= dr else w * dr / a)
    return out


def pose_close(a: np.ndarray, b: np.ndarray, tol: tuple[float, float]) -> bool:
    return bool(np.linalg.norm(a[:3, 3] - b[:3, 3]) <= tol[0] and np.linalg.norm(pin.log3(a[:3, :3].T @ b[:3, :3])) <= tol[1])


@dataclass
class Action:
    """One unit of execution inside a task; ``tick`` returns True when finished."""

    kind: str

    def start(self, g: GeneratorContext, fr: BodyFrames) -> None:
        pass


@dataclass
class Stand(Action):
    duration: float = 0.0
    _t: float = 0.0

    def tick(self, g: GeneratorContext, fr: BodyFrames) -> bool:
        g._mode = "stand"
        self._t += g.p.dt
        return self._t >= self.duration - 1e-9


@dataclass
class Walk(Action):
    to: np.ndarray = field(default_factory=lambda: np.zeros(3))
    speed: float = 0.4
    _t: float = 0.0
    _settle: float = -1.0
    _timeout: float = math.inf

    def start(self, g: GeneratorContext, fr: BodyFrames) -> None:
        pel = g._pelvis_pose(fr)
        dist = float(np.hypot(*(self.to[:2] - pel[:2])))
        yaw = abs(float(wrap_angle(self.to[2] - pel[2])))
        self._timeout = g.p.walk_timeout_factor * max(dist / self.speed, yaw / g.p.max_yaw_rate) + g.p.walk_timeout_extra
        # start (and stop) the gait in double support: φ_L = GAIT_START (left landed, right preparing)
        g._gait_t = GAIT_START * g.p.gait_period

    def tick(self, g: GeneratorContext, fr: BodyFrames) -> bool:
        p = g.p
        g._mode = "walk"
        self._t += p.dt
        pel = g._pelvis_pose(fr)
        e_w = self.to[:2] - pel[:2]
        e = rot_z(pel[2])[:2, :2].T @ e_w
        ey = float(wrap_angle(self.to[2] - pel[2]))
        reached = np.linalg.norm(e) <= p.walk_pos_tol and abs(ey) <= p.walk_yaw_tol
        if self._settle < 0 and (reached or self._t > self._timeout):
            if not reached:
                g._report_failure(f"walk did not reach {tuple(np.round(self.to, 3))} within {self._timeout:.1f} s (error {np.linalg.norm(e):.3f} m, {ey:.3f} rad)")
            self._settle = 0.0
        if self._settle >= 0:
            v_des = np.zeros(3)
        else:
            v = p.walk_gain * e
            n = float(np.linalg.norm(v))
            if n > self.speed:
                v *= self.speed / n
            v_des = np.array([v[0], v[1], np.clip(p.walk_yaw_gain * ey, -p.max_yaw_rate, p.max_yaw_rate)])
        lim = np.array([p.walk_accel, p.walk_accel, p.walk_yaw_accel]) * p.dt
        g._vel = rate_limit(g._vel, v_des, lim)
        ph0 = (g._gait_t / p.gait_period) % 1.0
        g._gait_t += p.dt
        ph1 = (g._gait_t / p.gait_period) % 1.0
        if self._settle >= 0:
            self._settle += p.dt
            crossed = ph0 < GAIT_START <= ph1
            if self._settle >= p.settle_cycles * p.gait_period and np.allclose(g._vel, 0.0) and crossed:
                # stop in double support (left landed, right not lifted); phases go back to 0
                g._vel[:] = 0.0
                return True
        return False


@dataclass
class Steps(Action):
    plan: FootstepPlan | None = None
    _i: int = 0
    _phi: float = 0.0
    _frozen: StanceRelative | None = None
    _start: FootPose | None = None
    _stance: FootPose | None = None
    _touched: bool = False
    #: Posture command per step (clamped to IK reach at the stance after the step), or None.
    postures: list[np.ndarray] | None = None

    def start(self, g: GeneratorContext, fr: BodyFrames) -> None:
        assert self.plan is not None
        g.plans.append(self.plan)
        if g.p.clamp_step_postures:
            self.postures = g.plan_postures(self.plan, g._posture_target.copy())

    def tick(self, g: GeneratorContext, fr: BodyFrames) -> bool:
        plan = self.plan
        assert plan is not None
        if self._i >= len(plan.steps):
            return True
        g._mode = "step"
        st = plan.steps[self._i]
        if self._phi == 0.0 and self.postures is not None:
            g._posture_target = self.postures[self._i].copy()
        if self._phi == 0.0 and self._start is None:
            stance0 = foot_pose_of(fr.foot(other_side(st.side)))
            g.commanded_steps.append(StepRecord(len(g.commanded_steps), st.side, st.pose, stance0, g.t, g.t + st.duration, g._task))
        g._step_index = len(g.commanded_steps) - 1
        stance = foot_pose_of(fr.foot(other_side(st.side)))
        if self._phi < LIFT_OFF or self._frozen is None:
            rel = stance_relative(st.pose, stance)
            c = clamp_step(g.cfg, st.side, np.array([rel.x, rel.y, rel.z, rel.yaw]))
            self._frozen = StanceRelative(*map(float, c))
            self._start = foot_pose_of(fr.foot(st.side))
            self._stance = stance
        phi = self._phi
        s = float(swing_progress(phi))
        a, tgt_rel, stn = self._start, self._frozen, self._stance
        assert a is not None and tgt_rel is not None and stn is not None
        # the commanded target in the world, from the (frozen) stance frame
        xy = frame_to_world_xy(np.array([tgt_rel.x, tgt_rel.y]), np.array([stn.x, stn.y]), stn.yaw)
        b = FootPose(float(xy[0]), float(xy[1]), stn.z + tgt_rel.z, float(stn.yaw + tgt_rel.yaw))
        w = float(swing_horizontal(s))
        pos = np.array([a.x + w * (b.x - a.x), a.y + w * (b.y - a.y), float(swing_height(s, a.z, b.z, st.swing_height))])
        yaw = float(a.yaw + w * wrap_angle(b.yaw - a.yaw))
        g._swing = SwingReference(st.side, g._step_index, phi, s, a, b, stn, st.swing_height, pos, yaw, tgt_rel)
        g._swing_side = st.side
        g._phase_val = phi
        g._support = other_side(st.side) if LIFT_OFF <= phi <= TOUCH_DOWN else "both"
        g._touchdown = phi > TOUCH_DOWN and not self._touched
        if g._touchdown:
            self._touched = True
        g._height_ref = other_side(st.side)
        self._phi = phi + g.p.dt / st.duration
        if self._phi >= 1.0 - 1e-9:
            self._i += 1
            self._phi = 0.0
            self._start = None
            self._frozen = None
            self._touched = False
        return False


def other_side(side: str) -> str:
    return "right" if side == "left" else "left"


@dataclass
class Pose(Action):
    """Blend posture and hands to targets, then hold ``hold`` seconds."""

    posture: np.ndarray | None = None
    hands: dict[str, np.ndarray] | None = None
    hold: float = 0.0
    #: CoM xy (world) the pose was planned with (None: the balanced default, support centroid).
    com_xy: np.ndarray | None = None
    #: The planned whole-body joints of the pose (cfg.joints order) and pelvis orientation, or None.
    joints: np.ndarray | None = None
    pelvis_R: np.ndarray | None = None
    #: These hands become the carry pose (held through the following tasks until a place).
    carry: bool = False
    _held: float = 0.0
    _t: float = 0.0

    def start(self, g: GeneratorContext, fr: BodyFrames) -> None:
        if self.posture is not None:
            g._posture_target = self.posture.copy()
        if self.hands is not None:
            g._hand_target = {s: T.copy() for s, T in self.hands.items()}
            if self.carry:
                g._carry = {s: T.copy() for s, T in self.hands.items()}
        g._com_target = None if self.com_xy is None else np.asarray(self.com_xy, dtype=float).copy()
        g._ref_joints = None if self.joints is None else np.asarray(self.joints, dtype=float).copy()
        g._ref_pelvis_R = None if self.pelvis_R is None else np.asarray(self.pelvis_R, dtype=float).copy()

    def tick(self, g: GeneratorContext, fr: BodyFrames) -> bool:
        g._mode = "stand"
        self._t += g.p.dt
        if not g._targets_reached():
            if self._t > g.p.pose_timeout:
                g._report_failure(f"posture/hands did not converge within {g.p.pose_timeout} s")
                return True
            return False
        self._held += g.p.dt
        return self._held >= self.hold - 1e-9


@dataclass
class Emit(Action):
    event: Event | None = None

    def tick(self, g: GeneratorContext, fr: BodyFrames) -> bool:
        g._mode = "stand"
        assert self.event is not None
        g._events.append(self.event)
        if self.event.kind == "attach":
            g.attached[self.event.object] = list(self.event.hands)
        else:
            g.attached.pop(self.event.object, None)
        return True


@dataclass
class ClipPlay(Action):
    clip: Clip | None = None
    duration: float = 0.0
    _t: float = 0.0

    def start(self, g: GeneratorContext, fr: BodyFrames) -> None:
        g._clip, g._clip_t = self.clip, 0.0

    def tick(self, g: GeneratorContext, fr: BodyFrames) -> bool:
        g._mode = "stand"
        self._t += g.p.dt
        if self._t >= self.duration - 1e-9:
            g._clip = None
            return True
        return False
