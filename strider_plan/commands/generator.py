"""The command generator: a scenario's task list → 15-D commands, phases and hand targets at 50 Hz.

Construction: ``CommandGenerator(scen, cfg)``; then every policy step
``tick(measured: MeasuredState) -> CommandTick`` (``strider_plan.commands.state``).

State machine (modes and phases: docs/command.md):

* **stand** — velocity and foothold channels zero, phases 0, posture held/blended.
* **walk** — velocity toward the task's pelvis pose: a saturated proportional law in the pelvis
  heading frame with an acceleration limit; anti-phase gait φ_R = φ_L + ½ at ``gait_period``;
  foothold channels zero (eq. 13). When the pose is within ``walk_pos_tol``/``walk_yaw_tol`` the
  velocity goes to zero and the gait runs ``settle_cycles`` more cycles (feet come together),
  then the generator stands for ``settle_time``.
* **step** — one step at a time from a :class:`FootstepPlan`: the swing leg's phase runs 0 → 1
  over the step's duration (prepare [0, 0.3), swing [0.3, 0.7], land (0.7, 1)), the stance leg's
  stays 0; the swing foot's four channels carry its target in the *measured* stance-foot frame
  (FK of the measured state, recomputed every tick of the prepare phase, frozen at lift-off),
  clamped to the step model so legs never cross and the yaw stays within its limit; the other
  foot's channels are zero. Velocity is zero.

Switching: a mode changes only at task boundaries; walk → anything passes through the settle
cycles and a stand of ``settle_time``; steps run back to back, then the generator stands for
``settle_time``.

Tasks: ``stand``, ``walk``, ``footsteps`` (explicit ``steps`` become a plan here, each step
checked by the footstep planner's :class:`~strider_plan.planning.step_model.StepChecker`; steps
the checker rejects from the stance as measured are placed by the planner as waypoints, with the
steps in between it needs; where it cannot, a :class:`GeneratorError` names the task, the
rejection reasons and the planner's; a ``goal`` is
planned by :func:`plan_to_goal`, the one entry to the footstep planner), ``reach`` (reach-aware
stance selection judged by the same checker, the steps to that stance — the direct transfer when
the checker accepts every step of it, else planned by the planner through the stance's footholds
as waypoints — then posture and hands blended to the grasp),
``carry`` (attach event; lift straight up by ``carry_lift``; the carry pose, raised until the
object clears the surface it was taken from by ``carry_clearance``; hold ``carry_hold``), ``place`` (hands to the place pose, release
event, hands back), ``clip`` (hand-pose clip while standing; a walk/footsteps task may carry a
clip too). Posture and hand targets are blended by rate limits (``posture_rate``,
``hand_speed``, ``hand_turn_rate``).

One height map, one checker: :meth:`CommandGenerator.footstep_planner` is the scenario's
:class:`~strider_plan.planning.planner.FootstepPlanner` (shared with :func:`plan_to_goal`); its
height map is :meth:`CommandGenerator.heightmap` and its ``checker`` judges every foot the
generator places. Nothing else may place a foot.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np
import pinocchio as pin

from ..frames import frame_to_world_xy, relative_yaw, rot_z, world_to_frame_xy, wrap_angle, yaw_of_mat
from ..planning.plan import FootPose, FootstepPlan, Stance, StanceRelative, Step
from ..planning.planner import Waypoint
from ..planning.swing import LIFT_OFF, TOUCH_DOWN, swing_height, swing_horizontal, swing_progress
from ..robots import SIDES, RobotConfig, load_robot_config
from ..scenario import (
    CarryTask,
    ClipRef,
    ClipTask,
    FootstepsTask,
    PlaceTask,
    PostureSpec,
    ReachTask,
    Scenario,
    StandTask,
    WalkTask,
)
from .clips import Clip, load_clip, procedural_clip
from .layout import make_command
from .state import CommandTick, Event, MeasuredState, Mode, RobotKinematics, StepRecord, SwingReference, foot_pose_of

__all__ = ["GeneratorParams", "GeneratorError", "TaskReport", "CommandGenerator", "plan_to_goal", "scenario_planner", "checked_plan", "explicit_plan", "clamp_step"]


class GeneratorError(ValueError):
    """A task the generator cannot execute; names the task."""


@dataclass(frozen=True)
class GeneratorParams:
    #: Policy rate (Hz).
    rate: float = 50.0
    #: Duration (s) of an explicit or stance-adjustment step (prepare + swing + land).
    step_duration: float = 1.0
    #: Walking gait cycle (s): two steps.
    gait_period: float = 0.8
    #: Walk law: v = clip(gain · error) with |v| ≤ task speed, |vyaw| ≤ max_yaw_rate.
    walk_gain: float = 1.5
    walk_yaw_gain: float = 1.5
    max_yaw_rate: float = 0.6
    #: Velocity command slew limits (m/s², rad/s²).
    walk_accel: float = 0.8
    walk_yaw_accel: float = 1.5
    #: Walk target reached within these (m, rad).
    walk_pos_tol: float = 0.03
    walk_yaw_tol: float = 0.05
    #: Gait cycles walked in place at zero velocity after the target is reached.
    settle_cycles: int = 1
    #: A walk longer than timeout_factor × (distance / speed) + timeout_extra (s) is reported failed.
    walk_timeout_factor: float = 3.0
    walk_timeout_extra: float = 5.0
    #: Standing pause (s) after a walk or a step sequence, before the next task.
    settle_time: float = 0.4
    #: Posture blend rates: height (m/s) and angles (rad/s).
    posture_rate: tuple[float, float] = (0.25, 0.8)
    #: Hand blend: linear (m/s) and angular (rad/s) speeds.
    hand_speed: float = 0.35
    hand_turn_rate: float = 1.5
    #: Hold (s) once posture and hands have reached a reach/place pose.
    grasp_hold: float = 0.5
    #: Hold (s) once a carry has lifted the object to the carry pose, before the next task: the lower
    #: policy's load estimate settles on the new weight before a step shifts it onto one foot.
    carry_hold: float = 1.0
    #: A carry first lifts the grasped object straight up by this much (m, world z), then brings it
    #: to the carry pose: it leaves the surface it stood on before it moves across it.
    carry_lift: float = 0.10
    #: The bimanual carry pose is raised (torso z, standing posture) until the object's bottom is
    #: this far (m) above the highest terrain under its footprint at pick-up: a box taken from a
    #: table is not carried along the table's edge. In MuJoCo (stairs_box) 5 cm was used up by the
    #: arms' tracking sag under the load (~2 cm), the weld's sag (~1.7 cm) and the box's tilt (~1 cm).
    carry_clearance: float = 0.10
    #: Bimanual carry: the object's centre in the torso frame (m); the grasp frame (x along the approach) along the torso's axes.
    carry_offset: tuple[float, float, float] = (0.32, 0.0, -0.12)
    #: One-hand carry: the hand at its q0 torso-frame position plus this offset (m; y toward the
    #: midline), keeping the grasp's torso-frame orientation.
    carry_hand_offset: tuple[float, float, float] = (0.10, 0.03, 0.06)
    #: Blend targets count as reached within these (m, rad).
    reach_tol: tuple[float, float] = (1e-3, 1e-3)
    #: Upper bound of a Pose action (s) before it is reported not converged.
    pose_timeout: float = 8.0
    #: A place (put down / drop at ``at``) counts as reached within these hand errors (m, rad).
    place_tol: tuple[float, float] = (0.03, np.deg2rad(10.0))
    #: Clamp each step's posture command to what the IK reaches at the stance after the step.
    clamp_step_postures: bool = True

    @property
    def dt(self) -> float:
        return 1.0 / self.rate


@dataclass
class TaskReport:
    """What happened to one scenario task (filled while executing)."""

    index: int
    type: str
    ok: bool = True
    message: str = ""
    t_start: float = math.nan
    t_end: float = math.nan
    #: reach: the chosen stance and the IK result behind the pose; place: the IK result.
    stance: Stance | None = None
    ik: object | None = None
    reach: object | None = None
    plan: FootstepPlan | None = None


# --------------------------------------------------------------------------- plans


#: Budget (s) of one planner call from the generator, on this process's CPU clock: the simulation
#: waits for the plan, and on a shared machine wall time measures the neighbours' load (stairs_box's
#: course from the sideways reach stance needs ~4-5 s of CPU with rrtconnect at 89bdc7a).
PLANNER_TIME_LIMIT = 10.0
PLANNER_CLOCK = "cpu"


def plan_to_goal(scen: Scenario, start: Stance, goal: tuple[float, float, float], planner: str | None = None) -> FootstepPlan:
    """The footstep planner (issue 3, ``strider_plan.planning``): a plan from ``start`` to the
    pelvis pose ``goal`` with the named planner (default: the planner's default).

    Raises :class:`GeneratorError` if the plan failed.
    """
    try:
        plan = scenario_planner(scen).plan(start, tuple(goal), planner=planner)
    except ValueError as e:  # an unknown planner name
        raise GeneratorError(f"footstep planner: {e}") from None
    if plan.status != "solved":
        raise GeneratorError(f"footstep planner: no plan to {tuple(round(v, 3) for v in goal)} ({plan.status}: {plan.message})")
    return plan


_PLANNERS: dict = {}


def scenario_planner(scen: Scenario):
    """The scenario's FootstepPlanner (height map, filter and step model of its robot; planner
    time limit PLANNER_TIME_LIMIT on PLANNER_CLOCK), built once per scenario object and shared by every user."""
    from ..planning.planner import FootstepPlanner, PlannerParams

    hit = _PLANNERS.get(id(scen))
    if hit is None or hit[0] is not scen:  # the scenario is kept, so its id is not reused meanwhile
        _PLANNERS.clear()
        hit = _PLANNERS[id(scen)] = (scen, FootstepPlanner.from_scenario(scen, PlannerParams(time_limit=PLANNER_TIME_LIMIT, clock=PLANNER_CLOCK)))
    return hit[1]


def clamp_step(cfg: RobotConfig, side: str, rel: np.ndarray) -> np.ndarray:
    """Clamp a swing target (x, y, z, ψ) in the stance-foot frame to the step model.

    The footstep planner's own `StepModel.clamp` (so a clamped target is never rejected with
    `reach`): z ∈ [−step_down, step_up]; x ∈ [−max_backward, forward limit at that z]; the swing
    foot stays on its own side at lateral_min ≤ |y| ≤ lateral_max (legs never cross); |ψ| ≤
    max_yaw; with the elliptical reach, pulled onto the ellipse.
    """
    from ..planning.step_model import StepModel, side_sign

    return StepModel.from_robot(cfg).clamp(np.asarray(rel, dtype=float), side_sign(side))


def stance_relative(target: FootPose, stance: FootPose) -> StanceRelative:
    xy = world_to_frame_xy(np.array([target.x, target.y]), np.array([stance.x, stance.y]), stance.yaw)
    return StanceRelative(float(xy[0]), float(xy[1]), float(target.z - stance.z), float(relative_yaw(target.yaw, stance.yaw)))


def checked_plan(checker, start: Stance, targets: list[tuple[str, FootPose]], duration: float, keep_z: bool = False) -> tuple[FootstepPlan, list[str]]:
    """A FootstepPlan of given footholds, in order, each judged by the planner's ``checker``
    (step model, (C1 ∨ C2) ∧ C3 against the stance foot of the moment, swing clearance): the
    plan takes the checker's foothold height (``keep_z``: the target's own) and swing height.
    Returns the plan and one problem per rejected step ("step 0 (right to (0.100, 0.200), yaw
    0.60): reach"); a plan with problems must not be executed."""
    from ..planning.step_model import reason_names, side_sign

    feet = {"left": start.left, "right": start.right}
    steps, problems = [], []
    for k, (side, f) in enumerate(targets):
        stance, frm = feet["right" if side == "left" else "left"], feet[side]
        chk = checker.check(np.array([stance.x, stance.y, stance.z, stance.yaw]), np.array([frm.x, frm.y, frm.z, frm.yaw]), side_sign(side), np.array([f.x]), np.array([f.y]), np.array([f.yaw]))
        if not chk.accepted[0]:
            other = "right" if side == "left" else "left"
            problems.append(
                f"step {k} ({side} to ({f.x:.3f}, {f.y:.3f}), yaw {f.yaw:.2f}; {other} stance foot at ({stance.x:.3f}, {stance.y:.3f}), "
                f"yaw {stance.yaw:.2f}; {chk.dx[0]:+.3f} m ahead, {chk.dy[0]:+.3f} m left of it): {', '.join(reason_names(int(chk.reasons[0])))}"
            )
            h = checker.model.swing_clearance
        else:
            h = float(chk.swing_height[0])
            if not keep_z:
                f = FootPose(f.x, f.y, float(chk.z[0]), f.yaw)
        steps.append(Step(side, f.x, f.y, f.z, f.yaw, stance_relative(f, stance), h, checker.model.duration(f.z - frm.z, duration)))  # type: ignore[arg-type]
        feet[side] = f
    return FootstepPlan(start, steps, "solved", 0.0, planner="explicit"), problems


def explicit_plan(cfg: RobotConfig, start: Stance, targets: list[tuple[str, FootPose]], duration: float, clearance: float | None = None) -> FootstepPlan:
    """A FootstepPlan of given footholds, in order (the stance alternates as the steps say),
    *unchecked*: for tests and tools that build a plan by hand. The generator never executes
    one; it uses :func:`checked_plan` or the planner."""
    h = cfg.step_model.swing_clearance if clearance is None else clearance
    feet = {"left": start.left, "right": start.right}
    steps = []
    for side, f in targets:
        stance = feet["right" if side == "left" else "left"]
        steps.append(Step(side, f.x, f.y, f.z, f.yaw, stance_relative(f, stance), h, duration))  # type: ignore[arg-type]
        feet[side] = f
    return FootstepPlan(start, steps, "solved", 0.0, planner="explicit")


def transfer_steps(cfg: RobotConfig, start: Stance, goal: Stance) -> list[tuple[str, FootPose]]:
    """Steps from one stance to another within the step model: alternate feet, split long moves."""
    m = cfg.step_model
    feet = {"left": start.left, "right": start.right}
    out: list[tuple[str, FootPose]] = []

    def ok(side: str, f: FootPose) -> bool:
        st = feet["right" if side == "left" else "left"]
        r = stance_relative(f, st)
        rel = np.array([r.x, r.y, r.z, r.yaw])
        return bool(np.allclose(clamp_step(cfg, side, rel), rel, atol=1e-9))

    for _ in range(12):
        todo = [
            s
            for s in SIDES
            if math.hypot(feet[s].x - goal.foot(s).x, feet[s].y - goal.foot(s).y) > 1e-3 or abs(wrap_angle(feet[s].yaw - goal.foot(s).yaw)) > 1e-3 or abs(feet[s].z - goal.foot(s).z) > 1e-3
        ]
        if not todo:
            return out
        # move first the foot farther from its goal, unless only the other one can step there
        todo.sort(key=lambda s: -math.hypot(feet[s].x - goal.foot(s).x, feet[s].y - goal.foot(s).y))
        moved = False
        for s in todo:
            g = goal.foot(s)
            if ok(s, g):
                out.append((s, g))
                feet[s] = g
                moved = True
                break
        if moved:
            continue
        s = todo[0]  # split: halfway toward the goal, clamped by the step model
        f, g = feet[s], goal.foot(s)
        st = feet["right" if s == "left" else "left"]
        mid = FootPose((f.x + g.x) / 2, (f.y + g.y) / 2, g.z, float(f.yaw + 0.5 * wrap_angle(g.yaw - f.yaw)))
        r = stance_relative(mid, st)
        c = clamp_step(cfg, s, np.array([r.x, r.y, r.z, r.yaw]))
        xy = frame_to_world_xy(c[:2], np.array([st.x, st.y]), st.yaw)
        mid = FootPose(float(xy[0]), float(xy[1]), g.z, float(st.yaw + c[3]))
        out.append((s, mid))
        feet[s] = mid
    raise GeneratorError(f"cannot transfer the stance to {goal} within the step model in 12 steps")


# --------------------------------------------------------------------------- blending


#: Gait phase φ_L at which walking starts and stops: both feet down (left landed, right before lift-off).
#: Midway between the left touchdown (φ_L = 0.7) and the right lift-off (φ_R = φ_L − 0.5 = 0.3).
GAIT_START = 0.5 * (TOUCH_DOWN + (LIFT_OFF + 0.5))


def _rate_limit(cur: np.ndarray, tgt: np.ndarray, max_step: np.ndarray) -> np.ndarray:
    return cur + np.clip(tgt - cur, -max_step, max_step)


def _blend_pose(cur: np.ndarray, tgt: np.ndarray, dp: float, dr: float) -> np.ndarray:
    out = np.eye(4)
    d = tgt[:3, 3] - cur[:3, 3]
    n = float(np.linalg.norm(d))
    out[:3, 3] = cur[:3, 3] + (d if n <= dp else d * dp / n)
    w = pin.log3(cur[:3, :3].T @ tgt[:3, :3])
    a = float(np.linalg.norm(w))
    out[:3, :3] = cur[:3, :3] @ pin.exp3(w if a <= dr else w * dr / a)
    return out


def _pose_close(a: np.ndarray, b: np.ndarray, tol: tuple[float, float]) -> bool:
    return bool(np.linalg.norm(a[:3, 3] - b[:3, 3]) <= tol[0] and np.linalg.norm(pin.log3(a[:3, :3].T @ b[:3, :3])) <= tol[1])


# --------------------------------------------------------------------------- actions


@dataclass
class _Action:
    """One unit of execution inside a task; ``tick`` returns True when finished."""

    kind: str

    def start(self, g: "CommandGenerator", fr: dict) -> None:  # noqa: B027
        pass


@dataclass
class _Stand(_Action):
    duration: float = 0.0
    _t: float = 0.0

    def tick(self, g: "CommandGenerator", fr: dict) -> bool:
        g._mode = "stand"
        self._t += g.p.dt
        return self._t >= self.duration - 1e-9


@dataclass
class _Walk(_Action):
    to: np.ndarray = field(default_factory=lambda: np.zeros(3))
    speed: float = 0.4
    _t: float = 0.0
    _settle: float = -1.0
    _timeout: float = math.inf

    def start(self, g: "CommandGenerator", fr: dict) -> None:
        pel = g._pelvis_pose(fr)
        dist = float(np.hypot(*(self.to[:2] - pel[:2])))
        yaw = abs(float(wrap_angle(self.to[2] - pel[2])))
        self._timeout = g.p.walk_timeout_factor * max(dist / self.speed, yaw / g.p.max_yaw_rate) + g.p.walk_timeout_extra
        # start (and stop) the gait in double support: φ_L = GAIT_START (left landed, right preparing)
        g._gait_t = GAIT_START * g.p.gait_period

    def tick(self, g: "CommandGenerator", fr: dict) -> bool:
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
        g._vel = _rate_limit(g._vel, v_des, lim)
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
class _Steps(_Action):
    plan: FootstepPlan | None = None
    _i: int = 0
    _phi: float = 0.0
    _frozen: StanceRelative | None = None
    _start: FootPose | None = None
    _stance: FootPose | None = None
    _touched: bool = False
    #: Posture command per step (clamped to IK reach at the stance after the step), or None.
    postures: list[np.ndarray] | None = None

    def start(self, g: "CommandGenerator", fr: dict) -> None:
        assert self.plan is not None
        g.plans.append(self.plan)
        if g.p.clamp_step_postures:
            self.postures = g._plan_postures(self.plan, g._posture_target.copy())

    def tick(self, g: "CommandGenerator", fr: dict) -> bool:
        plan = self.plan
        assert plan is not None
        if self._i >= len(plan.steps):
            return True
        g._mode = "step"
        st = plan.steps[self._i]
        if self._phi == 0.0 and self.postures is not None:
            g._posture_target = self.postures[self._i].copy()
        if self._phi == 0.0 and self._start is None:
            stance0 = foot_pose_of(fr[f"{_other(st.side)}_foot"])
            g.commanded_steps.append(StepRecord(len(g.commanded_steps), st.side, st.pose, stance0, g.t, g.t + st.duration, g._task))
        g._step_index = len(g.commanded_steps) - 1
        stance = foot_pose_of(fr[f"{_other(st.side)}_foot"])
        if self._phi < LIFT_OFF or self._frozen is None:
            rel = stance_relative(st.pose, stance)
            c = clamp_step(g.cfg, st.side, np.array([rel.x, rel.y, rel.z, rel.yaw]))
            self._frozen = StanceRelative(*map(float, c))
            self._start = foot_pose_of(fr[f"{st.side}_foot"])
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
        g._support = _other(st.side) if LIFT_OFF <= phi <= TOUCH_DOWN else "both"
        g._touchdown = phi > TOUCH_DOWN and not self._touched
        if g._touchdown:
            self._touched = True
        g._height_ref = _other(st.side)
        self._phi = phi + g.p.dt / st.duration
        if self._phi >= 1.0 - 1e-9:
            self._i += 1
            self._phi = 0.0
            self._start = None
            self._frozen = None
            self._touched = False
        return False


def _other(side: str) -> str:
    return "right" if side == "left" else "left"


@dataclass
class _Pose(_Action):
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

    def start(self, g: "CommandGenerator", fr: dict) -> None:
        if self.posture is not None:
            g._posture_target = self.posture.copy()
        if self.hands is not None:
            g._hand_target = {s: T.copy() for s, T in self.hands.items()}
            if self.carry:
                g._carry = {s: T.copy() for s, T in self.hands.items()}
        g._com_target = None if self.com_xy is None else np.asarray(self.com_xy, dtype=float).copy()
        g._ref_joints = None if self.joints is None else np.asarray(self.joints, dtype=float).copy()
        g._ref_pelvis_R = None if self.pelvis_R is None else np.asarray(self.pelvis_R, dtype=float).copy()

    def tick(self, g: "CommandGenerator", fr: dict) -> bool:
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
class _Emit(_Action):
    event: Event | None = None

    def tick(self, g: "CommandGenerator", fr: dict) -> bool:
        g._mode = "stand"
        assert self.event is not None
        g._events.append(self.event)
        if self.event.kind == "attach":
            g.attached[self.event.object] = list(self.event.hands)
        else:
            g.attached.pop(self.event.object, None)
        return True


@dataclass
class _ClipPlay(_Action):
    clip: Clip | None = None
    duration: float = 0.0
    _t: float = 0.0

    def start(self, g: "CommandGenerator", fr: dict) -> None:
        g._clip, g._clip_t = self.clip, 0.0

    def tick(self, g: "CommandGenerator", fr: dict) -> bool:
        g._mode = "stand"
        self._t += g.p.dt
        if self._t >= self.duration - 1e-9:
            g._clip = None
            return True
        return False


# --------------------------------------------------------------------------- generator


class CommandGenerator:
    """Executes ``scen.tasks`` in order; call :meth:`tick` once per policy step."""

    def __init__(
        self,
        scen: Scenario,
        cfg: RobotConfig | None = None,
        params: GeneratorParams = GeneratorParams(),
        *,
        planner: Callable[[Scenario, Stance, tuple[float, float, float], str | None], FootstepPlan] = plan_to_goal,
        kinematics: RobotKinematics | None = None,
    ) -> None:
        self.scen = scen
        self.cfg = load_robot_config(scen.robot) if cfg is None else cfg
        self.p = params
        self.planner = planner
        self.kin = RobotKinematics(self.cfg) if kinematics is None else kinematics
        self.reports = [TaskReport(i, t.type) for i, t in enumerate(scen.tasks)]
        self.commanded_steps: list[StepRecord] = []
        self.plans: list[FootstepPlan] = []
        self.attached: dict[str, list[str]] = {}
        self.t = 0.0
        self._task = -1
        self._queue: list[_Action] = []
        self._done = False
        self._mode: Mode = "stand"
        self._vel = np.zeros(3)
        self._gait_t = 0.0
        self._nominal_posture = np.array([self.cfg.pelvis_height, 0.0, 0.0, 0.0])
        self._posture_target = self._nominal_posture.copy()
        self._posture_cmd: np.ndarray | None = None
        self._hand_nominal: dict[str, np.ndarray] = self._q0_hands()
        self._hand_target = {s: T.copy() for s, T in self._hand_nominal.items()}
        self._hand_cmd = {s: T.copy() for s, T in self._hand_nominal.items()}
        self._clip: Clip | None = None
        self._clip_t = 0.0
        self._task_clip: Clip | None = None
        self._carry: dict[str, np.ndarray] | None = None
        self._events: list[Event] = []
        #: Reference CoM xy of a reach/place pose (blended) and its target; None: balanced default.
        self._com_target: np.ndarray | None = None
        self._com_ref: np.ndarray | None = None
        self._ref_joints: np.ndarray | None = None
        self._ref_pelvis_R: np.ndarray | None = None
        self._swing: SwingReference | None = None
        self._height_ref = "left"
        self._ik = None
        self._fp = None
        self._reset_step_state()

    # ---- helpers

    def _q0_hands(self) -> dict[str, np.ndarray]:
        from .state import MeasuredState as _M

        m = _M(np.array([0.0, 0.0, self.cfg.pelvis_height]), np.array([1.0, 0.0, 0.0, 0.0]), self.cfg.q0_vector)
        fr = self.kin.frames(m)
        #: Torso (trunk frame) height above the soles at q0 standing.
        self._trunk_z0 = float(fr["trunk"][2, 3] - min(fr["left_foot"][2, 3], fr["right_foot"][2, 3]))
        return {s: np.linalg.inv(fr["trunk"]) @ fr[f"{s}_hand"] for s in SIDES}

    def _reset_step_state(self) -> None:
        self._swing = None
        self._swing_side: str | None = None
        self._phase_val = 0.0
        self._support = "both"
        self._touchdown = False
        self._step_index: int | None = None

    @staticmethod
    def _pelvis_pose(fr: dict) -> np.ndarray:
        T = fr["pelvis"]
        return np.array([T[0, 3], T[1, 3], float(yaw_of_mat(T[:3, :3]))])

    def _measured_q(self) -> np.ndarray:
        """Pinocchio q of the last measured state (the IK's warm start for a pose planned now)."""
        from ..frames import quat_to_mat
        from ..robots import pin_q

        m = self._measured
        return pin_q(self.cfg, self.ik().model, m.joints, m.base_pos, quat_to_mat(m.base_quat))

    def _report_failure(self, msg: str) -> None:
        r = self.reports[self._task]
        r.ok = False
        r.message = (r.message + "; " if r.message else "") + msg

    def ik(self):
        """The planning IK (reach/place targets); built on first use."""
        if self._ik is None:
            from ..wbik.solver import WholeBodyIK

            self._ik = WholeBodyIK(self.cfg)
        return self._ik

    def _clamp_posture(self, p: np.ndarray) -> np.ndarray:
        lo, hi = self.posture_limits().bounds()
        return np.clip(p, lo, hi)

    def posture_limits(self):
        """The posture command range (the planning IK's ``IKParams.posture_limits``)."""
        if self._ik is not None:
            return self._ik.params.posture_limits
        from ..wbik.solver import IKParams

        return IKParams().posture_limits

    def footstep_planner(self):
        """The scenario's footstep planner (:func:`scenario_planner`), built on first use."""
        if self._fp is None:
            self._fp = scenario_planner(self.scen)
        return self._fp

    def checker(self):
        """The footstep planner's StepChecker: the one judge of every foothold the generator emits."""
        return self.footstep_planner().checker

    def heightmap(self):
        """The footstep planner's height map (the one the checker judges footholds on)."""
        return self.footstep_planner().hm

    def _stance_transfer(self, start: Stance, goal: Stance) -> tuple[FootstepPlan | None, str]:
        """Steps from ``start`` to the stance ``goal``: the direct transfer (:func:`transfer_steps`)
        when the planner's checker accepts each of its steps, else the planner's own plan through
        the goal footholds as waypoints (last-moved foot last). (None, why) when neither works."""
        try:
            steps = transfer_steps(self.cfg, start, goal)
        except GeneratorError as e:
            steps, problems = [], [str(e)]
        else:
            plan, problems = checked_plan(self.checker(), start, steps, self.p.step_duration)
            if not problems:
                return plan, ""
        order = [s for s, _ in steps[::-1]]
        last = list(dict.fromkeys(order + ["right", "left"]))[:2][::-1]  # each foot once, the direct transfer's last foot last
        wps = [Waypoint(s, goal.foot(s).x, goal.foot(s).y, goal.foot(s).yaw) for s in last]  # type: ignore[arg-type]
        plan, why = self._plan_through(start, wps)
        if plan is None:
            return None, f"the direct transfer fails the step checker ({'; '.join(problems)}) and {why}"
        return plan, ""

    def _plan_through(self, start: Stance, waypoints: list) -> tuple[FootstepPlan | None, str]:
        """The footstep planner's plan from ``start`` through ``waypoints`` (in order), or (None, why)."""
        plan = self.footstep_planner().plan(start, waypoints=waypoints)
        if plan.status != "solved":
            return None, f"the planner found no plan ({plan.status}: {plan.message})"
        return plan, ""

    def _posture_of(self, spec: PostureSpec | None) -> np.ndarray | None:
        if spec is None:
            return None
        return np.array([spec.height or self.cfg.pelvis_height, spec.roll, spec.pitch, spec.yaw])

    def _clip_of(self, ref: ClipRef | None) -> Clip | None:
        if ref is None:
            return None
        if ref.procedural is not None:
            return procedural_clip(ref.procedural, self.cfg)
        return load_clip(self.scen.resolve(ref.file or ""))

    def _targets_reached(self) -> bool:
        if self._posture_cmd is None or not np.allclose(self._posture_cmd, self._clamp_posture(self._posture_target), atol=self.p.reach_tol[0]):
            return False
        tgt = dict(self._hand_target)
        if self._carry is not None:
            tgt.update(self._carry)
        return all(_pose_close(self._hand_cmd[s], tgt[s], self.p.reach_tol) for s in SIDES)

    def _stance(self, fr: dict) -> Stance:
        return Stance(foot_pose_of(fr["left_foot"]), foot_pose_of(fr["right_foot"]))

    def _plan_postures(self, plan: FootstepPlan, want: np.ndarray) -> list[np.ndarray]:
        """Posture command for each step: ``want`` as reached by the IK at the stance after the step
        (both feet down, CoM at the support centroid), within the command range."""
        from ..wbik.reach import foot_T
        from ..wbik.solver import IKTargets, Posture, support_centroid

        ik = self.ik()
        feet = {"left": plan.start.left, "right": plan.start.right}
        mid = np.array([(feet["left"].x + feet["right"].x) / 2, (feet["left"].y + feet["right"].y) / 2])
        ik.reset_standing(mid, float(feet["right"].yaw + 0.5 * wrap_angle(feet["left"].yaw - feet["right"].yaw)), min(feet["left"].z, feet["right"].z))
        out = []
        for st in plan.steps:
            feet[st.side] = st.pose
            T = {s: foot_T(f) for s, f in feet.items()}
            res = ik.solve(IKTargets(T["left"], T["right"], posture=Posture.from_array(want), height_ref=_other(st.side), com_xy=support_centroid(self.cfg, T, "both")), max_iterations=60)
            out.append(want.copy() if res.reasons and any(r.startswith("qp") for r in res.reasons) else res.posture.as_array())
        return out

    # ---- task expansion

    def _expand(self, i: int, fr: dict) -> list[_Action]:
        task = self.scen.tasks[i]
        p = self.p
        self._task_clip = None
        post = self._posture_of(getattr(task, "posture", None))
        if post is not None and not isinstance(task, ReachTask):
            # a reach steps to its stance at the posture held so far (a crouch while stepping swings
            # the knee forward, e.g. into the table the object stands on); its grasp pose sets the posture
            self._posture_target = post
        if isinstance(task, StandTask):
            return [_Stand("stand", task.duration)]
        if isinstance(task, WalkTask):
            self._task_clip = self._clip_of(task.clip)
            self._clip_t = 0.0
            return [_Walk("walk", np.array(task.to, float), task.speed), _Stand("settle", p.settle_time)]
        if isinstance(task, FootstepsTask):
            self._task_clip = self._clip_of(task.clip)
            self._clip_t = 0.0
            start = self._stance(fr)
            if task.steps is not None:
                hm = self.heightmap()
                tg = []
                for sp in task.steps:
                    z = float(hm.lookup(np.array(sp.xy[0]), np.array(sp.xy[1]))) if sp.z is None else sp.z
                    if not math.isfinite(z):
                        raise GeneratorError(f"{self.scen.name}: tasks.{i}: step at {sp.xy} lies off the height map")
                    tg.append((sp.side, FootPose(float(sp.xy[0]), float(sp.xy[1]), z, float(sp.yaw))))
                plan, problems = checked_plan(self.checker(), start, tg, p.step_duration, keep_z=any(sp.z is not None for sp in task.steps))
                if problems:
                    # not executable as given from the stance as measured: the planner places them as
                    # waypoints, with the steps in between that it needs (or says why it cannot)
                    plan, why = self._plan_through(start, [Waypoint(s, f.x, f.y, f.yaw) for s, f in tg])  # type: ignore[arg-type]
                    if plan is None:
                        raise GeneratorError(
                            f"{self.scen.name}: tasks.{i}: explicit footstep rejected by the footstep planner's step checker — {'; '.join(problems)}; as waypoints of the planner: {why}"
                        )
            else:
                assert task.goal is not None
                plan = self.planner(self.scen, start, tuple(task.goal), task.planner)
            self.reports[i].plan = plan
            return [_Steps("steps", plan), _Stand("settle", p.settle_time)]
        if isinstance(task, ReachTask):
            return self._expand_reach(i, task, fr)
        if isinstance(task, CarryTask):
            return self._expand_carry(i, task, fr)
        if isinstance(task, PlaceTask):
            return self._expand_place(i, task, fr)
        if isinstance(task, ClipTask):
            clip = self._clip_of(task.clip)
            assert clip is not None
            dur = task.clip.duration or clip.duration
            return [_ClipPlay("clip", clip, dur), _Pose("hands_back", None, dict(self._hand_nominal), 0.0)]
        raise GeneratorError(f"{self.scen.name}: tasks.{i}: unknown task type {task.type!r}")

    def _expand_reach(self, i: int, task: ReachTask, fr: dict) -> list[_Action]:
        from ..wbik.reach import select_stance
        from ..wbik.solver import Posture

        obj = self.scen.object(task.object)
        post = self._posture_of(task.posture)
        res = select_stance(self.ik(), self.heightmap(), obj, task.grasp, self._pelvis_pose(fr)[:2], None if post is None else Posture.from_array(post), checker=self.checker())
        rep = self.reports[i]
        rep.reach = res
        if not res.reachable:
            rep.ok = False
            rep.message = res.message
            return [_Stand("unreachable", self.p.settle_time)]
        assert res.best is not None and res.best.ik is not None and res.grasp is not None
        rep.stance, rep.ik = res.stance, res.best.ik
        acts: list[_Action] = []
        plan, why = self._stance_transfer(self._stance(fr), res.stance)
        if plan is None:
            rep.ok = False
            rep.message = f"reach '{task.object}': no valid steps to the chosen stance: {why}"
            return [_Stand("no_transfer", self.p.settle_time)]
        if plan.steps:
            rep.plan = plan
            acts += [_Steps("adjust", plan), _Stand("settle", self.p.settle_time)]
        hands = dict(self._hand_target)
        assert res.best.hands_torso is not None
        hands.update(res.best.hands_torso)
        self._grasp = res.grasp
        acts.append(_Pose("grasp", res.best.ik.posture.as_array(), hands, self.p.grasp_hold, res.best.com_xy, res.best.ik.joints, res.best.pelvis_R))
        return acts

    def _expand_carry(self, i: int, task: CarryTask, fr: dict) -> list[_Action]:
        g = getattr(self, "_grasp", None)
        if g is None or g.object != task.object:
            self.reports[i].ok = False
            self.reports[i].message = f"carry '{task.object}': no grasp of it (the reach before failed or is missing)"
            return [_Stand("no_grasp", self.p.settle_time)]
        ev = Event("attach", task.object, tuple(g.hands), {s: T.copy() for s, T in g.T_hand_object.items()})
        # carry pose: the grasp frame (x along the approach, at the object's centre) at carry_offset
        # in the torso frame, axes along the torso's, the hands as laid out in it. (Not the object's
        # own axes: a box approached along its y axis would turn the hands by 90 degrees.)
        hands = dict(self._hand_nominal)
        if len(g.hands) > 1:
            T_tg = np.eye(4)
            T_tg[:3, 3] = self.p.carry_offset
            T_tg[2, 3] = max(T_tg[2, 3], self._carry_height(task.object, g, fr))
            for s, H in g.hands_in_approach().items():
                hands[s] = T_tg @ H
        else:
            (s,) = g.hands
            H = self._hand_target[s].copy()  # the grasp's torso-frame pose: keep its orientation
            off = np.array(self.p.carry_hand_offset) * np.array([1.0, 1.0 if s == "right" else -1.0, 1.0])
            H[:3, 3] = self._hand_nominal[s][:3, 3] + off
            hands[s] = H
        # lift straight up first (world z in the torso frame as measured now), posture unchanged
        lifted = dict(self._hand_target)
        up = fr["trunk"][:3, :3].T @ np.array([0.0, 0.0, self.p.carry_lift])
        for s in g.hands:
            lifted[s] = self._hand_target[s].copy()
            lifted[s][:3, 3] += up
        return [_Emit("attach", ev), _Pose("lift", None, lifted, 0.0, None, carry=True), _Pose("carry", self._nominal_posture.copy(), hands, self.p.carry_hold, None, carry=True)]

    def _carry_height(self, name: str, g, fr: dict) -> float:
        """Torso-frame z of the grasp frame at which ``name``'s bottom clears the highest terrain
        under its footprint by ``carry_clearance`` with the robot standing at its nominal posture
        on its lower foot."""
        from ..wbik.grasp import object_pose

        obj = self.scen.object(name)
        size = np.asarray(obj.size, dtype=float)
        T_o = object_pose(obj)  # the scenario's pose: where it is picked up (a placed object is not carried again)
        hm = self.heightmap()
        u, v = np.meshgrid(np.linspace(-0.5, 0.5, 7) * size[0], np.linspace(-0.5, 0.5, 7) * size[1])
        pts = T_o[:2, :2] @ np.stack([u.ravel(), v.ravel()]) + T_o[:2, 3:4]
        top = float(np.nanmax(hm.lookup_exact(pts[0], pts[1])))
        sole = min(fr["left_foot"][2, 3], fr["right_foot"][2, 3])
        return top + self.p.carry_clearance + 0.5 * size[2] - (sole + self._trunk_z0)

    def _expand_place(self, i: int, task: PlaceTask, fr: dict) -> list[_Action]:
        from dataclasses import replace

        from ..wbik.solver import HandTarget, IKTargets, Posture, support_centroid, torso_hand_targets

        g = getattr(self, "_grasp", None)
        if g is None or g.object != task.object or task.object not in self.attached:
            self.reports[i].ok = False
            self.reports[i].message = f"place '{task.object}': it is not carried"
            return [_Stand("not_carried", self.p.settle_time)]
        rel = Event("release", task.object, tuple(g.hands))
        acts: list[_Action] = []
        if task.at is not None:
            heading = float(self._pelvis_pose(fr)[2])
            T_obj = np.eye(4)
            T_obj[:3, :3] = rot_z(heading)
            T_obj[:3, 3] = task.at
            hands_w = {s: T_obj @ np.linalg.inv(T_ho) for s, T_ho in g.T_hand_object.items()}
            ik = self.ik()
            st = self._stance(fr)
            from ..wbik.reach import foot_T

            feet = {"left": foot_T(st.left), "right": foot_T(st.right)}
            base = IKTargets(
                feet["left"], feet["right"], posture=Posture.from_array(self._posture_target), heading=heading, com_xy=support_centroid(self.cfg, feet, "both"), hands=ik.free_hand_targets(hands_w)
            )
            ik.reset(self._measured_q())  # warm start: the robot as measured
            placing = {**base.hands, **{s: HandTarget(T) for s, T in hands_w.items()}}  # a free hand stays at q0, as commanded
            ik.solve(replace(base, hands=placing))
            res = ik.solve(replace(base, hands=placing, hard_feet=True))
            rep = self.reports[i]
            rep.ik = res
            com = ik.robot.com_world()[:2].copy()
            pelvis_R = ik.frame("pelvis")[:3, :3].copy()
            hands_t, executed, world = torso_hand_targets(ik, replace(base, posture=res.posture), hands_w, com_xy=com)
            miss = {s: r for s, r in world.items() if r.position > self.p.place_tol[0] or r.orientation > self.p.place_tol[1]}
            feasible = res.feasible or all(r.startswith(tuple(f"{s}_hand" for s in hands_w)) for r in res.reasons)
            if not feasible or miss:
                rep.ok = False
                why = list(res.reasons) + [f"{s}_hand as executed {r.position * 100:.1f} cm / {np.rad2deg(r.orientation):.1f} deg" for s, r in miss.items()]
                rep.message = f"unreachable: place '{task.object}' at {tuple(task.at)} from the current stance: " + "; ".join(why)
            hands = dict(self._hand_target)
            hands.update(hands_t)
            acts.append(_Pose("place", res.posture.as_array(), hands, self.p.grasp_hold, com, res.joints, pelvis_R))
        acts += [_Emit("release", rel), _Pose("hands_back", self._nominal_posture.copy(), dict(self._hand_nominal), 0.0)]
        self._carry = None
        return acts

    # ---- the tick

    def tick(self, measured: MeasuredState) -> CommandTick:
        """One policy step: read the measured state, advance the state machine, emit the command."""
        fr = self.kin.frames(measured)
        self._measured = measured
        p = self.p
        self._events = []
        self._reset_step_state()
        if self._posture_cmd is None:
            self._posture_cmd = self._clamp_posture(self._posture_target)
        while not self._done:
            if not self._queue:
                if self._task >= 0:
                    self.reports[self._task].t_end = self.t
                self._task += 1
                if self._task >= len(self.scen.tasks):
                    self._done = True
                    self._task = len(self.scen.tasks) - 1
                    break
                self.reports[self._task].t_start = self.t
                self._queue = self._expand(self._task, fr)
                self._queue[0].start(self, fr)
            act = self._queue[0]
            if act.tick(self, fr):
                self._queue.pop(0)
                if self._queue:
                    self._queue[0].start(self, fr)
                if self._mode != "step" or self._swing is None:
                    continue
            break
        if self._done:
            self._mode = "stand"
            self._reset_step_state()
            self._vel[:] = 0.0
        # clip targets (task clip or clip task)
        clip = self._clip or self._task_clip
        post_target = self._posture_target.copy()
        hand_target = dict(self._hand_target)
        if self._carry is not None:
            hand_target.update(self._carry)
        if clip is not None:
            smp = clip.sample(self._clip_t)
            self._clip_t += p.dt
            for s in SIDES:
                if self._carry is None or s not in self._carry:
                    hand_target[s] = smp.hands[s]
            ok = ~np.isnan(smp.posture)
            post_target[ok] = smp.posture[ok]
        # the posture command stays inside the range the lower policy accepts (and the IK plans in):
        # e.g. h >= 0.45 m, where the experts clamp; a reach planned at the range's edge lands on it
        post_target = self._clamp_posture(post_target)
        # blend
        lim = np.array([p.posture_rate[0], *([p.posture_rate[1]] * 3)]) * p.dt
        self._posture_cmd = _rate_limit(self._posture_cmd, post_target, lim)
        for s in SIDES:
            self._hand_cmd[s] = _blend_pose(self._hand_cmd[s], hand_target[s], p.hand_speed * p.dt, p.hand_turn_rate * p.dt)
        from ..wbik.solver import support_centroid

        centre = support_centroid(self.cfg, {s: fr[f"{s}_foot"] for s in SIDES}, "both")
        if self._com_target is None or self._mode != "stand":
            self._com_ref = None
            self._ref_joints = None
        else:
            cur = centre if self._com_ref is None else self._com_ref
            d = self._com_target - cur
            n = float(np.linalg.norm(d))
            step = p.hand_speed * p.dt
            self._com_ref = cur + (d if n <= step else d * step / n)
        # command vector
        phase = np.zeros(2)
        mode = self._mode
        vel, feet = None, None
        if mode == "walk":
            vel = self._vel
            ph = (self._gait_t / p.gait_period) % 1.0
            phase[:] = [ph, (ph + 0.5) % 1.0]
        elif mode == "step" and self._swing is not None:
            sr = self._swing.command
            feet = {self._swing.side: [sr.x, sr.y, sr.z, sr.yaw]}
            phase[SIDES.index(self._swing.side)] = self._phase_val
        c = make_command(vel=vel, posture=self._posture_cmd, feet=feet)
        support = self._support if mode == "step" else "both"
        if mode == "step":
            self._last_height_ref = self._height_ref
        elif mode == "walk":
            self._last_height_ref = None
        href = getattr(self, "_last_height_ref", None) or self._lower_foot(fr)
        hands_world = {s: fr["trunk"] @ self._hand_cmd[s] for s in SIDES}
        tick = CommandTick(
            t=self.t,
            command=c,
            phase=phase,
            mode=mode,
            hands_torso={s: T.copy() for s, T in self._hand_cmd.items()},
            hands_world=hands_world,
            swing=self._swing if mode == "step" else None,
            step_index=self._step_index if mode == "step" else None,
            touchdown=self._touchdown,
            support=support,  # type: ignore[arg-type]
            height_ref=href,  # type: ignore[arg-type]
            task_index=self._task,
            task_type=self.scen.tasks[self._task].type if self.scen.tasks else "",
            attached={k: list(v) for k, v in self.attached.items()},
            reference_com_xy=None if self._com_ref is None else self._com_ref.copy(),
            reference_joints=None if self._com_ref is None or self._ref_joints is None else self._ref_joints.copy(),
            reference_pelvis_R=None if self._com_ref is None or self._ref_pelvis_R is None else self._ref_pelvis_R.copy(),
            events=list(self._events),
            done=self._done,
        )
        self.t += p.dt
        return tick

    @staticmethod
    def _lower_foot(fr: dict) -> str:
        return "left" if fr["left_foot"][2, 3] <= fr["right_foot"][2, 3] + 1e-6 else "right"

    @property
    def done(self) -> bool:
        return self._done
