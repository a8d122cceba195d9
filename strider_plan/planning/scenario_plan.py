"""Planning a scenario's `footsteps` tasks in order, and the top-view picture of the result."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from ..scenario import FootstepsTask, Scenario, WalkTask
from .plan import FootstepPlan, Stance, final_stance
from .planner import FootstepPlanner, Waypoint
from .search import BodyPath


def plan_scenario(
    planner: FootstepPlanner, scen: Scenario, goal: tuple[float, float, float] | None = None, planner_name: str | None = None, time_limit: float | None = None
) -> tuple[list[FootstepPlan], list[BodyPath]]:
    """Plans (and the OMPL body paths they follow) for the scenario's `footsteps` tasks (or one plan from `start` to `goal`).

    Between tasks the stance carries over: a plan ends where its last step put the feet; a `walk`
    task (velocity mode) ends in the nominal stance at its target pose. Tasks with explicit
    `steps` are planned through them as waypoints, so each given foothold is placed exactly and
    any step the model cannot make in one go gets intermediate steps.
    """
    if goal is not None:
        return [planner.plan(scen.start, goal, planner=planner_name, time_limit=time_limit)], list(planner.body_paths)
    stance: Stance = planner.stance_at(scen.start)
    plans, paths = [], []
    for task in scen.tasks:
        if isinstance(task, WalkTask):
            stance = planner.stance_at(task.to)
        elif isinstance(task, FootstepsTask):
            name = planner_name or task.planner
            if task.goal is not None:
                p = planner.plan(stance, task.goal, planner=name, time_limit=time_limit)
            else:
                wps = [Waypoint(s.side, s.xy[0], s.xy[1], s.yaw) for s in task.steps or ()]
                p = planner.plan(stance, None, waypoints=wps, planner=name, time_limit=time_limit)
            plans.append(p)
            paths += planner.body_paths
            stance = final_stance(p)
    return plans, paths


def render_plan(planner: FootstepPlanner, plans: Sequence[FootstepPlan], out: Path, title: str = "", body_paths: Sequence[BodyPath] = (), goal: tuple[float, float, float] | None = None) -> Path:
    """Top view: terrain, body path(s), start stance and footholds coloured by side, numbered."""
    from ..draw.topview import draw_heightmap, figure_for, foot_outline, save

    hm = planner.hm
    sole = planner.checker.filter.params.sole
    fig, ax = figure_for(hm)
    draw_heightmap(ax, hm, cmap="gray")
    for bp in body_paths:
        ax.plot(bp.xy[:, 0], bp.xy[:, 1], "-", color="tab:orange", lw=1.5, label="OMPL body path")
    colours = {"left": "tab:blue", "right": "tab:red"}
    n = 0
    for p in plans:
        for side in ("left", "right"):
            f = p.start.foot(side)
            o = foot_outline(f.x, f.y, f.yaw, sole.l_r, sole.l_f, sole.w)
            ax.plot(o[:, 0], o[:, 1], "--", color=colours[side], lw=1)
        for s in p.steps:
            n += 1
            o = foot_outline(s.x, s.y, s.yaw, sole.l_r, sole.l_f, sole.w)
            ax.fill(o[:, 0], o[:, 1], color=colours[s.side], alpha=0.45, lw=0)
            ax.plot(o[:, 0], o[:, 1], "-", color=colours[s.side], lw=1)
            ax.text(s.x, s.y, str(n), fontsize=6, ha="center", va="center")
    for side, c in colours.items():
        ax.plot([], [], "s", color=c, alpha=0.6, label=f"{side} foot")
    if goal is not None:
        ax.plot([goal[0]], [goal[1]], "g*", ms=12, label="goal (pelvis)")
    status = ", ".join(f"{p.status} ({len(p.steps)} steps, {p.planning_time_s * 1e3:.0f} ms)" for p in plans)
    ax.set_title(f"{title}\n{status}", fontsize=9)
    handles, labels = ax.get_legend_handles_labels()
    uniq = dict(zip(labels, handles))
    ax.legend(uniq.values(), uniq.keys(), loc="upper right", fontsize=7)
    return save(fig, out)


def format_plan(p: FootstepPlan) -> str:
    """A short human-readable listing of one plan."""
    lines = [f"status {p.status}  planner {p.planner}  planning time {p.planning_time_s * 1e3:.1f} ms  steps {len(p.steps)}"]
    if p.message:
        lines.append(f"  {p.message}")
    for i, s in enumerate(p.steps):
        r = s.stance_relative
        lines.append(f"  {i + 1:3d} {s.side:5s} x={s.x:+.3f} y={s.y:+.3f} z={s.z:+.3f} yaw={s.yaw:+.2f}  rel=({r.x:+.3f}, {r.y:+.3f}, {r.z:+.3f}, {r.yaw:+.2f})  h={s.swing_height:.3f}")
    nz = {k: v for k, v in p.rejections.items() if v}
    lines.append("  rejections: " + (", ".join(f"{k} {v}" for k, v in nz.items()) if nz else "none"))
    return "\n".join(lines)
