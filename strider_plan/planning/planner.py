"""The footstep planner: `FootstepPlanner(...).plan(start, goal)` → `FootstepPlan`.

Planners (`PlannerParams.planner`):
* an OMPL name (`rrtconnect`, `rrtstar`, `bitstar`, `prmstar`, ...): OMPL plans the pelvis path
  in SE(2) over the precomputed body-validity map, then the vectorised step search lays feet along
  it (guided heuristic, corridor). If OMPL finds no body path, or the feet cannot be laid inside
  the corridor, the same search runs unguided (the lattice heuristic) in the time left; the plan's
  `message` says which happened.
* `astar`: the footstep-lattice A* (IHMC / ViGIR style) with the same step model, filter and cost.

Both search with the goal's cost-to-go field (`cost_to_go`: walking distance round walls and
out of dead ends); the OMPL body path keeps its clearance from the field's obstacles.

Every planned step went through `StepChecker.check` (step model ∧ (C1 ∨ C2) ∧ C3 ∧ swing
clearance) against its stance foot. Before searching, the planner certifies `no_plan` where it
can: goal footholds that the filter rejects, a goal outside the start's component of the
reachability relaxation (`TerrainModel.connected`), or walls no swing clears round the start or
the goal (`TerrainModel.walled_off`). From any start stance it may first turn the feet on the
spot toward the walk (`FootstepPlanner._turn_round`); on its time limit it returns the best plan
so far with status `timeout`; `PlannerParams.improve` adds an anytime improvement pass.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import Literal

import numpy as np

from ..footholds.filter import FilterParams
from ..frames import relative_yaw
from ..terrain.heightmap import HeightMap
from .expansion import _lattice_tables
from .ompl_body import PLANNERS as OMPL_PLANNERS
from .ompl_body import BodyPlanParams, plan_body_path
from .plan import FootPose, FootstepPlan, Side, Stance, StanceRelative, Step
from .search import BodyPath, GoalSpec, SearchParams, SearchResult, astar_heuristic, footstep_search, guided_heuristic
from .step_model import REASON_NAMES, StepChecker, StepModel, reason_names, side_sign
from .terrain_model import TerrainModel, TerrainModelParams

#: Every selectable planner name.
PLANNER_NAMES: tuple[str, ...] = (*OMPL_PLANNERS, "astar")

Pose2 = tuple[float, float, float]


class GoalError(ValueError):
    """A goal the planner cannot use at all (off the map, footholds inside an obstacle)."""


@dataclass(frozen=True)
class Waypoint:
    """An explicit foothold the plan must place: side, world x, y and yaw."""

    side: Side
    x: float
    y: float
    yaw: float = 0.0


@dataclass(frozen=True)
class PlannerParams:
    #: Planner name, one of PLANNER_NAMES.
    planner: str = "rrtconnect"
    #: Time limit of one plan (s, on `clock`): past it the result is `timeout`.
    time_limit: float = 2.0
    body: BodyPlanParams = BodyPlanParams()
    search: SearchParams = SearchParams()
    terrain: TerrainModelParams = TerrainModelParams()
    #: Clock of `time_limit`: "wall" (real time, for a robot) or "cpu" (this process's CPU time,
    #: for benchmarks on a shared machine, where wall time depends on the neighbours' load).
    clock: Literal["wall", "cpu"] = "wall"
    #: Patch samples per axis with which the planner runs the foothold filter (3, 5 or 7; None:
    #: the robot config's `filter.samples`, the paper's 3).
    filter_samples: int | None = 5
    #: Share of the time left that the guided step search may use before the unguided lattice
    #: search takes over (OMPL planners only).
    guided_share: float = 0.5
    #: Heading error (rad) of the stance from the way the cost-to-go walks from it beyond which the plan first
    #: turns the feet on the spot (`FootstepPlanner._turn_round`; None: never), when the goal is farther than `turn_round_distance` (m).
    turn_round: float | None = 1.2
    turn_round_distance: float = 1.0
    #: Anytime: after the first solution a lattice search of weight `improve_weight` may run this many times its
    #: time (never past `time_limit`; 0: off); its plan replaces the first where it has fewer steps.
    improve: float = 0.0
    improve_weight: float = 2.0

    def __post_init__(self) -> None:
        if self.planner not in PLANNER_NAMES:
            raise ValueError(f"unknown planner {self.planner!r}; choose from {', '.join(PLANNER_NAMES)}")
        if self.time_limit <= 0:
            raise ValueError(f"time_limit must be > 0, got {self.time_limit}")


class FootstepPlanner:
    """Plans on one height map; build once, then `plan` / `replan` as often as needed."""

    def __init__(self, hm: HeightMap, filter_params: FilterParams, model: StepModel, params: PlannerParams = PlannerParams()) -> None:
        self.hm = hm
        self.model = model
        self.params = params
        if params.filter_samples is not None:
            filter_params = filter_params.with_(patch=params.filter_samples)
        self.checker = StepChecker(hm, filter_params, model)
        self.terrain = TerrainModel(self.checker.filter, model, params.terrain)
        if params.search.w_toe:
            self.checker.toe_rise(params.search.toe_ahead)  # per-map tables, built with the terrain model
            self.checker.flat_area(params.search.toe_ahead, params.search.toe_tolerance)
        else:
            self.checker.flat_area((), np.inf)
        self.checker.precompute_flat_swings()
        # Per-map and per-lattice tables the searches read, built here rather than in the first plan.
        _lattice_tables(self.checker, params.search)
        self.terrain.walk.map_cells(hm)
        #: The OMPL body paths the last `plan` call laid its steps along (for pictures).
        self.body_paths: list[BodyPath] = []

    @classmethod
    def from_scenario(cls, scen: object, params: PlannerParams = PlannerParams(), **model_overrides: float) -> FootstepPlanner:
        """The scenario's height map and its robot's filter and step-model defaults."""
        from ..robots import load_robot_config
        from ..terrain.terrain import Terrain

        cfg = load_robot_config(scen.robot)  # type: ignore[attr-defined]
        hm = Terrain.from_scenario(scen).heightmap()  # type: ignore[arg-type]
        return cls(hm, FilterParams.from_robot(cfg), StepModel.from_robot(cfg, **model_overrides), params)

    # ------------------------------------------------------------------ stances

    def foot_at(self, x: float, y: float, yaw: float) -> FootPose:
        """A foot frame at (x, y, yaw) standing on the map (conservative height)."""
        z = float(self.hm.lookup(np.array(x), np.array(y)))
        if not np.isfinite(z):
            raise GoalError(f"foot at ({x:.3f}, {y:.3f}) lies off the height map {tuple(round(v, 2) for v in self.hm.extent)}")
        return FootPose(float(x), float(y), z, float(yaw))

    def stance_at(self, pose: Pose2) -> Stance:
        """Nominal stance under a pelvis pose (x, y, yaw): feet at ± half the nominal width."""
        x, y, yaw = (float(v) for v in pose)
        w2 = 0.5 * self.model.nominal_width
        nx, ny = -np.sin(yaw), np.cos(yaw)
        return Stance(self.foot_at(x + w2 * nx, y + w2 * ny, yaw), self.foot_at(x - w2 * nx, y - w2 * ny, yaw))

    def check_goal(self, goal: Pose2) -> Stance:
        """The goal stance, or GoalError when it is off the map or a goal foot fails the filter's shape test."""
        x0, y0, x1, y1 = self.hm.extent
        if not (x0 <= goal[0] < x1 and y0 <= goal[1] < y1):
            raise GoalError(f"goal ({goal[0]:.3f}, {goal[1]:.3f}) lies off the height map x∈[{x0:.2f}, {x1:.2f}), y∈[{y0:.2f}, {y1:.2f})")
        st = self.stance_at(goal)
        feet = (st.left, st.right)
        res = self.checker.filter.evaluate(np.array([f.x for f in feet]), np.array([f.y for f in feet]), 0.0, np.array([f.yaw for f in feet]), np.array([f.z for f in feet]))
        for k, side in enumerate(("left", "right")):
            f = feet[k]
            if not (res.c1[k] | res.c2[k]):
                raise GoalError(f"goal {side} foothold ({f.x:.3f}, {f.y:.3f}) is not steppable (fails C1 and C2: inside an obstacle, on an edge or too rough)")
        return st

    # ------------------------------------------------------------------ planning

    def plan(
        self, start: Stance | Pose2, goal: Pose2 | None = None, *, waypoints: Sequence[Waypoint] = (), first_side: Side | None = None, planner: str | None = None, time_limit: float | None = None
    ) -> FootstepPlan:
        """Plan from `start` (a stance, or a pelvis pose → nominal stance) through the explicit
        `waypoints` (in order) to the nominal stance at pelvis pose `goal` (omit to end at the
        last waypoint). `first_side` forces the first swing foot (default: whichever is better)."""
        t0 = time.perf_counter()
        p = replace(self.params, **{k: v for k, v in (("planner", planner), ("time_limit", time_limit)) if v is not None})
        clock = time.perf_counter if p.clock == "wall" else time.process_time
        deadline = clock() + p.time_limit
        stance = start if isinstance(start, Stance) else self.stance_at(start)
        self.body_paths = []
        rej = {name: 0 for name in REASON_NAMES.values()}
        if goal is None and not waypoints:
            raise ValueError("give a goal, waypoints, or both")
        try:
            goal_stance = self.check_goal(goal) if goal is not None else None
        except GoalError as e:
            return FootstepPlan(stance, [], "no_plan", time.perf_counter() - t0, p.planner, rej, f"bad goal: {e}")
        segments: list[tuple[GoalSpec, Pose2]] = []
        for k, w in enumerate(waypoints):
            try:
                foot = self.foot_at(w.x, w.y, w.yaw)
            except GoalError as e:
                return FootstepPlan(stance, [], "no_plan", time.perf_counter() - t0, p.planner, rej, f"waypoint {k}: {e}")
            res = self.checker.filter.evaluate(foot.x, foot.y, 0.0, foot.yaw, foot.z)
            if not (res.c1 | res.c2):
                return FootstepPlan(
                    stance, [], "no_plan", time.perf_counter() - t0, p.planner, rej, f"waypoint {k} ({w.side} at {w.x:.3f}, {w.y:.3f}) is not steppable: the sole does not fit (fails C1 and C2)"
                )
            w2 = side_sign(w.side) * 0.5 * self.model.nominal_width
            body = (w.x + w2 * np.sin(w.yaw), w.y - w2 * np.cos(w.yaw), w.yaw)
            segments.append((GoalSpec({w.side: foot}), body))
        if goal_stance is not None:
            segments.append((GoalSpec({"left": goal_stance.left, "right": goal_stance.right}), tuple(float(v) for v in goal)))  # type: ignore[arg-type]
        steps: list[Step] = []
        feet_z = {sd: stance.foot(sd).z for sd in ("left", "right")}
        messages: list[str] = []
        sides: tuple[Side, ...] = (first_side,) if first_side else ("left", "right")
        for k, (spec, body_goal) in enumerate(segments):
            why = self._certify(stance, spec)
            if why:
                return FootstepPlan(self._start_of(start, stance, steps), steps, "no_plan", time.perf_counter() - t0, p.planner, rej, f"segment {k}: {why}")
            turn, stance, sides = self._turn_round(stance, spec, sides, rej)
            res, msg = self._segment(stance, spec, body_goal, sides, p, deadline, rej, clock)
            if turn:
                msg = f"{len(turn)} steps turning on the spot first; {msg}"
            messages.append(msg)
            if res.status == "no_plan":
                return FootstepPlan(self._start_of(start, stance, steps), steps, res.status, time.perf_counter() - t0, p.planner, rej, f"segment {k}: {res.message}; {msg}")
            for side, placed, st, h in turn + res.nodes:
                steps.append(self._step(side, placed, st, h, float(placed[2]) - feet_z[side]))
                feet_z[side] = float(placed[2])
            if res.status != "solved":  # timeout: the best plan so far (its steps are valid, the goal is not reached)
                return FootstepPlan(self._start_of(start, stance, steps), steps, res.status, time.perf_counter() - t0, p.planner, rej, f"segment {k}: {res.message}; {msg}")
            stance = res.final or stance
            last = res.nodes[-1][0] if res.nodes else None
            sides = (("right",) if last == "left" else ("left",)) if last else sides
        plan = FootstepPlan(self._start_of(start, stance, steps), steps, "solved", time.perf_counter() - t0, p.planner, rej, "; ".join(messages))
        return plan

    def replan(
        self, stance: Stance, goal: Pose2 | None = None, *, next_side: Side | None = None, waypoints: Sequence[Waypoint] = (), planner: str | None = None, time_limit: float | None = None
    ) -> FootstepPlan:
        """Plan again from the robot's current stance (measured footholds) mid-course; the terrain
        model is reused, so this costs one query. `next_side` fixes the foot that swings first
        (the one not bearing weight); by default either."""
        return self.plan(stance, goal, waypoints=waypoints, first_side=next_side, planner=planner, time_limit=time_limit)

    # ------------------------------------------------------------------ internals

    def _start_of(self, start: Stance | Pose2, stance: Stance, steps: list[Step]) -> Stance:
        return start if isinstance(start, Stance) else self.stance_at(start)

    def _certify(self, stance: Stance, spec: GoalSpec) -> str:
        """Why no plan can exist (empty when the relaxation cannot tell)."""
        starts = [(f.x, f.y, f.z) for f in (stance.left, stance.right)]
        feet = list(spec.feet.items())
        if len(feet) == 2:  # each goal foot against the other, in one filter call
            (sa, fa), (sb, fb) = feet
            r = self.checker.filter.evaluate(
                np.array([fa.x, fb.x]), np.array([fa.y, fb.y]), np.array([relative_yaw(fa.yaw, fb.yaw), relative_yaw(fb.yaw, fa.yaw)]), np.array([fb.yaw, fa.yaw]), np.array([fb.z, fa.z])
            )
            for k, side in enumerate((sa, sb)):
                if not bool(r.accepted[k]):
                    return f"the goal's {side} foothold fails {'/'.join(r.reason_names(k))} against the other goal foot"
        for side, f in feet:
            if not self.terrain.connected(starts, (f.x, f.y, f.z), with_c3=False):
                return f"no steppable route reaches the {side} goal foothold ({f.x:.2f}, {f.y:.2f}): a gap or unsteppable region wider than a step separates it from the start"
            if not self.terrain.connected(starts, (f.x, f.y, f.z), with_c3=True):
                return f"every route to the {side} goal foothold ({f.x:.2f}, {f.y:.2f}) needs a height change above z_max = {self.checker.filter.params.z_max} m (C3)"
        field = self.terrain.goal_field([(f.x, f.y, f.z) for _, f in feet])
        walk, _ = field.lookup(np.array([p[0] for p in starts]), np.array([p[1] for p in starts]))
        if not np.isfinite(walk).any():  # the cost-to-go grid sees no way round: is there none at all?
            for side, f in feet:
                if self.terrain.walled_off(starts, (f.x, f.y)):
                    return f"walls higher than any swing enclose the {side} goal foothold ({f.x:.2f}, {f.y:.2f}) or the start"
        return ""

    def _turn_round(self, stance: Stance, spec: GoalSpec, sides: tuple[Side, ...], rej: dict[str, int]) -> tuple[list, Stance, tuple[Side, ...]]:
        """Steps that turn the feet on the spot toward the way the cost-to-go walks from here,
        when that way is more than `PlannerParams.turn_round` off the stance's heading and the
        goal is farther than a step or two; (steps, stance after them, sides that may swing next).
        Each step passes `StepChecker.check` against its stance foot; at the first that does not,
        the turn stops there (the search turns the rest, as it always could). A lattice search
        sees no progress while it turns round (eight steps for a half turn), so out of a dead end
        it flooded hundreds of nodes."""
        p, m = self.params, self.model
        body = _body_of(stance)
        ref = next(iter(spec.feet.values()))
        if p.turn_round is None or np.hypot(ref.x - body[0], ref.y - body[1]) < p.turn_round_distance:
            return [], stance, sides
        field = self.terrain.goal_field([(f.x, f.y, f.z) for f in spec.feet.values()])
        _, way = field.lookup(np.array([body[0]]), np.array([body[1]]))
        if not np.isfinite(way[0]) or abs(float(relative_yaw(way[0], body[2]))) <= p.turn_round:
            return [], stance, sides
        err = float(relative_yaw(way[0], body[2]))
        turn = np.sign(err)
        feet = {"left": stance.left, "right": stance.right}
        first: Side = "left" if turn > 0 else "right"  # the foot on the turning side opens the turn
        side: Side = first if first in sides else sides[0]
        steps: list = []
        yaw, w2 = body[2], 0.5 * m.nominal_width
        while abs(err) > p.search.turn_tolerance and len(steps) < 2 * int(np.ceil(np.pi / m.max_yaw)) + 2:
            other = "right" if side == "left" else "left"
            st, sw = feet[other], feet[side]
            new_yaw = st.yaw + float(np.clip(relative_yaw(way[0], st.yaw), -0.9 * m.max_yaw, 0.9 * m.max_yaw))
            sgn = side_sign(side)
            tx, ty = body[0] - sgn * w2 * np.sin(new_yaw), body[1] + sgn * w2 * np.cos(new_yaw)
            sp, fp = np.array([st.x, st.y, st.z, st.yaw]), np.array([sw.x, sw.y, sw.z, sw.yaw])
            chk = self.checker.check(sp, fp, sgn, np.array([tx]), np.array([ty]), np.array([new_yaw]))
            if not chk.accepted[0]:
                break
            placed = np.array([tx, ty, float(chk.z[0]), new_yaw])
            steps.append((side, placed, sp, float(chk.swing_height[0])))
            feet[side] = FootPose(float(tx), float(ty), float(chk.z[0]), float(new_yaw))
            yaw = _body_of(Stance(feet["left"], feet["right"]))[2]
            err = float(relative_yaw(way[0], yaw))
            side = other
        if not steps:
            return [], stance, sides
        return steps, Stance(feet["left"], feet["right"]), (side,)

    def _segment(
        self, stance: Stance, spec: GoalSpec, body_goal: Pose2, sides: tuple[Side, ...], p: PlannerParams, deadline: float, rej: dict[str, int], clock: Callable[[], float]
    ) -> tuple[SearchResult, str]:
        """The first solution, then (anytime) a lattice search with a lighter weight in the time
        `PlannerParams.improve` grants, kept where it needs fewer steps."""
        t0 = clock()
        res, msg = self._first(stance, spec, body_goal, sides, p, deadline, rej, clock)
        if res.status != "solved" or not p.improve or not res.nodes:
            return res, msg
        now = clock()
        until = min(deadline, now + p.improve * (now - t0))
        sp = replace(p.search, astar_weight=p.improve_weight)
        field = self.terrain.goal_field([(f.x, f.y, f.z) for f in spec.feet.values()])
        better = footstep_search(self.checker, stance, spec, astar_heuristic(spec, self.model, sp, height=self.hm.lookup, field=field), sp, until, sides, rejections={}, clock=clock, field=field)
        if better.status == "solved" and len(better.nodes) < len(res.nodes):
            return better, f"{msg}; improved by a lattice search of weight {p.improve_weight:g} ({len(res.nodes)} -> {len(better.nodes)} steps, {better.effort()})"
        return res, msg

    def _first(
        self, stance: Stance, spec: GoalSpec, body_goal: Pose2, sides: tuple[Side, ...], p: PlannerParams, deadline: float, rej: dict[str, int], clock: Callable[[], float]
    ) -> tuple[SearchResult, str]:
        sp = p.search
        field = self.terrain.goal_field([(f.x, f.y, f.z) for f in spec.feet.values()])
        lattice_h = astar_heuristic(spec, self.model, sp, height=self.hm.lookup, field=field)
        if p.planner == "astar":
            res = footstep_search(self.checker, stance, spec, lattice_h, sp, deadline, sides, rejections=rej, clock=clock, field=field)
            return res, f"A* footstep lattice ({res.effort()})"
        body_start = _body_of(stance)
        region = self.terrain.region([(f.x, f.y, f.z) for f in (stance.left, stance.right)])
        path, msg = plan_body_path(
            self.terrain, body_start, body_goal, p.planner, replace(p.body, time_budget=min(p.body.time_budget, max(0.0, deadline - clock()))), clock, region, self.terrain.body_clear(field)
        )
        if path is not None:
            self.body_paths.append(path)
            now = clock()
            guided_deadline = now + p.guided_share * max(0.0, deadline - now)
            res = footstep_search(self.checker, stance, spec, guided_heuristic(path, spec, self.model, sp, field), sp, guided_deadline, sides, corridor=True, rejections=rej, clock=clock, field=field)
            if res.status == "solved":
                return res, f"{msg}; steps laid along it ({res.effort()})"
            msg = f"{msg}; steps could not be laid in its corridor ({res.message})"
        res = footstep_search(self.checker, stance, spec, lattice_h, sp, deadline, sides, rejections=rej, clock=clock, field=field)
        return res, f"{msg}; lattice search fallback ({res.effort()})"

    def _step(self, side: str, placed: np.ndarray, stance: np.ndarray, h: float, swing_rise: float) -> Step:
        x, y, z, yaw = placed.tolist()
        sx, sy, sz, syaw = stance.tolist()
        c, s = math.cos(syaw), math.sin(syaw)  # `world_to_frame_xy` and `relative_yaw` in Python floats
        rel = StanceRelative(c * (x - sx) + s * (y - sy), -s * (x - sx) + c * (y - sy), z - sz, (yaw - syaw + math.pi) % (2.0 * math.pi) - math.pi)
        return Step(side, x, y, z, yaw, rel, float(h), self.model.duration(swing_rise))  # type: ignore[arg-type]


def _body_of(stance: Stance) -> Pose2:
    """Pelvis pose over a stance: the feet's midpoint, their mean heading."""
    lf, rf = stance.left, stance.right
    yaw = float(np.arctan2(np.sin(lf.yaw) + np.sin(rf.yaw), np.cos(lf.yaw) + np.cos(rf.yaw)))
    return (0.5 * (lf.x + rf.x), 0.5 * (lf.y + rf.y), yaw)


def verify_plan(plan: FootstepPlan, checker: StepChecker) -> list[str]:
    """Re-check every step of a plan against its stance foot with the step model, the filter and
    the swing check; the problems found (empty when every foothold is valid)."""
    problems = []
    feet = {"left": plan.start.left, "right": plan.start.right}
    for i, st in enumerate(plan.steps):
        other = "right" if st.side == "left" else "left"
        s, f = feet[other], feet[st.side]
        chk = checker.check(np.array([s.x, s.y, s.z, s.yaw]), np.array([f.x, f.y, f.z, f.yaw]), side_sign(st.side), np.array([st.x]), np.array([st.y]), np.array([st.yaw]))
        if not chk.accepted[0]:
            problems.append(f"step {i} ({st.side} to {st.x:.3f}, {st.y:.3f}): {', '.join(reason_names(int(chk.reasons[0])))}")
        elif abs(float(chk.z[0]) - st.z) > 1e-9:
            problems.append(f"step {i}: z {st.z:.4f} differs from the map's {float(chk.z[0]):.4f}")
        elif st.swing_height + 1e-9 < float(chk.swing_height[0]):
            problems.append(f"step {i}: swing height {st.swing_height:.3f} below the needed {float(chk.swing_height[0]):.3f}")
        feet[st.side] = st.pose
    return problems
