"""Command: `plan` (footstep plan of a scenario)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from ..errors import UserError
from ..scenario import FootstepsTask, load_scenario
from .planner import PLANNER_NAMES, FootstepPlanner, GoalError, PlannerParams


def _plan(args: argparse.Namespace) -> int:
    from .scenario_plan import format_plan, plan_scenario, render_plan

    scen = load_scenario(args.scenario)
    goal = tuple(args.goal) if args.goal else None
    if goal is None and not any(isinstance(t, FootstepsTask) for t in scen.tasks):
        raise UserError(f"{args.scenario}: the scenario has no 'footsteps' task; give --goal X Y YAW")
    try:
        params = PlannerParams(planner=args.planner, time_limit=args.time_limit)
    except ValueError as e:
        raise UserError(str(e)) from None
    planner = FootstepPlanner.from_scenario(scen, params)
    goals = [goal] if goal else [t.goal for t in scen.tasks if isinstance(t, FootstepsTask) and t.goal is not None]
    for g in goals:
        try:
            planner.check_goal(g)  # type: ignore[arg-type]
        except GoalError as e:
            raise UserError(f"bad goal {list(g)}: {e}") from None
    plans, paths = plan_scenario(planner, scen, goal, args.planner if args.planner_given else None, args.time_limit)  # type: ignore[arg-type]
    print(f"{scen.name}: terrain model {planner.terrain.build_time_s * 1e3:.0f} ms (once per map)")
    for i, p in enumerate(plans):
        print(f"plan {i + 1}/{len(plans)}: {format_plan(p)}")
    if args.json:
        data = plans[0].to_json() if len(plans) == 1 else [p.to_json() for p in plans]
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(data, indent=1))
        print(f"wrote {args.json}")
    if args.png:
        print(f"wrote {render_plan(planner, plans, Path(args.png), f'{scen.name}: {args.planner}', paths, goal)}")
    return 0 if all(p.status == "solved" for p in plans) else 1


class _Given(argparse.Action):
    def __call__(self, parser: argparse.ArgumentParser, ns: argparse.Namespace, values: object, option: str | None = None) -> None:
        setattr(ns, self.dest, values)
        ns.planner_given = True


def register(commands: argparse._SubParsersAction, bench: argparse._SubParsersAction) -> None:
    p = commands.add_parser("plan", help="plan footsteps for a scenario's footsteps task(s) or to --goal (exit 1 unless all solved)")
    p.add_argument("scenario")
    p.add_argument("--goal", nargs=3, type=float, metavar=("X", "Y", "YAW"), help="pelvis goal pose (default: the scenario's tasks)")
    p.add_argument("--planner", choices=PLANNER_NAMES, default="rrtconnect", action=_Given, help="OMPL body path + step search, or the A* footstep lattice (default rrtconnect)")
    p.add_argument("--time-limit", type=float, default=2.0, help="seconds per plan (default 2)")
    p.add_argument("--json", help="write the plan (a list for several tasks) as JSON here")
    p.add_argument("--png", help="write a top view of terrain, body path and footholds here")
    p.set_defaults(func=_plan, planner_given=False)
