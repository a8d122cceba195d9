"""OMPL body path in SE(2) over the precomputed body-validity map (`TerrainModel.body_valid`).

Why a body path and not OMPL's control planners with a step as the control: a step's validity
needs the full filter + swing check (≈ 100 µs vectorised, far more one at a time from Python),
and a kinodynamic tree would call it once per propagated step; the body path needs only a table
lookup per state (≈ 1 µs), so RRTConnect finds a route around unsteppable regions in a few
milliseconds, and the vectorised step search then lays feet along it, expanding about one node
per step where the corridor is easy (measured in `strider-plan bench plan`).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .search import BodyPath
from .terrain_model import TerrainModel

#: OMPL planners by CLI name: (OMPL class, anytime); the anytime ones refine until their budget runs out.
PLANNERS = {
    "rrtconnect": ("RRTConnect", False),
    "rrtstar": ("RRTstar", True),
    "bitstar": ("BITstar", True),
    "informedrrtstar": ("InformedRRTstar", True),
    "rrt": ("RRT", False),
}

_QUIET = False


def _quiet() -> None:
    global _QUIET
    if not _QUIET:
        from ompl import util as ou

        ou.setLogLevel(ou.LogLevel.LOG_NONE)
        _QUIET = True


def seed_ompl(seed: int) -> None:
    """Seed OMPL's global RNG: must run in a process before OMPL draws its first random number."""
    from ompl import util as ou

    _quiet()
    ou.RNG.setSeed(int(seed))


@dataclass(frozen=True)
class BodyPlanParams:
    #: Wall-clock budget for the body path (s); non-anytime planners stop at the first solution.
    time_budget: float = 0.05
    #: Anytime planners also stop after this many state-validity checks (a deterministic, seeded budget).
    anytime_checks: int = 4000
    #: Goal tolerance in OMPL's SE(2) distance (m + weighted rad): the body path may end this close to the goal.
    goal_tolerance: float = 0.25
    #: Spacing of the returned, interpolated path (m).
    spacing: float = 0.05
    #: Motion check resolution as a fraction of the validity grid cell: 1 checks every cell a
    #: motion crosses along its length.
    check_fraction: float = 1.0
    #: Shortcutting of a non-anytime planner's path: "max" (OMPL's simplifyMax), "reduce" (one
    #: reduceVertices pass), "rope" (ropeShortcutPath) or "none".
    simplify: str = "rope"
    #: Try the straight body path first (start to goal, yaw turning evenly, checked every
    #: `check_fraction` cell like OMPL's motions); where it is valid OMPL is not run.
    straight_first: bool = True
    #: B-spline smoothing passes after the shortcut (OMPL's smoothBSpline, each change checked
    #: for validity; 0: none).
    smooth: int = 5


def plan_body_path(
    tm: TerrainModel,
    start: tuple[float, float, float],
    goal: tuple[float, float, float],
    planner: str = "rrtconnect",
    params: BodyPlanParams = BodyPlanParams(),
    clock: Callable[[], float] = time.perf_counter,
    region: np.ndarray | None = None,
    clear: np.ndarray | None = None,
) -> tuple[BodyPath | None, str]:
    """A valid SE(2) pelvis path from `start` to `goal` (x, y, yaw), or (None, why). With
    `region` (a block mask, `TerrainModel.region`) the pelvis also stays over it; with `clear`
    (`TerrainModel.body_clear`) it keeps its clearance from obstacles."""
    from ompl import base as ob
    from ompl import geometric as og

    _quiet()
    if planner not in PLANNERS:
        raise ValueError(f"unknown OMPL planner {planner!r}; choose from {sorted(PLANNERS)}")
    cls_name, anytime = PLANNERS[planner]
    if clear is not None and clear.all():
        clear = None  # no obstacle: the same verdicts without the mask
    # The ends and the straight line in one vectorised call (`TerrainModel.body_ok_many`: the
    # closure's verdicts); the per-state closure only for OMPL.
    ends = tm.body_ok_many(np.array([start[0], goal[0]]), np.array([start[1], goal[1]]), np.array([start[2], goal[2]]), region, clear)
    for name, pose, ok in (("start", start, ends[0]), ("goal", goal, ends[1])):
        if not ok:
            return None, f"body {name} pose {tuple(round(v, 3) for v in pose)} has no steppable footholds near both feet or lies too close to an obstacle"
    if params.straight_first:
        line, n = _straight(start, goal, params.check_fraction * tm.params.resolution)
        if tm.body_ok_many(line[:, 0], line[:, 1], line[:, 2], region, clear).all():
            return _densify(line[[0]], goal, params.spacing), f"body path: the straight line ({n} state checks, OMPL not needed)"
    body_ok = tm.body_checker(region, clear)
    space = ob.SE2StateSpace()
    bounds = ob.RealVectorBounds(2)
    x0, y0 = tm.origin
    bounds.setLow(0, x0)
    bounds.setLow(1, y0)
    bounds.setHigh(0, x0 + tm.nx * tm.params.resolution)
    bounds.setHigh(1, y0 + tm.ny * tm.params.resolution)
    space.setBounds(bounds)
    ss = og.SimpleSetup(space)
    checks = [0]

    def valid(s: object) -> bool:
        checks[0] += 1
        return body_ok(s.getX(), s.getY(), s.getYaw())  # type: ignore[attr-defined]

    ss.setStateValidityChecker(valid)
    si = ss.getSpaceInformation()
    si.setStateValidityCheckingResolution(params.check_fraction * tm.params.resolution / space.getMaximumExtent())
    a, b = space.allocState(), space.allocState()
    for st, (x, y, yaw) in ((a, start), (b, goal)):
        st.setX(float(x))
        st.setY(float(y))
        st.setYaw(float(np.arctan2(np.sin(yaw), np.cos(yaw))))
    ss.setStartAndGoalStates(a, b, params.goal_tolerance)
    ss.setPlanner(getattr(og, cls_name)(si))
    if anytime:
        ss.setOptimizationObjective(ob.PathLengthOptimizationObjective(si))
    deadline = clock() + params.time_budget
    budget = params.anytime_checks

    def stop() -> bool:
        return clock() > deadline or (anytime and checks[0] >= budget)

    ss.solve(ob.PlannerTerminationCondition(stop))
    if not ss.haveExactSolutionPath():
        return None, f"OMPL {cls_name} found no body path in {params.time_budget:.3f} s ({checks[0]} state checks)"
    path = ss.getSolutionPath()
    if not anytime:  # shortcut RRTConnect's jagged path (anytime planners already optimise length)
        simp = og.PathSimplifier(si)
        if params.simplify == "max":
            simp.simplifyMax(path)
        elif params.simplify == "reduce":
            simp.reduceVertices(path)
        elif params.simplify == "rope":
            simp.ropeShortcutPath(path)
        elif params.simplify != "none":
            raise ValueError(f"unknown simplify {params.simplify!r}; choose max, reduce, rope or none")
        if params.smooth:
            simp.smoothBSpline(path, params.smooth)
    states = [path.getState(i) for i in range(path.getStateCount())]
    pts = np.array([[st.getX(), st.getY(), st.getYaw()] for st in states])
    return _densify(pts, goal, params.spacing), f"body path: OMPL {cls_name}, {checks[0]} state checks"


def _straight(start: tuple[float, float, float], goal: tuple[float, float, float], step: float) -> tuple[np.ndarray, int]:
    """Poses every `step` m (at least both ends) on the straight line from `start` to `goal`,
    the yaw turning evenly the short way round (as OMPL's SE(2) interpolation does), and their count."""
    n = max(2, int(np.ceil(np.hypot(goal[0] - start[0], goal[1] - start[1]) / step)) + 1)
    t = np.linspace(0.0, 1.0, n)
    dyaw = (goal[2] - start[2] + np.pi) % (2 * np.pi) - np.pi
    pts = np.stack([start[0] + t * (goal[0] - start[0]), start[1] + t * (goal[1] - start[1]), start[2] + t * dyaw], axis=1)
    return pts, n


def _densify(pts: np.ndarray, goal: tuple[float, float, float], spacing: float) -> BodyPath:
    """Resample the polyline every `spacing` m (yaw unwrapped and interpolated), ending at `goal`."""
    pts = np.vstack([pts, [goal[0], goal[1], goal[2]]])
    yaw = np.unwrap(pts[:, 2])
    seg = np.hypot(*np.diff(pts[:, :2], axis=0).T)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    n = max(2, int(np.ceil(s[-1] / spacing)) + 1)
    q = np.linspace(0.0, s[-1], n)
    return BodyPath(np.stack([np.interp(q, s, pts[:, 0]), np.interp(q, s, pts[:, 1])], axis=1), np.interp(q, s, yaw))
