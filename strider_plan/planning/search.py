"""Best-first footstep search over a lattice of step candidates: the engine of both planners.

A node is a stance (both feet) plus the side that swings next. Expanding a node
(`planning.expansion`) ranks every lattice candidate of the swing foot (forward × lateral × yaw
offsets in the stance-foot frame, inside the step model, plus the goal's foothold for that side
when present) by the cost known before the filter (step cost without dz, heuristic, toe cost),
runs the step model and the filter's batch path on chunks in that order, runs the
swing-clearance check on the accepted ones best first (in growing batches while some fail)
until `keep_per_expansion` survive, and pushes them.

* A* lattice planner (IHMC / ViGIR style): heuristic = a lower bound on the remaining steps from
  the feet's distances to their goal footholds plus the height change still to pay, weighted
  (`astar_weight`) for speed.
* OMPL-guided step laying: heuristic = remaining arc length along OMPL's body path, weighted
  greedily (`guided_weight`), with a penalty on the feet's deviation from their lanes (± w/2
  beside the path, across its walking direction) and from that direction, and candidates
  confined to a corridor around it. Where the corridor is easy the search is nearly greedy
  (≈ one expansion per step); where it is tight it backtracks locally.

In both, a plateau (`SearchParams.plateau` expansions without a node nearer the goal: the
hairpin round a wall's end, the U-turn out of a dead end) multiplies the heuristic's weight
(`_Inflation`), so the search turns greedier where it would otherwise flood node by node.

Both share the step model, filter, swing check and cost, including the comfort cost on steps
longer than the step model's `comfort_forward` (`search_params.long_cost`) and the toe cost
(`planning.toe`): a foothold whose toe sits against a rise along its direction of travel costs
extra, since the foot's next swing could not lift off there (the stairs' dead ends).
"""

from __future__ import annotations

import heapq
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from ..frames import wrap_angle
from .cost_to_go import GoalField
from .edt import feature_transform
from .expansion import Candidates, Expansion
from .kernels import goal_distance, goal_distances, guided_terms
from .plan import FootPose, Side, Stance
from .search_params import SearchParams, lattice, long_cost, pre_cost
from .step_model import REASON_NAMES, StepChecker, nan_to_zero

__all__ = ["SearchParams", "lattice", "long_cost", "pre_cost", "GoalSpec", "SearchResult", "footstep_search", "astar_heuristic", "guided_heuristic", "BodyPath"]


@dataclass(frozen=True)
class GoalSpec:
    """Footholds that must hold at the end: both feet (a goal stance) or one (a waypoint)."""

    feet: dict[str, FootPose]

    def matches(self, side: str, x: float, y: float, yaw: float) -> bool:
        g = self.feet.get(side)
        return g is not None and abs(g.x - x) < 1e-9 and abs(g.y - y) < 1e-9 and abs(g.yaw - yaw) < 1e-9


class Heuristic(Protocol):
    def __call__(self, side: str, cand: Candidates, other: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(h, extra cost) for candidates `cand` (`expansion.Candidates`) of `side` placed beside the other foot `other` (x, y, z, yaw)."""
        ...


@dataclass
class SearchResult:
    """A search's outcome: the steps to the goal (solved), or on `timeout` the steps to the node
    the heuristic put nearest the goal (the best plan so far, possibly none)."""

    status: str  # solved / no_plan / timeout
    nodes: list[tuple[str, np.ndarray, np.ndarray, float]]  # (side, placed pose, stance pose, swing h)
    rejections: dict[str, int]
    expansions: int
    message: str = ""
    final: Stance | None = None
    #: Path cost g of the last node (the search's own cost, comparable between searches of one goal).
    cost: float = 0.0
    #: The factor the plateaus raised the heuristic's weight by (`_Inflation`; 1: never).
    inflation: float = 1.0

    def effort(self) -> str:
        """The search's work in words: its expansions, and the weight its plateaus reached."""
        grown = f", heuristic weight x{self.inflation:g} after plateaus" if self.inflation != 1.0 else ""
        return f"{self.expansions} expansions{grown}"


@dataclass(slots=True)
class _Node:
    left: np.ndarray
    right: np.ndarray
    next_side: str
    parent: int
    g: float
    placed: str | None = None
    swing_h: float = 0.0
    #: The heuristic's raw value (before the plateau inflation `_Inflation`).
    h: float = 0.0

    def foot(self, side: str) -> np.ndarray:
        return self.left if side == "left" else self.right


def _close(foot: np.ndarray, g: FootPose) -> bool:
    """`np.allclose(foot[[0, 1, 3]], [g.x, g.y, g.yaw], atol=1e-9)` in Python floats (the same
    test, |a − b| ≤ atol + rtol·|b| with numpy's rtol 1e-5, without numpy's per-call cost)."""
    x, y, _, yaw = foot.tolist()
    return abs(x - g.x) <= 1e-9 + 1e-5 * abs(g.x) and abs(y - g.y) <= 1e-9 + 1e-5 * abs(g.y) and abs(yaw - g.yaw) <= 1e-9 + 1e-5 * abs(g.yaw)


def _other(side: str) -> str:
    return "right" if side == "left" else "left"


def footstep_search(
    checker: StepChecker,
    start: Stance,
    goal: GoalSpec,
    heuristic: Heuristic,
    params: SearchParams,
    deadline: float,
    first_sides: tuple[Side, ...] = ("left", "right"),
    corridor: bool = False,
    rejections: dict[str, int] | None = None,
    clock: Callable[[], float] = time.perf_counter,
    field: GoalField | None = None,
) -> SearchResult:
    """Best-first search from `start` until `goal` holds; `deadline` is a time on `clock`. Each
    node is expanded by `expansion.Expansion` (all its candidates in a few vectorised calls).
    With the goal's cost-to-go `field`, candidates whose swing would cross an obstacle (a wall)
    are evaluated after all others (`GoalField.crossing`). On a plateau (`SearchParams.plateau`)
    the heuristic's weight grows (`_Inflation`)."""

    exp = Expansion(checker, params, field)
    inflation = _Inflation(heuristic, params)
    rej = rejections if rejections is not None else {}
    for name in REASON_NAMES.values():
        rej.setdefault(name, 0)
    s0l = np.array([start.left.x, start.left.y, start.left.z, start.left.yaw])
    s0r = np.array([start.right.x, start.right.y, start.right.z, start.right.yaw])
    nodes: list[_Node] = []
    open_: list[tuple[float, int, int]] = []
    best_g: dict[tuple, float] = {}
    counter = 0
    for side in first_sides:
        nodes.append(_Node(s0l, s0r, side, -1, 0.0))
        heapq.heappush(open_, (0.0, counter, len(nodes) - 1))
        counter += 1

    def at_goal(n: _Node) -> bool:
        return all(_close(n.foot(s), g) for s, g in goal.feet.items())

    if at_goal(nodes[0]):
        return SearchResult("solved", [], rej, 0, final=start)
    expansions = 0
    best_h, best_i = np.inf, 0  # the node nearest the goal by the heuristic: the timeout's partial plan
    best_at = 0  # the expansion that found it (the plateau's start)
    cell_size = np.array([params.dedupe_xy, params.dedupe_xy, params.dedupe_yaw])
    while open_:
        if clock() > deadline or expansions >= params.max_expansions:
            part = _reconstruct(nodes, best_i, rej, expansions, inflation.factor)
            part.status, part.message = "timeout", f"search stopped after {expansions} expansions (best partial plan: {len(part.nodes)} steps)"
            return part
        if inflation.grow_if_stalled(expansions - best_at):
            open_ = inflation.rekey(open_, nodes)
            best_at = expansions
        _, _, ni = heapq.heappop(open_)
        node = nodes[ni]
        expansions += 1
        side = node.next_side
        ch = exp.expand(side, node.foot(_other(side)), node.foot(side), node.g, goal.feet.get(side), inflation, rej)
        if ch is None:
            continue
        idx = ch.idx
        poses = np.empty((idx.size, 4))
        poses[:, 0], poses[:, 1], poses[:, 2], poses[:, 3] = ch.cand.x[idx], ch.cand.y[idx], ch.z, ch.cand.yaw[idx]
        cells = np.rint(poses[:, [0, 1, 3]] / cell_size).astype(np.int64).tolist()
        gs = (node.g + ch.cost).tolist()
        hs = ch.h.tolist()
        raw = (ch.h / inflation.factor).tolist()
        rows, swing_h = idx.tolist(), ch.swing_h.tolist()
        nxt = _other(side)
        for k, i in enumerate(rows):
            placed = poses[k]
            g = gs[k]
            left, right = (placed, node.right) if side == "left" else (node.left, placed)
            # A child that completes the goal ends the search before any duplicate pruning: the
            # keys name the placed foot only, so an earlier placement on this goal foothold with
            # the other foot elsewhere (lower g) would otherwise prune the one finishing move.
            # With the comfort cost that end-game stalled A* on 15 % of the bench suite.
            if i == ch.goal_row:
                child = _Node(left, right, nxt, ni, g, side, swing_h[k])
                if at_goal(child):
                    nodes.append(child)
                    return _reconstruct(nodes, len(nodes) - 1, rej, expansions, inflation.factor)
            # The exact goal foothold has a key of its own: in a shared grid cell a lattice foot
            # a millimetre off the goal would otherwise prune it, and the goal could never hold.
            key = (side, "goal") if i == ch.goal_row else (side, *cells[k])
            if best_g.get(key, math.inf) <= g:
                continue
            best_g[key] = g
            nodes.append(_Node(left, right, nxt, ni, g, side, swing_h[k], raw[k]))
            heapq.heappush(open_, (g + hs[k], counter, len(nodes) - 1))
            if raw[k] < best_h:
                best_h, best_i, best_at = raw[k], len(nodes) - 1, expansions
            counter += 1
    return SearchResult("no_plan", [], rej, expansions, f"search exhausted after {expansions} expansions", inflation=inflation.factor)


class _Inflation:
    """The heuristic times a weight that grows on plateaus: once `SearchParams.plateau`
    expansions pass without a node nearer the goal (by the raw heuristic), the weight is
    multiplied by `plateau_growth` (up to `plateau_max`) and the open list is re-keyed. Where
    the search advances (about one expansion a step) nothing changes; where it floods (the
    hairpin round a wall's end, a U-turn out of a dead end, the end game on a yawed goal) it
    turns greedier there and from there on (dynamic weighting, as in weighted A*)."""

    def __init__(self, heuristic: Heuristic, params: SearchParams) -> None:
        self.heuristic, self.params = heuristic, params
        self.factor = 1.0

    def __call__(self, side: str, cand: Candidates, other: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        h, extra = self.heuristic(side, cand, other)
        return (h if self.factor == 1.0 else h * self.factor), extra

    def grow_if_stalled(self, since_best: int) -> bool:
        """Grow the weight when `since_best` expansions without progress call for it; whether it grew."""
        p = self.params
        if not p.plateau or since_best < p.plateau or self.factor * p.plateau_growth > p.plateau_max + 1e-9:
            return False
        self.factor *= p.plateau_growth
        return True

    def rekey(self, open_: list[tuple[float, int, int]], nodes: list[_Node]) -> list[tuple[float, int, int]]:
        """The open list keyed by g + factor · h."""
        out = [(nodes[i].g + self.factor * nodes[i].h, c, i) for _, c, i in open_]
        heapq.heapify(out)
        return out


def _reconstruct(nodes: list[_Node], i: int, rej: dict[str, int], expansions: int, inflation: float) -> SearchResult:
    chain = []
    final = nodes[i]
    while i >= 0 and nodes[i].placed is not None:
        n = nodes[i]
        chain.append((n.placed, n.foot(n.placed), n.foot(_other(n.placed)), n.swing_h))
        i = n.parent
    chain.reverse()
    fp = lambda a: FootPose(*(float(v) for v in a))  # noqa: E731
    return SearchResult("solved", chain, rej, expansions, final=Stance(fp(final.left), fp(final.right)), cost=final.g, inflation=inflation)


# ---------------------------------------------------------------------------- heuristics


def heading_cost(dyaw: np.ndarray, params: SearchParams) -> np.ndarray:
    """Penalty on a foot's yaw away from the heading it should face (path heading or goal yaw)."""
    return _heading_cost_abs(np.abs(wrap_angle(dyaw)), params)


def _heading_cost_abs(d: np.ndarray, params: SearchParams) -> np.ndarray:
    """`heading_cost` of the wrapped angles' magnitudes `d`."""
    return params.w_heading * d + params.w_heading_sq * d * d


def _wrap(a: float) -> float:
    """`frames.wrap_angle` of one Python float (the same arithmetic, without numpy's per-call cost)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def astar_heuristic(goal: GoalSpec, model: object, params: SearchParams, height: Callable[[np.ndarray, np.ndarray], np.ndarray] | None = None, field: GoalField | None = None) -> Heuristic:
    """Remaining steps ≥ (sum of each foot's distance to its goal foothold) / (2 · max_forward):
    a walking step moves one foot at most one stride, 2 · max_forward. With `height` (the map's
    conservative lookup), also the height cost still to pay, w_height · |goal z − z| per foot:
    each step pays w_height per metre its foot rises or drops. Both are lower bounds (up to the
    conservative map's edge minimum), inflated by `astar_weight`.

    With `field` (the goal's `cost_to_go.GoalField`) a foot's distance is its walking distance
    round walls and out of dead ends (never less than the straight line); where that walk is a
    detour (the goal out of sight) the feet should face the way it goes, not the goal yaw, and
    the steps still needed to turn them that way (`turn_bound`) count; feet near a wall pay
    `wall_cost`."""
    bound = _StepsBound(goal, model, params, height, field)
    blend = params.heading_blend

    def h(side: str, cand: Candidates, other: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        x, y, yaw = cand.x, cand.y, cand.yaw
        ci = cand.field_cell if field is not None else None
        ox, oy = float(other[0]), float(other[1])
        co = field.cell_of(ox, oy) if field is not None else None
        hv = bound(side, x, y, other, ci, co, cand.z)
        g = goal.feet.get(side)
        go = goal.feet.get(_other(side))
        ref = g if g is not None else go
        if ref is None:
            return hv, np.zeros(x.shape)
        if field is None:
            return hv, heading_cost(yaw - ref.yaw, params)
        err = yaw - facing(x, y, ref, ci)
        hv = hv + turn_bound(err, float(other[3]) - facing_one(ox, oy, ref, co), model, params, params.astar_weight)  # type: ignore[arg-type]
        extra = heading_cost(err, params)
        return hv, (extra + wall_cost(field, ci, params) if field.has_obstacles else extra)  # type: ignore[arg-type]  (without obstacles it is 0)

    def facing(x: np.ndarray, y: np.ndarray, ref: FootPose, ci: np.ndarray) -> np.ndarray:
        """The yaw feet at (x, y) (field cells `ci`) should face: the goal's, or the walk's where it is a detour."""
        walk, way = field.dist[ci], field.direction[ci]  # type: ignore[union-attr]
        eucl = np.hypot(x - ref.x, y - ref.y)
        detour = np.isfinite(walk) & np.isfinite(way) & (walk > params.detour_ratio * eucl + 2.0 * field.walk.res) & (eucl > blend)  # type: ignore[union-attr]
        return np.where(detour, way, ref.yaw)

    def facing_one(x: float, y: float, ref: FootPose, c: int) -> float:
        """`facing` of one foot at (x, y) in field cell `c`, in Python floats."""
        walk, way = float(field.dist[c]), float(field.direction[c])  # type: ignore[union-attr]
        eucl = float(np.hypot(x - ref.x, y - ref.y))
        detour = math.isfinite(walk) and math.isfinite(way) and walk > params.detour_ratio * eucl + 2.0 * field.walk.res and eucl > blend  # type: ignore[union-attr]
        return way if detour else ref.yaw

    return h


def wall_cost(field: GoalField | None, cells: np.ndarray, params: SearchParams) -> np.ndarray:
    """w_wall per metre that feet in the field's `cells` come closer than wall_margin to an
    obstacle of the goal's cost-to-go field (zero without a field)."""
    if field is None or not params.w_wall:
        return np.zeros(np.shape(cells))
    return params.w_wall * np.maximum(0.0, params.wall_margin - field.obstacle_distance_flat[cells])


def turn_bound(err: np.ndarray, err_other: float, model: object, params: SearchParams, weight: float) -> np.ndarray:
    """Steps still needed to turn both feet by their yaw errors (rad) beyond `turn_tolerance`
    each, times w_step and `weight`: a step turns its foot at most max_yaw past the stance foot,
    so the two errors together fall by at most 2 · max_yaw a step. Without it a search that
    must turn round (out of a dead end) sees no progress for the eight steps of a half turn."""
    return _turn_bound_abs(np.abs(wrap_angle(err)), err_other, model, params, weight)


def _turn_bound_abs(abs_err: np.ndarray, err_other: float, model: object, params: SearchParams, weight: float) -> np.ndarray:
    """`turn_bound` of the wrapped errors' magnitudes `abs_err` (the other foot's `err_other` as given)."""
    tol = params.turn_tolerance
    e = np.maximum(abs_err - tol, 0.0) + max(abs(_wrap(err_other)) - tol, 0.0)
    return weight * params.w_step * e / (2.0 * model.max_yaw)  # type: ignore[attr-defined]


class _StepsBound:
    """`astar_heuristic`'s h without its heading term (see there): `bound(side, x, y, other, cells
    of (x, y), cell of other, map heights of (x, y))` with the cells from `field.cells` and
    `field.cell_of` (None without a field) and the heights from `height` (None: read them). A
    foot's distance is `kernels.goal_distance`: the walk where the goal field's walk is a detour,
    the straight line where the grid's walk is within its own error of it (so open ground plans
    exactly as without the field)."""

    def __init__(self, goal: GoalSpec, model: object, params: SearchParams, height: Callable[[np.ndarray, np.ndarray], np.ndarray] | None, field: GoalField | None = None) -> None:
        stride = 2.0 * model.max_forward  # type: ignore[attr-defined]
        self.goal, self.height, self.field = goal, height, field
        self.scale = params.astar_weight * params.w_step / stride
        self.scale_z = params.astar_weight * params.w_height
        #: `kernels.goal_distance`'s field arguments after the goal's x and y.
        self.walk_args = (field is not None, field.dist if field is not None else _NO_WALK, params.cut_off_distance, params.detour_ratio, 2.0 * field.walk.res if field is not None else 0.0)

    def distances(self, x: np.ndarray, y: np.ndarray, g: FootPose, ci: np.ndarray | None) -> np.ndarray:
        """`kernels.goal_distance` of feet (x, y) in field cells `ci` to goal foothold `g`."""
        use, walk, cut, ratio, res2 = self.walk_args
        return goal_distances(x, y, g.x, g.y, _NO_CELLS if ci is None else ci, walk, use and ci is not None, cut, ratio, res2)

    def distance(self, x: float, y: float, g: FootPose, c: int | None) -> float:
        """`kernels.goal_distance` of one foot (field cell `c`)."""
        use, walk, cut, ratio, res2 = self.walk_args
        return goal_distance(x, y, g.x, g.y, use and c is not None, float(walk[c]) if use and c is not None else 0.0, cut, ratio, res2)

    def __call__(self, side: str, x: np.ndarray, y: np.ndarray, other: np.ndarray, ci: np.ndarray | None = None, co: int | None = None, z: np.ndarray | None = None) -> np.ndarray:
        field, height = self.field, self.height
        if field is not None and ci is None:
            ci, co = field.cells(x, y), field.cell_of(float(other[0]), float(other[1]))
        g = self.goal.feet.get(side)
        d = self.distances(x, y, g, ci) if g is not None else np.zeros(x.shape)
        go = self.goal.feet.get(_other(side))
        if go is not None:
            d = d + self.distance(float(other[0]), float(other[1]), go, co)
        hv = self.scale * d
        if height is not None:
            if g is not None:
                hv = hv + self.scale_z * nan_to_zero(np.abs(g.z - (height(x, y) if z is None else z)))
            if go is not None:
                hv = hv + self.scale_z * abs(go.z - float(other[2]))
        return hv


def _field_cells(cand: Candidates, field: GoalField | None) -> np.ndarray:
    """The candidates' cells of `field` (empty without one)."""
    if field is None:
        return _NO_CELLS
    return cand.field_cell if cand.field_cell is not None else field.cells(cand.x, cand.y)


#: Empty stand-ins for `kernels.goal_distances`' field arguments without a field.
_NO_WALK = np.zeros(0)
_NO_CELLS = np.zeros(0, np.int64)


@dataclass
class BodyPath:
    """A dense polyline of pelvis poses (x, y, yaw) with cumulative arc length."""

    xy: np.ndarray  # (P, 2)
    yaw: np.ndarray  # (P,)
    s: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        seg = np.hypot(*np.diff(self.xy, axis=0).T) if len(self.xy) > 1 else np.zeros(0)
        self.s = np.concatenate([[0.0], np.cumsum(seg)])

    @property
    def length(self) -> float:
        return float(self.s[-1])

    def heading(self, blend: float) -> np.ndarray:
        """Walking direction at each point (P,), unwrapped: the polyline's tangent, turning
        linearly into the final pose's yaw over the last `blend` metres. OMPL's own yaw is only
        a state the body validity accepted (in an open area any yaw is), not where it walks."""
        if len(self.xy) < 2 or self.length < 1e-9:
            return self.yaw.copy()
        d = np.diff(self.xy, axis=0)
        seg = np.arctan2(d[:, 1], d[:, 0])
        tang = np.unwrap(np.concatenate([seg[:1], seg]))
        end = self.yaw[-1] + 2 * np.pi * np.round((tang[-1] - self.yaw[-1]) / (2 * np.pi))
        w = np.clip((self.s - (self.length - blend)) / max(blend, 1e-9), 0.0, 1.0)
        return (1 - w) * tang + w * end


class LaneField:
    """Progress along a lane (a polyline) and distance from it, tabulated on a grid around the
    lane by one Euclidean distance transform (`edt.feature_transform`), so a candidate's lookup
    is a gather."""

    def __init__(self, xy: np.ndarray, s: np.ndarray, margin: float, resolution: float = 0.02, like: LaneField | None = None) -> None:
        """`like`: another lane of the same path; where both rasterize to the same seed cells and
        sample numbers (the two lanes of a straight path, each on its own grid), its transform is
        reused: the same input gives the same output."""
        length = float(s[-1])
        n = max(2, int(np.ceil(length / (0.5 * resolution))) + 1)
        q = np.linspace(0.0, length, n)
        pts = np.stack([np.interp(q, s, xy[:, 0]), np.interp(q, s, xy[:, 1])], axis=1)
        self.res = resolution
        self.lo = pts.min(axis=0) - margin
        shape = (np.ceil((pts.max(axis=0) + margin - self.lo) / resolution).astype(int) + 1)[::-1]  # (ny, nx)
        ij = np.floor((pts - self.lo) / resolution).astype(int)
        seed = np.zeros(shape, bool)
        index = np.zeros(shape, np.int64)
        seed[ij[:, 1], ij[:, 0]] = True
        index[ij[:, 1], ij[:, 0]] = np.arange(n)
        self._seed, self._index = seed, index
        if like is not None and like.res == resolution and np.array_equal(like._seed, seed) and np.array_equal(like._index, index):
            self._nearest, self.dist = like._nearest, like.dist
        else:
            dist, nj, ni = feature_transform(seed)
            nearest = index[nj, ni].ravel()
            #: Each cell's nearest lane sample (flattened, `lookup`'s cells: the trailing entry outside the grid is cell 0's).
            self._nearest = np.append(nearest, nearest[0])
            self.dist = dist * resolution
        self.shape = shape
        self._lo = (float(self.lo[0]), float(self.lo[1]))
        self.q = q
        self._progress_flat = self.along(q)
        self._dist_flat = np.append(self.dist.ravel(), np.inf)  # outside the grid: +inf

    def lookup(self, x: np.ndarray, y: np.ndarray, with_cell: bool = False) -> tuple[np.ndarray, ...]:
        """(progress, deviation) per point; deviation +inf outside the tabulated area. With
        `with_cell`, also each point's index into `along`'s tables (the trailing entry outside the
        grid, whose progress is that of cell 0)."""
        ny, nx = self.shape
        i = np.floor((x - self.lo[0]) / self.res).astype(np.int64)
        j = np.floor((y - self.lo[1]) / self.res).astype(np.int64)
        # A negative index reads as a huge unsigned one: two comparisons test both bounds.
        cell = np.where((i.view(np.uint64) < nx) & (j.view(np.uint64) < ny), j * nx + i, ny * nx)
        prog, dist = self._progress_flat[cell], self._dist_flat[cell]
        return (prog, dist, cell) if with_cell else (prog, dist)

    def lookup_one(self, x: float, y: float) -> tuple[float, float, int]:
        """`lookup(..., with_cell=True)` of one point, in Python floats (the same arithmetic)."""
        ny, nx = self.shape
        i = math.floor((x - self._lo[0]) / self.res)
        j = math.floor((y - self._lo[1]) / self.res)
        cell = j * nx + i if 0 <= i < nx and 0 <= j < ny else ny * nx
        return float(self._progress_flat[cell]), float(self._dist_flat[cell]), cell

    def along(self, values: np.ndarray) -> np.ndarray:
        """`values` at the lane's samples (progress `q`) read at each of `lookup`'s cells: the value
        of the cell's nearest sample."""
        return values[self._nearest]


def guided_heuristic(path: BodyPath, goal: GoalSpec, model: object, params: SearchParams, field: GoalField | None = None) -> Heuristic:
    """Greedy progress along the body path plus penalties on a foot's deviation from its lane and
    from the path's heading there; corridor via +inf."""
    stride = 2.0 * model.max_forward  # type: ignore[attr-defined]
    w2 = 0.5 * model.nominal_width  # type: ignore[attr-defined]
    scale = params.guided_weight * params.w_step / stride
    heading_at = path.heading(params.heading_blend) if params.lane_heading == "tangent" else path.yaw
    nl = np.stack([-np.sin(heading_at), np.cos(heading_at)], axis=1)  # left normal at each path point
    left = LaneField(path.xy + w2 * nl, path.s, params.corridor_halfwidth + 0.05)
    lanes = {"left": left, "right": LaneField(path.xy + -1.0 * w2 * nl, path.s, params.corridor_halfwidth + 0.05, like=left)}
    length = path.length
    astar = _StepsBound(goal, model, SearchParams(astar_weight=1.0, w_step=params.w_step), None, field)

    # The lane's heading at each of its cells' progress, once per search (the same values as
    # interpolating at a candidate's progress, without a search of the path per candidate).
    heads = {side: lane.along(np.interp(lane.q, path.s, heading_at)) for side, lane in lanes.items()}
    # `kernels.guided_terms`' per-search arguments: each lane's grid and tables, the goal field's
    # walk, the turn bound's and the extra cost's weights.
    lane_args = {side: (*lane._lo, lane.res, lane.shape[1], lane.shape[0], lane._progress_flat, lane._dist_flat, heads[side]) for side, lane in lanes.items()}
    use_walk, walk, cut_off, ratio, res2 = astar.walk_args
    turn = (params.turn_tolerance, params.guided_weight * params.w_step, 2.0 * model.max_yaw)  # type: ignore[attr-defined]
    with_wall = field is not None and field.has_obstacles and bool(params.w_wall)  # (without obstacles the wall cost is 0)
    wall = (with_wall, field.obstacle_distance_flat if with_wall else _NO_WALK, params.w_wall, params.wall_margin)  # type: ignore[union-attr]

    def h(side: str, cand: Candidates, other: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        ox, oy = float(other[0]), float(other[1])
        prog_o, dev_o, cell_o = lanes[_other(side)].lookup_one(ox, oy)  # the other foot: its remaining path and heading
        rem_o = (length - prog_o) + min(dev_o, 1e3)
        g, go = goal.feet.get(side), goal.feet.get(_other(side))
        d_other = astar.distance(ox, oy, go, field.cell_of(ox, oy) if field is not None else None) if go is not None else 0.0
        turn_other = max(abs(_wrap(float(other[3]) - float(heads[_other(side)][cell_o]))) - turn[0], 0.0)
        return guided_terms(
            cand.x, cand.y, cand.yaw, _field_cells(cand, field),
            *lane_args[side],
            g is not None, g.x if g is not None else 0.0, g.y if g is not None else 0.0, use_walk, walk, cut_off, ratio, res2, go is not None, d_other, astar.scale,
            length, scale, rem_o, turn[0], turn_other, turn[1], turn[2],
            params.w_lane, params.w_heading, params.w_heading_sq, *wall, params.corridor_halfwidth,
        )  # fmt: skip

    return h


HeuristicFactory = Callable[[GoalSpec], Heuristic]
