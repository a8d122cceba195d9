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

Modules: ``params`` (GeneratorParams, GeneratorError, TaskReport), ``footsteps`` (the planner
entry, clamps, checked plans, stance transfers), ``expansion`` (a task → actions), ``actions``
(stand, walk, steps, pose, emit, clip), ``context`` (what those two may read and set on the
generator), this one (the generator's state and its tick).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..frames import wrap_angle, yaw_of_mat
from ..planning.plan import FootstepPlan, Stance
from ..robots import SIDES, RobotConfig, load_robot_config
from ..scenario import ClipRef, PostureSpec, Scenario
from .actions import Action, blend_pose, other_side, pose_close, rate_limit
from .clips import Clip, load_clip, procedural_clip
from .expansion import expand_task
from .footsteps import plan_to_goal, scenario_planner
from .layout import make_command
from .params import GeneratorParams, TaskReport
from .state import BodyFrames, CommandTick, Event, MeasuredState, Mode, RobotKinematics, StepRecord, SwingReference, foot_pose_of

__all__ = ["CommandGenerator"]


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
        self._queue: list[Action] = []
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
        self._trunk_z0 = float(fr.trunk[2, 3] - min(fr.left_foot[2, 3], fr.right_foot[2, 3]))
        return {s: np.linalg.inv(fr.trunk) @ fr.hand(s) for s in SIDES}

    def _reset_step_state(self) -> None:
        self._swing = None
        self._swing_side: str | None = None
        self._phase_val = 0.0
        self._support = "both"
        self._touchdown = False
        self._step_index: int | None = None

    @staticmethod
    def _pelvis_pose(fr: BodyFrames) -> np.ndarray:
        T = fr.pelvis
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
        return all(pose_close(self._hand_cmd[s], tgt[s], self.p.reach_tol) for s in SIDES)

    def _stance(self, fr: BodyFrames) -> Stance:
        return Stance(foot_pose_of(fr.left_foot), foot_pose_of(fr.right_foot))

    def plan_postures(self, plan: FootstepPlan, want: np.ndarray) -> list[np.ndarray]:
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
            res = ik.solve(IKTargets(T["left"], T["right"], posture=Posture.from_array(want), height_ref=other_side(st.side), com_xy=support_centroid(self.cfg, T, "both")), max_iterations=60)
            out.append(want.copy() if res.reasons and any(r.startswith("qp") for r in res.reasons) else res.posture.as_array())
        return out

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
                self._queue = expand_task(self, self._task, fr)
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
        self._posture_cmd = rate_limit(self._posture_cmd, post_target, lim)
        for s in SIDES:
            self._hand_cmd[s] = blend_pose(self._hand_cmd[s], hand_target[s], p.hand_speed * p.dt, p.hand_turn_rate * p.dt)
        if self._com_target is None or self._mode != "stand":
            self._com_ref = None
            self._ref_joints = None
        else:
            from ..wbik.solver import support_centroid

            cur = support_centroid(self.cfg, {s: fr.foot(s) for s in SIDES}, "both") if self._com_ref is None else self._com_ref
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
        hands_world = {s: fr.trunk @ self._hand_cmd[s] for s in SIDES}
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
            support=support,
            height_ref=href,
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
    def _lower_foot(fr: BodyFrames) -> str:
        return "left" if fr.left_foot[2, 3] <= fr.right_foot[2, 3] + 1e-6 else "right"

    @property
    def done(self) -> bool:
        return self._done

    @property
    def carry_pose(self) -> dict[str, np.ndarray] | None:
        """The hands' carry pose (4x4 per hand, torso frame) while an object is carried; None otherwise."""
        return self._carry
