"""Footstep planning: step model, swing curves, OMPL body path + step search, A* lattice baseline.

Public API (imported on first use, so `planning.plan` / `planning.swing` stay cheap to import)::

    from strider_plan.planning import FootstepPlanner, PlannerParams, Waypoint
    planner = FootstepPlanner.from_scenario(scen)             # builds the terrain model once
    plan = planner.plan(scen.start, (4.0, 0.0, 0.0))          # pelvis pose → nominal stance
    plan = planner.replan(current_stance, (4.0, 0.0, 0.0), next_side="left")
"""

from __future__ import annotations

import importlib
from typing import Any

_LAZY = {
    "plan": ["FootPose", "FootstepPlan", "Stance", "StanceRelative", "Step", "final_stance"],
    "planner": ["PLANNER_NAMES", "FootstepPlanner", "GoalError", "PlannerParams", "Waypoint", "verify_plan"],
    "step_model": ["StepChecker", "StepModel"],
}
_WHERE = {name: mod for mod, names in _LAZY.items() for name in names}
__all__ = list(_WHERE)


def __getattr__(name: str) -> Any:
    if name in _WHERE:
        value = getattr(importlib.import_module(f"{__name__}.{_WHERE[name]}"), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
