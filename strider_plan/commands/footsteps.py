"""Footsteps for the generator: the planner entry, the step model's clamp, checked and explicit plans, stance transfers.

One height map, one checker: :func:`scenario_planner` is the scenario's
:class:`~strider_plan.planning.planner.FootstepPlanner`; its ``checker`` judges every foot the
generator places (:func:`checked_plan`). Nothing else may place a foot.
"""

from __future__ import annotations

import math

import numpy as np

from ..frames import frame_to_world_xy, relative_yaw, world_to_frame_xy, wrap_angle
from ..planning.plan import FootPose, FootstepPlan, Stance, StanceRelative, Step
from ..robots import SIDES, RobotConfig
from ..scenario import Scenario
from .params import GeneratorError

__all__ = ["PLANNER_TIME_LIMIT", "PLANNER_CLOCK", "plan_to_goal", "scenario_planner", "clamp_step", "stance_relative", "checked_plan", "explicit_plan", "transfer_steps"]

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
        steps.append(Step(side, f.x, f.y, f.z, f.yaw, stance_relative(f, stance), h, checker.model.duration(f.z - frm.z, duration)))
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
        steps.append(Step(side, f.x, f.y, f.z, f.yaw, stance_relative(f, stance), h, duration))
        feet[side] = f
    return FootstepPlan(start, steps, "solved", 0.0, planner="explicit")


def transfer_steps(cfg: RobotConfig, start: Stance, goal: Stance) -> list[tuple[str, FootPose]]:
    """Steps from one stance to another within the step model: alternate feet, split long moves."""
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
