"""Command sources for the runner: where each policy step's :class:`CommandFrame` comes from.

A source is closed-loop: ``frame(state)`` reads the simulator's measured state each policy step.

``GeneratorSource`` (the default) adapts ``strider_plan.commands``: the ``CommandGenerator``
ticks on the measured state (localisation feedback by FK), and — when a policy replays the IK
posture — ``KinematicPlayback`` supplies it. With a kinematic lower policy the playback's own
generator *is* the command stream (the robot is at the IK posture, so its measured state is the
IK's configuration); with a dynamic lower policy and ``replay`` arms the playback runs alongside
in lockstep (open loop) and only its arm posture is used.

``ScriptedSource`` is the sim layer's own minimal stand-in for the command generator: it turns a
scenario's ``stand``, ``walk`` (velocity mode) and explicit ``footsteps`` tasks into the 15-D
command, leg phases, commanded steps and a whole-body IK posture per policy step (placo IK from
``strider_plan.wbik``), enough to run the runner and the ``replay`` policy end to end. Tasks it
does not know (reach, carry, place, clip, planned footsteps) are refused by name.

Walking (velocity mode): the pelvis moves at constant velocity on the straight line to the
task's pose (turning at ``yaw_rate`` at most), the legs run the anti-phase gait (φ_R = φ_L + ½)
with period ``gait_period``; each foot lands under where the pelvis will be at mid-stance.
Footsteps: each step lasts ``step_duration``; only the swing leg's phase advances.
Swing: eq. 11 height profile, smoothstep horizontal interpolation (``planning.swing``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal, Protocol

import numpy as np

from strider_plan.commands.layout import POSTURE, make_command
from strider_plan.frames import quat_to_mat, relative_yaw, rot_z, world_to_frame_xy, wrap_angle
from strider_plan.planning.plan import FootPose
from strider_plan.planning.swing import LIFT_OFF, TOUCH_DOWN, swing_height, swing_horizontal, swing_progress
from strider_plan.robots import SIDES, RobotConfig
from strider_plan.scenario import FootstepsTask, PostureSpec, Scenario, StandTask, WalkTask
from strider_plan.sim.command import CommandedStep, CommandFrame, Posture
from strider_plan.sim.state import SimState
from strider_plan.terrain.terrain import Terrain

__all__ = ["CommandSource", "ScriptedParams", "ScriptedSource", "GeneratorSource", "SourceError"]


class SourceError(ValueError):
    """A scenario the command source cannot turn into commands; names the task."""


class CommandSource(Protocol):
    """What the runner needs from a command stream."""

    @property
    def commanded_steps(self) -> list[CommandedStep]: ...

    @property
    def done(self) -> bool: ...

    def frame(self, state: SimState) -> CommandFrame: ...


@dataclass(frozen=True)
class ScriptedParams:
    gait_period: float = 0.8  # s, one full walking cycle (two steps)
    step_duration: float = 1.0  # s, one discrete footstep (prepare, swing, land)
    yaw_rate: float = 0.6  # rad/s, max turning rate while walking
    settle_cycles: int = 1  # extra gait cycles at the end of a walk (feet come to the stance)


@dataclass
class _Key:
    """The kinematic reference at one instant."""

    feet: list[FootPose]
    pelvis: np.ndarray | None  # (x, y, yaw) in walk mode
    heading: float
    support: Literal["both", "left", "right"]
    mode: str
    phase: np.ndarray
    command: np.ndarray
    step: int | None


@dataclass
class _Segment:
    t0: float
    t1: float
    fn: Callable[[float], _Key]


class ScriptedSource:
    def __init__(self, scen: Scenario, cfg: RobotConfig, terrain: Terrain, start_feet: list[FootPose], policy_dt: float, params: ScriptedParams = ScriptedParams(), with_posture: bool = True) -> None:
        self.scen, self.cfg, self.terrain, self.p = scen, cfg, terrain, params
        self.with_posture = with_posture
        self.policy_dt = policy_dt
        self.commanded_steps: list[CommandedStep] = []
        self.segments: list[_Segment] = []
        self._ik = None
        feet = list(start_feet)
        #: Half the lateral foot spacing of the walking gait: that of the start stance.
        self._half_width = 0.5 * float(np.hypot(feet[0].x - feet[1].x, feet[0].y - feet[1].y))
        pelvis = np.array(scen.start, float)
        t = 0.0
        for i, task in enumerate(scen.tasks):
            if isinstance(task, StandTask):
                t, feet, pelvis = self._stand(t, task.duration, feet, pelvis, task.posture)
            elif isinstance(task, WalkTask):
                t, feet, pelvis = self._walk(t, task, feet, pelvis)
            elif isinstance(task, FootstepsTask) and task.steps is not None:
                t, feet, pelvis = self._footsteps(t, task, feet)
            else:
                kind = "footsteps with a goal (needs the planner)" if isinstance(task, FootstepsTask) else task.type
                raise SourceError(f"{scen.name}: tasks.{i}: the scripted command source cannot run {kind!r} tasks (it runs stand, walk, explicit footsteps)")
        self.duration = t

    # ------------------------------------------------------------------ helpers

    def _posture(self, post: PostureSpec | None) -> np.ndarray:
        if post is None:
            return np.array([self.cfg.pelvis_height, 0.0, 0.0, 0.0])
        return np.array([post.height or self.cfg.pelvis_height, post.roll, post.pitch, post.yaw])

    def _z(self, x: float, y: float) -> float:
        return float(self.terrain.height(np.array(x), np.array(y)))

    def _nominal_feet(self, pelvis: np.ndarray) -> list[FootPose]:
        half = self._half_width
        out = []
        for side in SIDES:
            off = np.array([0.0, half if side == "left" else -half])
            xy = pelvis[:2] + rot_z(pelvis[2])[:2, :2] @ off
            out.append(FootPose(float(xy[0]), float(xy[1]), self._z(*xy), float(pelvis[2])))
        return out

    def _swing(self, a: FootPose, b: FootPose, s: float) -> FootPose:
        w = float(swing_horizontal(s))
        z = float(swing_height(s, a.z, b.z, self.cfg.step_model.swing_clearance))
        return FootPose(a.x + w * (b.x - a.x), a.y + w * (b.y - a.y), z, float(a.yaw + w * wrap_angle(b.yaw - a.yaw)))

    # ------------------------------------------------------------------ segments

    def _stand(self, t0: float, dur: float, feet: list[FootPose], pelvis: np.ndarray, post: PostureSpec | None):
        c = make_command(posture=self._posture(post))
        heading = float(feet[1].yaw + 0.5 * wrap_angle(feet[0].yaw - feet[1].yaw))
        key = _Key(list(feet), None, heading, "both", "stand", np.zeros(2), c, None)
        self.segments.append(_Segment(t0, t0 + dur, lambda t: key))
        return t0 + dur, feet, pelvis

    def _walk(self, t0: float, task: WalkTask, feet: list[FootPose], pelvis: np.ndarray):
        p = self.p
        goal = np.array(task.to, float)
        d = goal - pelvis
        d[2] = wrap_angle(d[2])
        move = max(float(np.hypot(d[0], d[1])) / task.speed, abs(float(d[2])) / p.yaw_rate, 1e-6)
        T = p.gait_period
        total = (np.ceil(move / T) + p.settle_cycles) * T
        vel_world = d / move
        post = self._posture(task.posture)

        def pel(t: float) -> np.ndarray:
            return pelvis + d * min(max(t - t0, 0.0) / move, 1.0)

        # Touchdown schedule: leg k lifts off at t0 + (LIFT_OFF + k/2 + n) T, lands at (TOUCH_DOWN + k/2 + n) T.
        swings: list[list[tuple[float, float, FootPose, FootPose]]] = [[], []]
        last = list(feet)
        n = 0
        while True:
            added = False
            for k in range(2):
                ta = t0 + (LIFT_OFF + 0.5 * k + n) * T
                tb = t0 + (TOUCH_DOWN + 0.5 * k + n) * T
                if tb > t0 + total + 1e-9:
                    continue
                mid = pel(tb + 0.5 * (1 - (TOUCH_DOWN - LIFT_OFF)) * T)
                tgt = self._nominal_feet(mid)[k]
                swings[k].append((ta, tb, last[k], tgt))
                last[k] = tgt
                added = True
            if not added:
                break
            n += 1

        def key(t: float) -> _Key:
            fs, support = [], []
            for k in range(2):
                f = feet[k]
                for ta, tb, a, b in swings[k]:
                    if t >= tb:
                        f = b
                    elif t >= ta:
                        f = self._swing(a, b, (t - ta) / (tb - ta))
                        break
                fs.append(f)
                in_air = any(ta <= t < tb for ta, tb, _, _ in swings[k])
                support.append(not in_air)
            ph = np.mod((t - t0) / T + np.array([0.0, 0.5]), 1.0)
            pv = pel(t)
            vel = np.zeros(3)
            if t - t0 < move:
                vel[:2] = rot_z(pv[2])[:2, :2].T @ vel_world[:2]
                vel[2] = vel_world[2]
            c = make_command(vel=vel, posture=post)
            sup = "both" if all(support) else SIDES[int(support[1])]
            return _Key(fs, pv, float(pv[2]), sup, "walk", ph, c, None)

        self.segments.append(_Segment(t0, t0 + total, key))
        return t0 + total, last, goal

    def _footsteps(self, t0: float, task: FootstepsTask, feet: list[FootPose]):
        feet = list(feet)
        post = self._posture(task.posture)
        Td = self.p.step_duration
        t = t0
        for spec in task.steps or ():
            k = SIDES.index(spec.side)
            z = self._z(*spec.xy) if spec.z is None else spec.z
            tgt = FootPose(float(spec.xy[0]), float(spec.xy[1]), float(z), float(spec.yaw))
            stance = feet[1 - k]
            idx = len(self.commanded_steps)
            self.commanded_steps.append(CommandedStep(idx, spec.side, tgt, stance, t, t + Td))
            rel = world_to_frame_xy(np.array([tgt.x, tgt.y]), np.array([stance.x, stance.y]), stance.yaw)
            c = make_command(posture=post, feet={spec.side: [rel[0], rel[1], tgt.z - stance.z, float(relative_yaw(tgt.yaw, stance.yaw))]})
            start = feet[k]

            def key(tt: float, k=k, start=start, tgt=tgt, ts=t, c=c, idx=idx, stance=stance) -> _Key:
                phi = min((tt - ts) / Td, 1.0 - 1e-9)
                fs = [None, None]
                fs[1 - k] = stance
                fs[k] = self._swing(start, tgt, float(swing_progress(phi)))
                ph = np.zeros(2)
                ph[k] = phi
                sup = SIDES[1 - k] if LIFT_OFF <= phi <= TOUCH_DOWN else "both"
                heading = float(stance.yaw + 0.5 * wrap_angle(fs[k].yaw - stance.yaw))
                return _Key(fs, None, heading, sup, "step", ph, c, idx)

            self.segments.append(_Segment(t, t + Td, key))
            feet[k] = tgt
            t += Td
        mid = np.array([(feet[0].x + feet[1].x) / 2, (feet[0].y + feet[1].y) / 2, feet[1].yaw + 0.5 * wrap_angle(feet[0].yaw - feet[1].yaw)])
        return t, feet, mid

    # ------------------------------------------------------------------ output

    def key(self, t: float) -> _Key:
        for seg in self.segments:
            if t < seg.t1:
                return seg.fn(max(t, seg.t0))
        return self.segments[-1].fn(self.segments[-1].t1 - 1e-9)

    def _solve_ik(self, k: _Key) -> Posture:
        if self._ik is None:
            try:
                from strider_plan.wbik.solver import WholeBodyIK
            except ImportError as e:
                raise SourceError(f"the IK posture needs strider_plan.wbik ({e})") from None
            self._ik = WholeBodyIK(self.cfg)
            self._ik.reset()
            q = self._ik.q
            q[:2] = self.scen.start[:2]
            from strider_plan.frames import mat_to_quat_xyzw

            q[3:7] = mat_to_quat_xyzw(rot_z(self.scen.start[2]))
            self._ik.reset(q)
        from strider_plan.wbik.solver import IKTargets
        from strider_plan.wbik.solver import Posture as IKPosture

        def T(f: FootPose) -> np.ndarray:
            M = np.eye(4)
            M[:3, :3] = rot_z(f.yaw)
            M[:3, 3] = [f.x, f.y, f.z]
            return M

        tg = IKTargets(
            left_foot=T(k.feet[0]),
            right_foot=T(k.feet[1]),
            support=k.support,
            posture=IKPosture(*map(float, k.command[POSTURE])),
            heading=k.heading,
            pelvis_xy=None if k.pelvis is None else k.pelvis[:2],
        )
        res = self._ik.solve(tg)
        return Posture(base_pos=res.q[:3].copy(), base_R=quat_to_mat(res.q[3:7], "xyzw"), q=np.asarray(res.joints, float).copy())

    @property
    def done(self) -> bool:
        return False  # open loop: the runner stops at ``duration``

    def frame(self, state: SimState | float, with_posture: bool | None = None) -> CommandFrame:
        """The command at the state's time (open loop; with the IK posture when ``with_posture``)."""
        t = state if isinstance(state, float) else state.t
        k = self.key(t)
        wp = self.with_posture if with_posture is None else with_posture
        return CommandFrame(t=t, command=k.command.copy(), phase=k.phase.copy(), mode=k.mode, posture=self._solve_ik(k) if wp else None, step=k.step)

    def feet(self, t: float) -> list[FootPose]:
        return self.key(t).feet


class GeneratorSource:
    """``strider_plan.commands`` as the runner's command stream (see the module docstring)."""

    def __init__(self, scen: Scenario, cfg: RobotConfig, policy_dt: float, *, posture: bool, kinematic: bool) -> None:
        from strider_plan.commands.generator import CommandGenerator
        from strider_plan.commands.params import GeneratorError, GeneratorParams

        self._GeneratorError = GeneratorError
        params = GeneratorParams(rate=1.0 / policy_dt)
        self.cfg = cfg
        self.kinematic = kinematic
        self._mass = {o.name: float(o.mass) for o in scen.objects}
        self.playback = None
        self.gen = None
        if posture or kinematic:
            from strider_plan.commands.playback import KinematicPlayback

            self.playback = KinematicPlayback(scen, cfg, gen_params=params)
        if not kinematic:
            self.gen = CommandGenerator(scen, cfg, params)
        self._last = None

    @property
    def generator(self):
        return self.playback.gen if self.kinematic else self.gen

    @property
    def commanded_steps(self) -> list[CommandedStep]:
        return list(self.generator.commanded_steps)  # StepRecord is a CommandedStep

    @property
    def done(self) -> bool:
        return bool(self.generator.done)

    def _posture_of(self, q: np.ndarray) -> Posture:
        from strider_plan.robots import pin_joint_vector

        return Posture(base_pos=q[:3].copy(), base_R=quat_to_mat(q[3:7], "xyzw"), q=pin_joint_vector(self.cfg, self.playback.ik.model, q))

    def frame(self, state: SimState) -> CommandFrame:
        from strider_plan.commands.state import MeasuredState
        from strider_plan.frames import mat_to_quat_wxyz

        try:
            posture = None
            if self.playback is not None:
                ptick, rec = self.playback.step()
                posture = self._posture_of(rec.q)
            if self.kinematic:
                tick = ptick
            else:
                tick = self.gen.tick(MeasuredState(state.base_pos, mat_to_quat_wxyz(state.base_R), state.q, state.t))
        except self._GeneratorError as e:
            raise SourceError(f"command generator: {e}") from None
        hp, hR = tick.hand_arrays()
        return CommandFrame(
            t=state.t,
            command=np.asarray(tick.command, float).copy(),
            phase=np.asarray(tick.phase, float).copy(),
            mode=tick.mode,
            hand_pos=hp,
            hand_R=hR,
            posture=posture,
            step=tick.step_index,
            attach={k: list(v) for k, v in tick.attached.items()},
            attach_mass={k: self._mass[k] for k in tick.attached},
        )
