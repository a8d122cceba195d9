"""Kinematic playback: the whole-body IK poses the robot through the command stream.

An ideal tracker stands in for the policies: each tick the generator reads the IK's current
configuration as the measured state and emits its command; the IK then poses the robot so that

* stepping: the stance foot stays, the swing foot follows the tick's swing reference (eq. 11),
  the CoM stays over the support polygon;
* walking: the pelvis moves by the commanded velocity (pelvis heading frame), each foot swings
  during its phase window [0.3, 0.7] to the nominal foothold under the pelvis predicted for
  mid-stance, and lands on the terrain;
* posture channels are the IK's posture task (height above ``tick.height_ref``'s sole);
* the hands track ``tick.hands_torso`` (torso-frame targets, like the upper policy).

Attached objects ride on their hands. Every tick records the IK residuals; at each touchdown and
at the end of each reach/place pose the residuals count toward the task's figures.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..frames import geodesic_angle, rot_z, wrap_angle
from ..planning.swing import LIFT_OFF, TOUCH_DOWN, swing_height, swing_horizontal, swing_progress
from ..robots import SIDES, RobotConfig, load_robot_config
from ..scenario import Scenario
from ..wbik.grasp import object_pose
from ..wbik.solver import HandTarget, IKParams, IKTargets, Posture, WholeBodyIK, pose, support_centroid
from .footsteps import plan_to_goal
from .generator import CommandGenerator
from .layout import VEL
from .params import GeneratorParams, TaskReport
from .state import CommandTick, MeasuredState

__all__ = ["PlaybackParams", "TickRecord", "TaskFigures", "PlaybackResult", "KinematicPlayback"]


@dataclass(frozen=True)
class PlaybackParams:
    #: IK iterations per tick (warm start from the previous tick).
    iterations: int = 5
    #: Hard stop of a playback (s of scenario time) when the generator never finishes.
    max_time: float = 300.0


@dataclass
class TickRecord:
    t: float
    mode: str
    task_index: int
    touchdown: bool
    q: np.ndarray
    command: np.ndarray
    phase: np.ndarray
    #: Largest foot / hand residual (m, rad) of this tick's IK.
    foot_position: float
    foot_orientation: float
    hand_position: float
    hand_orientation: float
    feasible: bool
    solve_time_s: float
    iterations: int
    objects: dict[str, np.ndarray] = field(default_factory=dict)
    #: World poses (4x4) of the hands after this tick's IK.
    hands: dict[str, np.ndarray] = field(default_factory=dict)


@dataclass
class TaskFigures:
    index: int
    type: str
    ok: bool
    message: str
    #: Largest residual at the task's evaluation points: every touchdown (IK feet and hands
    #: against the command), the world hands against the grasp frames at the end of a reach, the
    #: hands against the carry pose at the end of a carry's lift.
    max_position_residual_m: float = 0.0
    max_orientation_residual_deg: float = 0.0
    evaluated_ticks: int = 0
    #: reach: world hand error to the grasp frames at the end of the reach (m, deg); place: the
    #: released object's distance to ``at`` (m).
    grasp_residual_m: float | None = None
    grasp_residual_deg: float | None = None
    place_error_m: float | None = None
    #: Largest residual over all of the task's ticks.
    max_position_any_m: float = 0.0
    report: TaskReport | None = None

    def to_json(self) -> dict:
        r = self.report
        d = {
            "index": self.index,
            "type": self.type,
            "ok": self.ok,
            "reachable": self.ok,
            "message": self.message,
            "max_position_residual_m": self.max_position_residual_m,
            "max_orientation_residual_deg": self.max_orientation_residual_deg,
            "evaluated_ticks": self.evaluated_ticks,
            "max_position_residual_any_tick_m": self.max_position_any_m,
        }
        if self.grasp_residual_m is not None:
            d["grasp_residual_m"] = self.grasp_residual_m
            d["grasp_residual_deg"] = self.grasp_residual_deg
        if self.place_error_m is not None:
            d["place_error_m"] = self.place_error_m
        if r is not None and r.stance is not None:
            d["stance"] = {s: {k: getattr(r.stance.foot(s), k) for k in ("x", "y", "z", "yaw")} for s in SIDES}
        if r is not None and r.ik is not None:
            ik = r.ik
            d["posture"] = dict(zip(("height", "roll", "pitch", "yaw"), map(float, ik.posture.as_array())))
            d["ik_residuals"] = {k: v.to_json() for k, v in ik.residuals.items()}
            d["ik_feasible"] = bool(ik.feasible)
        if r is not None and r.plan is not None:
            d["steps"] = len(r.plan.steps)
        return d


@dataclass
class PlaybackResult:
    scenario: str
    ticks: list[TickRecord]
    tasks: list[TaskFigures]
    done: bool
    generator: CommandGenerator

    @property
    def solve_times(self) -> np.ndarray:
        return np.array([r.solve_time_s for r in self.ticks])

    def touchdown_residuals(self) -> np.ndarray:
        return np.array([r.foot_position for r in self.ticks if r.touchdown])


class KinematicPlayback:
    def __init__(
        self,
        scen: Scenario,
        cfg: RobotConfig | None = None,
        gen_params: GeneratorParams = GeneratorParams(),
        ik_params: IKParams = IKParams(),
        params: PlaybackParams = PlaybackParams(),
        planner=plan_to_goal,
    ) -> None:
        self.scen = scen
        self.cfg = load_robot_config(scen.robot) if cfg is None else cfg
        self.p = params
        self.ik = WholeBodyIK(self.cfg, ik_params)
        self.gen = CommandGenerator(scen, self.cfg, gen_params, planner=planner)
        x, y, yaw = scen.start
        z0 = float(self.gen.heightmap().lookup(np.array(x), np.array(y)))
        self.ik.reset_standing(np.array([x, y]), yaw, z0 if math.isfinite(z0) else 0.0)
        self.feet = {s: self.ik.frame(f"{s}_foot") for s in SIDES}
        for s in SIDES:  # flatten onto the terrain at the start
            T = self.feet[s]
            T[:3, :3] = rot_z(yaw)
        self.objects = {o.name: object_pose(o) for o in scen.objects}
        self._T_hand_obj: dict[str, tuple[str, np.ndarray]] = {}
        half = [float(np.linalg.norm(self.feet["left"][:2, 3] - self.feet["right"][:2, 3]) / 2)]
        self._half_width = half[0]
        self._pelvis = np.array([x, y, yaw], dtype=float)
        self._walk_swing: dict[str, tuple[np.ndarray, np.ndarray] | None] = {s: None for s in SIDES}

    # ---- walking emulation

    def _walk_feet(self, tick: CommandTick, dt: float) -> str:
        v = tick.command[VEL]
        yaw = self._pelvis[2]
        self._pelvis[:2] += rot_z(yaw)[:2, :2] @ v[:2] * dt
        self._pelvis[2] = wrap_angle(yaw + v[2] * dt)
        T = self.gen.p.gait_period
        support = "both"
        for k, s in enumerate(SIDES):
            ph = float(tick.phase[k])
            if LIFT_OFF <= ph <= TOUCH_DOWN:
                if self._walk_swing[s] is None:
                    # target: nominal foot under the pelvis predicted at mid-stance after touchdown
                    t_ahead = (TOUCH_DOWN - ph) * T + 0.25 * T
                    yaw_f = self._pelvis[2] + v[2] * t_ahead
                    xy = self._pelvis[:2] + rot_z(self._pelvis[2])[:2, :2] @ v[:2] * t_ahead
                    off = rot_z(yaw_f)[:2, :2] @ np.array([0.0, self._half_width if s == "left" else -self._half_width])
                    p = xy + off
                    z = float(self.gen.heightmap().lookup(np.array(p[0]), np.array(p[1])))
                    self._walk_swing[s] = (self.feet[s].copy(), pose(rot_z(yaw_f), np.array([p[0], p[1], z])))
                a, b = self._walk_swing[s]
                sp = float(swing_progress(ph + dt / T))
                w = float(swing_horizontal(sp))
                ya, yb = np.arctan2(a[1, 0], a[0, 0]), np.arctan2(b[1, 0], b[0, 0])
                pz = float(swing_height(sp, a[2, 3], b[2, 3], self.cfg.step_model.swing_clearance))
                pxy = a[:2, 3] + w * (b[:2, 3] - a[:2, 3])
                self.feet[s] = pose(rot_z(ya + w * wrap_angle(yb - ya)), np.array([pxy[0], pxy[1], pz]))
                support = "right" if s == "left" else "left"
            else:
                if self._walk_swing[s] is not None:
                    self.feet[s] = self._walk_swing[s][1]
                    self._walk_swing[s] = None
        return support

    # ---- run

    def step(self) -> tuple[CommandTick, TickRecord]:
        dt = self.gen.p.dt
        meas = MeasuredState.from_pin_q(self.cfg, self.ik.model, self.ik.q, self.gen.t)
        tick = self.gen.tick(meas)
        pelvis_xy = None
        heading = None
        com = True
        if tick.mode == "walk":
            support = self._walk_feet(tick, dt)
            pelvis_xy, heading, com = self._pelvis[:2].copy(), float(self._pelvis[2]), False
        else:
            for s in SIDES:  # a walk ended mid-swing: land the foot
                if self._walk_swing[s] is not None:
                    self.feet[s] = self._walk_swing[s][1]
                    self._walk_swing[s] = None
            support = tick.support
            if tick.swing is not None:
                sw = tick.swing
                self.feet[sw.side] = pose(rot_z(sw.yaw), sw.position)
            T = self.ik.frame("pelvis")
            self._pelvis = np.array([T[0, 3], T[1, 3], np.arctan2(T[1, 0], T[0, 0])])
        hands = {s: HandTarget(tick.hands_torso[s], "torso") for s in SIDES}
        com_xy = None
        if com:  # a balancing lower body: the support centroid, or the CoM a reach/place pose was planned with
            com_xy = tick.reference_com_xy if tick.reference_com_xy is not None else support_centroid(self.cfg, self.feet, support)
        tg = IKTargets(
            self.feet["left"].copy(),
            self.feet["right"].copy(),
            support=support,
            posture=Posture.from_array(tick.posture),
            height_ref=tick.height_ref,
            heading=heading,
            hands=hands,
            pelvis_xy=pelvis_xy,
            com_constraint=com,
            com_xy=com_xy,
            joint_reference=tick.reference_joints,
            pelvis_R=tick.reference_pelvis_R,
        )
        res = self.ik.solve(tg, max_iterations=self.p.iterations, clamp_posture=False)
        for ev in tick.events:
            if ev.kind == "attach":
                s = ev.hands[0]
                self._T_hand_obj[ev.object] = (s, ev.T_hand_object[s])
            else:
                self._T_hand_obj.pop(ev.object, None)
        for name, (s, T_ho) in self._T_hand_obj.items():
            self.objects[name] = self.ik.frame(f"{s}_hand") @ T_ho
        fp = [res.residuals[f"{s}_foot"] for s in SIDES]
        hp = [res.residuals[f"{s}_hand"] for s in SIDES]
        rec = TickRecord(
            tick.t,
            tick.mode,
            tick.task_index,
            tick.touchdown,
            res.q,
            tick.command.copy(),
            tick.phase.copy(),
            max(r.position for r in fp),
            max(r.orientation for r in fp),
            max(r.position for r in hp),
            max(r.orientation for r in hp),
            res.feasible,
            res.solve_time_s,
            res.iterations,
            {k: v.copy() for k, v in self.objects.items()},
            {s: self.ik.frame(f"{s}_hand") for s in SIDES},
        )
        return tick, rec

    def run(self) -> PlaybackResult:
        ticks: list[TickRecord] = []
        n_max = int(self.p.max_time * self.gen.p.rate)
        for _ in range(n_max):
            tick, rec = self.step()
            ticks.append(rec)
            if tick.done:
                break
        return PlaybackResult(self.scen.name, ticks, self._figures(ticks), self.gen.done, self.gen)

    def _figures(self, ticks: list[TickRecord]) -> list[TaskFigures]:
        out = []
        for rep in self.gen.reports:
            mine = [r for r in ticks if r.task_index == rep.index]
            ev = [r for r in mine if r.touchdown]
            f = TaskFigures(rep.index, rep.type, rep.ok, rep.message, report=rep)
            pos = [max(r.foot_position, r.hand_position) for r in ev]
            ori = [max(r.foot_orientation, r.hand_orientation) for r in ev]
            reach = rep.reach
            if rep.type == "reach" and mine and reach is not None and reach.grasp is not None and rep.ok:
                last = mine[-1]
                gp = [float(np.linalg.norm(last.hands[s][:3, 3] - T[:3, 3])) for s, T in reach.grasp.hands.items()]
                go = [float(geodesic_angle(last.hands[s][:3, :3], T[:3, :3])) for s, T in reach.grasp.hands.items()]
                f.grasp_residual_m, f.grasp_residual_deg = max(gp), float(np.rad2deg(max(go)))
                pos.append(max(gp))
                ori.append(max(go))
            if rep.type == "carry" and mine:  # the carry pose as held at the end of the lift
                pos.append(mine[-1].hand_position)
                ori.append(mine[-1].hand_orientation)
            task = self.scen.tasks[rep.index]
            if rep.type == "place" and mine and getattr(task, "at", None) is not None:
                f.place_error_m = float(np.linalg.norm(mine[-1].objects[task.object][:3, 3] - np.asarray(task.at)))
            if pos:
                f.max_position_residual_m = float(max(pos))
                f.max_orientation_residual_deg = float(np.rad2deg(max(ori)))
                f.evaluated_ticks = len(pos)
            if mine:
                f.max_position_any_m = float(max(max(r.foot_position, r.hand_position) for r in mine))
            out.append(f)
        return out
