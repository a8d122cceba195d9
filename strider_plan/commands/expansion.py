"""Task expansion: one scenario task → the generator's actions, planned from the stance as measured.

``stand`` and ``walk`` expand directly; ``footsteps`` through a checked plan or the planner;
``reach`` through reach-aware stance selection and a stance transfer; ``carry`` and ``place``
through the grasp of the reach before and the IK; ``clip`` into a clip play and hands back.
"""

from __future__ import annotations

import math

import numpy as np

from ..frames import rot_z
from ..planning.plan import FootPose, FootstepPlan, Stance
from ..planning.planner import Waypoint
from ..scenario import CarryTask, ClipTask, FootstepsTask, PlaceTask, ReachTask, StandTask, WalkTask
from .actions import Action, ClipPlay, Emit, Pose, Stand, Steps, Walk
from .context import GeneratorContext
from .footsteps import checked_plan, transfer_steps
from .params import GeneratorError
from .state import BodyFrames, Event

__all__ = ["expand_task", "stance_transfer"]


def stance_transfer(gen: GeneratorContext, start: Stance, goal: Stance) -> tuple[FootstepPlan | None, str]:
    """Steps from ``start`` to the stance ``goal``: the direct transfer (:func:`transfer_steps`)
    when the planner's checker accepts each of its steps, else the planner's own plan through
    the goal footholds as waypoints (last-moved foot last). (None, why) when neither works."""
    try:
        steps = transfer_steps(gen.cfg, start, goal)
    except GeneratorError as e:
        steps, problems = [], [str(e)]
    else:
        plan, problems = checked_plan(gen.checker(), start, steps, gen.p.step_duration)
        if not problems:
            return plan, ""
    order = [s for s, _ in steps[::-1]]
    last = list(dict.fromkeys(order + ["right", "left"]))[:2][::-1]  # each foot once, the direct transfer's last foot last
    wps = [Waypoint(s, goal.foot(s).x, goal.foot(s).y, goal.foot(s).yaw) for s in last]
    plan, why = _plan_through(gen, start, wps)
    if plan is None:
        return None, f"the direct transfer fails the step checker ({'; '.join(problems)}) and {why}"
    return plan, ""


def _plan_through(gen: GeneratorContext, start: Stance, waypoints: list) -> tuple[FootstepPlan | None, str]:
    """The footstep planner's plan from ``start`` through ``waypoints`` (in order), or (None, why)."""
    plan = gen.footstep_planner().plan(start, waypoints=waypoints)
    if plan.status != "solved":
        return None, f"the planner found no plan ({plan.status}: {plan.message})"
    return plan, ""


def expand_task(gen: GeneratorContext, i: int, fr: BodyFrames) -> list[Action]:
    task = gen.scen.tasks[i]
    p = gen.p
    gen._task_clip = None
    post = gen._posture_of(getattr(task, "posture", None))
    if post is not None and not isinstance(task, ReachTask):
        # a reach steps to its stance at the posture held so far (a crouch while stepping swings
        # the knee forward, e.g. into the table the object stands on); its grasp pose sets the posture
        gen._posture_target = post
    if isinstance(task, StandTask):
        return [Stand("stand", task.duration)]
    if isinstance(task, WalkTask):
        gen._task_clip = gen._clip_of(task.clip)
        gen._clip_t = 0.0
        return [Walk("walk", np.array(task.to, float), task.speed), Stand("settle", p.settle_time)]
    if isinstance(task, FootstepsTask):
        gen._task_clip = gen._clip_of(task.clip)
        gen._clip_t = 0.0
        start = gen._stance(fr)
        if task.steps is not None:
            hm = gen.heightmap()
            tg = []
            for sp in task.steps:
                z = float(hm.lookup(np.array(sp.xy[0]), np.array(sp.xy[1]))) if sp.z is None else sp.z
                if not math.isfinite(z):
                    raise GeneratorError(f"{gen.scen.name}: tasks.{i}: step at {sp.xy} lies off the height map")
                tg.append((sp.side, FootPose(float(sp.xy[0]), float(sp.xy[1]), z, float(sp.yaw))))
            plan, problems = checked_plan(gen.checker(), start, tg, p.step_duration, keep_z=any(sp.z is not None for sp in task.steps))
            if problems:
                # not executable as given from the stance as measured: the planner places them as
                # waypoints, with the steps in between that it needs (or says why it cannot)
                plan, why = _plan_through(gen, start, [Waypoint(s, f.x, f.y, f.yaw) for s, f in tg])
                if plan is None:
                    raise GeneratorError(f"{gen.scen.name}: tasks.{i}: explicit footstep rejected by the footstep planner's step checker — {'; '.join(problems)}; as waypoints of the planner: {why}")
        else:
            assert task.goal is not None
            plan = gen.planner(gen.scen, start, tuple(task.goal), task.planner)
        gen.reports[i].plan = plan
        return [Steps("steps", plan), Stand("settle", p.settle_time)]
    if isinstance(task, ReachTask):
        return _expand_reach(gen, i, task, fr)
    if isinstance(task, CarryTask):
        return _expand_carry(gen, i, task, fr)
    if isinstance(task, PlaceTask):
        return _expand_place(gen, i, task, fr)
    if isinstance(task, ClipTask):
        clip = gen._clip_of(task.clip)
        assert clip is not None
        dur = task.clip.duration or clip.duration
        return [ClipPlay("clip", clip, dur), Pose("hands_back", None, dict(gen._hand_nominal), 0.0)]
    raise GeneratorError(f"{gen.scen.name}: tasks.{i}: unknown task type {task.type!r}")


def _expand_reach(gen: GeneratorContext, i: int, task: ReachTask, fr: BodyFrames) -> list[Action]:
    from ..wbik.reach import select_stance
    from ..wbik.solver import Posture

    obj = gen.scen.object(task.object)
    post = gen._posture_of(task.posture)
    res = select_stance(gen.ik(), gen.heightmap(), obj, task.grasp, gen._pelvis_pose(fr)[:2], None if post is None else Posture.from_array(post), checker=gen.checker())
    rep = gen.reports[i]
    rep.reach = res
    if not res.reachable:
        rep.ok = False
        rep.message = res.message
        return [Stand("unreachable", gen.p.settle_time)]
    assert res.best is not None and res.best.ik is not None and res.grasp is not None
    rep.stance, rep.ik = res.stance, res.best.ik
    acts: list[Action] = []
    plan, why = stance_transfer(gen, gen._stance(fr), res.stance)
    if plan is None:
        rep.ok = False
        rep.message = f"reach '{task.object}': no valid steps to the chosen stance: {why}"
        return [Stand("no_transfer", gen.p.settle_time)]
    if plan.steps:
        rep.plan = plan
        acts += [Steps("adjust", plan), Stand("settle", gen.p.settle_time)]
    hands = dict(gen._hand_target)
    assert res.best.hands_torso is not None
    hands.update(res.best.hands_torso)
    gen._grasp = res.grasp
    acts.append(Pose("grasp", res.best.ik.posture.as_array(), hands, gen.p.grasp_hold, res.best.com_xy, res.best.ik.joints, res.best.pelvis_R))
    return acts


def _expand_carry(gen: GeneratorContext, i: int, task: CarryTask, fr: BodyFrames) -> list[Action]:
    g = getattr(gen, "_grasp", None)
    if g is None or g.object != task.object:
        gen.reports[i].ok = False
        gen.reports[i].message = f"carry '{task.object}': no grasp of it (the reach before failed or is missing)"
        return [Stand("no_grasp", gen.p.settle_time)]
    ev = Event("attach", task.object, tuple(g.hands), {s: T.copy() for s, T in g.T_hand_object.items()})
    # carry pose: the grasp frame (x along the approach, at the object's centre) at carry_offset
    # in the torso frame, axes along the torso's, the hands as laid out in it. (Not the object's
    # own axes: a box approached along its y axis would turn the hands by 90 degrees.)
    hands = dict(gen._hand_nominal)
    if len(g.hands) > 1:
        T_tg = np.eye(4)
        T_tg[:3, 3] = gen.p.carry_offset
        T_tg[2, 3] = max(T_tg[2, 3], _carry_height(gen, task.object, g, fr))
        for s, H in g.hands_in_approach().items():
            hands[s] = T_tg @ H
    else:
        (s,) = g.hands
        H = gen._hand_target[s].copy()  # the grasp's torso-frame pose: keep its orientation
        off = np.array(gen.p.carry_hand_offset) * np.array([1.0, 1.0 if s == "right" else -1.0, 1.0])
        H[:3, 3] = gen._hand_nominal[s][:3, 3] + off
        hands[s] = H
    # lift straight up first (world z in the torso frame as measured now), posture unchanged
    lifted = dict(gen._hand_target)
    up = fr.trunk[:3, :3].T @ np.array([0.0, 0.0, gen.p.carry_lift])
    for s in g.hands:
        lifted[s] = gen._hand_target[s].copy()
        lifted[s][:3, 3] += up
    return [Emit("attach", ev), Pose("lift", None, lifted, 0.0, None, carry=True), Pose("carry", gen._nominal_posture.copy(), hands, gen.p.carry_hold, None, carry=True)]


def _carry_height(gen: GeneratorContext, name: str, g, fr: BodyFrames) -> float:
    """Torso-frame z of the grasp frame at which ``name``'s bottom clears the highest terrain
    under its footprint by ``carry_clearance`` with the robot standing at its nominal posture
    on its lower foot."""
    from ..wbik.grasp import object_pose

    obj = gen.scen.object(name)
    size = np.asarray(obj.size, dtype=float)
    T_o = object_pose(obj)  # the scenario's pose: where it is picked up (a placed object is not carried again)
    hm = gen.heightmap()
    u, v = np.meshgrid(np.linspace(-0.5, 0.5, 7) * size[0], np.linspace(-0.5, 0.5, 7) * size[1])
    pts = T_o[:2, :2] @ np.stack([u.ravel(), v.ravel()]) + T_o[:2, 3:4]
    top = float(np.nanmax(hm.lookup_exact(pts[0], pts[1])))
    sole = min(fr.left_foot[2, 3], fr.right_foot[2, 3])
    return top + gen.p.carry_clearance + 0.5 * size[2] - (sole + gen._trunk_z0)


def _expand_place(gen: GeneratorContext, i: int, task: PlaceTask, fr: BodyFrames) -> list[Action]:
    from dataclasses import replace

    from ..wbik.solver import HandTarget, IKTargets, Posture, support_centroid, torso_hand_targets

    g = getattr(gen, "_grasp", None)
    if g is None or g.object != task.object or task.object not in gen.attached:
        gen.reports[i].ok = False
        gen.reports[i].message = f"place '{task.object}': it is not carried"
        return [Stand("not_carried", gen.p.settle_time)]
    rel = Event("release", task.object, tuple(g.hands))
    acts: list[Action] = []
    if task.at is not None:
        heading = float(gen._pelvis_pose(fr)[2])
        T_obj = np.eye(4)
        T_obj[:3, :3] = rot_z(heading)
        T_obj[:3, 3] = task.at
        hands_w = {s: T_obj @ np.linalg.inv(T_ho) for s, T_ho in g.T_hand_object.items()}
        ik = gen.ik()
        st = gen._stance(fr)
        from ..wbik.reach import foot_T

        feet = {"left": foot_T(st.left), "right": foot_T(st.right)}
        base = IKTargets(
            feet["left"], feet["right"], posture=Posture.from_array(gen._posture_target), heading=heading, com_xy=support_centroid(gen.cfg, feet, "both"), hands=ik.free_hand_targets(hands_w)
        )
        ik.reset(gen._measured_q())  # warm start: the robot as measured
        placing = {**base.hands, **{s: HandTarget(T) for s, T in hands_w.items()}}  # a free hand stays at q0, as commanded
        ik.solve(replace(base, hands=placing))
        res = ik.solve(replace(base, hands=placing, hard_feet=True))
        rep = gen.reports[i]
        rep.ik = res
        com = ik.robot.com_world()[:2].copy()
        pelvis_R = ik.frame("pelvis")[:3, :3].copy()
        hands_t, _executed, world = torso_hand_targets(ik, replace(base, posture=res.posture), hands_w, com_xy=com)
        miss = {s: r for s, r in world.items() if r.position > gen.p.place_tol[0] or r.orientation > gen.p.place_tol[1]}
        feasible = res.feasible or all(r.startswith(tuple(f"{s}_hand" for s in hands_w)) for r in res.reasons)
        if not feasible or miss:
            rep.ok = False
            why = list(res.reasons) + [f"{s}_hand as executed {r.position * 100:.1f} cm / {np.rad2deg(r.orientation):.1f} deg" for s, r in miss.items()]
            rep.message = f"unreachable: place '{task.object}' at {tuple(task.at)} from the current stance: " + "; ".join(why)
        hands = dict(gen._hand_target)
        hands.update(hands_t)
        acts.append(Pose("place", res.posture.as_array(), hands, gen.p.grasp_hold, com, res.joints, pelvis_R))
    acts += [Emit("release", rel), Pose("hands_back", gen._nominal_posture.copy(), dict(gen._hand_nominal), 0.0)]
    gen._carry = None
    return acts
