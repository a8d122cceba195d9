"""One node's expansion: every lattice candidate of the swing foot through ranking, the step
model, the filter's batch path, the swing check and the cost, in a few vectorised calls.

Per search (`Expansion`, once; the lattice tables cached per checker and search parameters): the lattice of candidate offsets in the stance-foot frame
(`search_params.lattice`), their cost known before the filter (`search_params.pre_cost`) and their filter
patch geometry (`FootholdFilter.patch_offsets`: eq. 1's envelope and eq. 2's offsets depend only
on the yaw change, which the lattice fixes), the map's `step_model.FlatArea` and, with a goal
field, the cost-to-go cell of every map cell.

Per node (`Expansion.expand`):

1. the candidates in the world (one rotation of the lattice) plus the goal's foothold for the
   swing side when it is within reach; the map cell and conservative height of each (one
   gather), which the heuristic, the toe cost and the step model's reach test all read;
2. the rank f = g + pre-filter cost + heuristic (+ the toe cost on the best `toe_candidates`,
   + `cross_penalty` where the swing would cross a wall of the goal field, only when a wall is
   within a step of the stance foot); the sort and the step model's reach test (its verdict
   needs only the map height, `StepChecker.reach_screen`) run on the best candidates first and
   on the rest only when step 3 asks for them (`_BestFirst`);
3. the filter's batch path (`FootholdFilter.evaluate_rows`) on the in-reach candidates in rank
   order, in chunks that double, and the swing check (`StepChecker.swing_heights`) on the
   accepted ones best first, in batches that grow while some fail, until `keep_per_expansion`
   survive; the step cost is the pre-filter cost plus the height change.

Where the stance foot stands on a `FlatArea` cell, steps 2-3 skip the toe cost, the filter and
the swing check: there they accept every in-reach candidate at the base clearance (exactly, see
`FlatArea`). A candidate the expansion keeps has passed every check `StepChecker.check` runs.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..footholds import kernels as _filter_kernels  # noqa: F401  (compiled and warmed with the planner: `FootholdFilter.evaluate_rows`)
from ..frames import wrap_angle
from .cost_to_go import GoalField
from .kernels import best_first, lattice_reach, place_candidates, travel_directions
from .plan import FootPose
from .search_params import lattice, pre_cost
from .step_model import LevelPatches, StepChecker, nan_to_zero, side_sign


@dataclass
class Candidates:
    """One node's candidate footholds of the swing foot (world, 1-D arrays of one length)."""

    x: np.ndarray
    y: np.ndarray
    yaw: np.ndarray
    #: Conservative map height H(x, y) (NaN off the map) and the map cell (`HeightMap.flat_index`).
    z: np.ndarray
    cell: np.ndarray
    #: Cell of the goal's cost-to-go field (`GoalField.cells`; None without a field).
    field_cell: np.ndarray | None = None


@dataclass
class Children:
    """The candidates an expansion keeps (rows of its `Candidates`), best by f first."""

    cand: Candidates
    idx: np.ndarray
    cost: np.ndarray  # step cost + heuristic extra + swing cost: g(child) − g(node)
    z: np.ndarray
    swing_h: np.ndarray
    h: np.ndarray
    #: Index of the goal's foothold in `cand` (−1: not a candidate this time).
    goal_row: int


class Expansion:
    """The per-search tables and the per-node expansion (see the module docstring)."""

    def __init__(self, checker: StepChecker, params: object, field: GoalField | None = None) -> None:
        self.checker, self.params, self.field = checker, params, field
        model = self.model = checker.model
        t = _lattice_tables(checker, params)
        self.ldx, self.ldy, self.ldyaw, self.pre, self.patch, self.level = t.dx, t.dy, t.dyaw, t.pre, t.patch, t.level
        self._dy = {1.0: t.dy, -1.0: -t.dy}
        self._reach = t.reach
        self.toe = checker.toe_rise(params.toe_ahead) if params.w_toe else None  # type: ignore[attr-defined]
        self.flat = checker.flat_area(params.toe_ahead, params.toe_tolerance) if params.w_toe else checker.flat_area((), np.inf)  # type: ignore[attr-defined]
        hm = checker.hm
        self.hm = hm
        self.map_field = field.map_cells(hm) if field is not None else None
        #: `kernels.place_candidates`' map arguments: the map's grid, heights and goal-field cells.
        self._map_args = (
            float(hm.origin[0]),
            float(hm.origin[1]),
            1.0 / hm.resolution,
            hm.shape[1],
            hm.shape[0],
            hm._flat,
            np.zeros(0, np.int64) if self.map_field is None else self.map_field,
            self.map_field is not None,
        )
        #: A wall farther than this from the stance foot (m) meets no candidate's swing line
        #: (`GoalField.crossing`: its points lie within the reach of the stance foot, `near` of them).
        self.cross_far = model.reach + GoalField.CROSSING_NEAR + np.sqrt(2.0) * (field.walk.res if field is not None else 0.0)

    def candidates(self, side: str, stance: np.ndarray, goal_foot: FootPose | None) -> tuple[Candidates, tuple[np.ndarray, np.ndarray, np.ndarray], np.ndarray, int]:
        """The node's candidates, their (dx, dy, dyaw) in the stance-foot frame, their pre-filter
        cost and the goal foothold's row (−1 when it is out of reach)."""
        sign = side_sign(side)
        sx, sy, syaw = float(stance[0]), float(stance[1]), float(stance[3])
        c, s = np.cos(syaw), np.sin(syaw)
        dy = self._dy[sign]
        offsets = (self.ldx, dy, self.ldyaw)
        pre = self.pre
        goal_row = -1
        gx = gy = gyaw = 0.0
        if goal_foot is not None and np.hypot(goal_foot.x - sx, goal_foot.y - sy) <= self.model.reach + 1e-9:
            goal_row = self.ldx.size
            gx, gy, gyaw = goal_foot.x, goal_foot.y, goal_foot.yaw
            gdx, gdy = gx - sx, gy - sy
            rx, ry, ryaw = c * gdx + s * gdy, -s * gdx + c * gdy, float(wrap_angle(gyaw - syaw))
            offsets = (np.append(self.ldx, rx), np.append(dy, ry), np.append(self.ldyaw, ryaw))
            pre = np.append(pre, pre_cost(rx, sign * ry, ryaw, self.model, self.params))
        x, y, yaw, cell, z, field_cell = place_candidates(sx, sy, syaw, c, s, self.ldx, dy, self.ldyaw, goal_row >= 0, gx, gy, gyaw, *self._map_args)
        return Candidates(x, y, yaw, z, cell, field_cell if self.map_field is not None else None), offsets, pre, goal_row

    def expand(self, side: str, stance: np.ndarray, swing_from: np.ndarray, g: float, goal_foot: FootPose | None, heuristic: object, rej: dict[str, int]) -> Children | None:
        """The children of a node (g: its cost) whose `side` foot swings from `swing_from` beside
        the stance foot `stance` (x, y, z, yaw); None when every candidate fails. Rejections are
        counted into `rej` by reason."""
        p, model, checker = self.params, self.model, self.checker
        sign = side_sign(side)
        cand, offsets, pre, goal_row = self.candidates(side, stance, goal_foot)
        x, y, yaw, z_map = cand.x, cand.y, cand.yaw, cand.z
        h_all, extra_all = heuristic(side, cand, stance)  # type: ignore[operator]
        f_est = g + pre + extra_all + h_all
        flat = self.flat.covers(stance, swing_from)
        field = self.field
        if field is not None and field.has_obstacles and not flat and field.obstacle_distance_flat[self.map_field[self.flat.cell(float(stance[0]), float(stance[1]))]] <= self.cross_far:  # type: ignore[index]
            # Swings across a wall last: they nearly all fail the swing check.
            f_est = f_est + np.where(field.crossing(swing_from, x, y), p.cross_penalty, 0.0)  # type: ignore[attr-defined]
        toe_all = None
        if self.toe is not None and not flat:  # the toe cost ranks candidates before the filter, too (`search_params.SearchParams.w_toe`)
            # Priced for the best `toe_candidates` by the rest of f (the others stay behind them).
            near = np.arange(x.size) if x.size <= p.toe_candidates else np.argpartition(f_est, p.toe_candidates)[: p.toe_candidates]  # type: ignore[attr-defined]
            zn = z_map[near]
            if not self.toe.none_rises(cand.cell[near], zn, p.toe_tolerance):  # type: ignore[attr-defined]  (else every toe cost is 0)
                xn, yn, yawn = x[near], y[near], yaw[near]
                travel = travel_directions(xn, yn, yawn, float(swing_from[0]), float(swing_from[1]))
                toe_all = np.zeros(x.size)
                toe_all[near] = toe_near = p.w_toe * self.toe.rise(xn, yn, yawn, zn, travel, p.toe_tolerance)  # type: ignore[attr-defined]
                f_est[near] += toe_near  # f_est is this expansion's own array (elsewhere the toe cost is 0)

        # The step model's reach test needs only the target's map height (`StepChecker.reach_screen`:
        # exactly `check`'s verdict), so candidates out of reach never reach the filter; they are
        # counted with reason "reach" up to where the chunks below stop.
        def screen(o: np.ndarray) -> np.ndarray:
            """Lattice rows by the tables' static parts (`_LatticeReach`), the goal's foothold by the step model."""
            at = (o == goal_row).nonzero()[0] if goal_row >= 0 else _NONE
            ok = self._reach.screen(o if at.size == 0 else np.where(o == goal_row, 0, o), z_map[o], float(stance[2]), swing_from, x, y)
            if at.size:
                g = o[at]
                ok[at] = checker.reach_screen(stance, swing_from, sign, x[g], y[g], yaw[g], z_map[g], offsets=tuple(v[g] for v in offsets))
            return ok

        order = _BestFirst(f_est, screen, goal_row, p.eval_chunk)  # type: ignore[attr-defined]
        if flat:
            got = order.upto(p.keep_per_expansion)  # type: ignore[attr-defined]
            evaluated = got.size
            zs, sw = z_map[got], np.full(got.size, model.swing_clearance)
        else:
            got, zs, sw, evaluated = self._checked(order, cand, stance, swing_from, rej)
        rej["reach"] += order.rejected_before(evaluated)
        if got.size == 0:
            return None
        cost = pre[got] + p.w_height * np.abs(nan_to_zero(zs - float(stance[2]))) + extra_all[got]  # type: ignore[attr-defined]
        if toe_all is not None:
            cost = cost + toe_all[got]
        cost = cost + p.w_swing * (sw - model.swing_clearance)  # type: ignore[attr-defined]
        h = h_all[got]
        keep = np.argsort(cost + h, kind="stable")[: p.keep_per_expansion]  # type: ignore[attr-defined]
        if goal_row >= 0 and goal_row in got and goal_row not in got[keep]:  # the goal foothold is always kept
            keep = np.append(keep, int(np.flatnonzero(got == goal_row)[0]))
        return Children(cand, got[keep], cost[keep], zs[keep], sw[keep], h[keep], goal_row)

    def _checked(self, order: _BestFirst, cand: Candidates, stance: np.ndarray, swing_from: np.ndarray, rej: dict[str, int]) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
        """The first `keep_per_expansion` of the in-reach candidates `order` that the filter and
        the swing check accept: (rows, heights, swing apexes, how many were evaluated)."""
        p, model, checker = self.params, self.model, self.checker
        x, y, yaw = cand.x, cand.y, cand.yaw
        n_lat = self.ldx.size
        syaw, sz = float(stance[3]), float(stance[2])
        want = p.keep_per_expansion  # type: ignore[attr-defined]
        got_i: list[np.ndarray] = []
        got_z: list[np.ndarray] = []
        got_h: list[np.ndarray] = []
        n_got = 0
        c0, chunk = 0, p.eval_chunk  # type: ignore[attr-defined]
        while True:  # chunks double, so a node whose candidates mostly fail costs few filter calls
            sub = order.upto(c0 + chunk)[c0:]
            if sub.size == 0:
                break
            c0, chunk = c0 + sub.size, 2 * chunk
            lattice_only = x.size == n_lat or not (sub == n_lat).any()  # the goal's foothold, when a candidate, is row n_lat
            if lattice_only and self.level.accepts(cand.cell[sub], sz):  # every patch on level ground: all accepted, at their map heights
                ok, zf = np.arange(sub.size), cand.z[sub]
            else:
                if lattice_only:
                    ok_f, reasons, zf = checker.filter.evaluate_rows(x[sub], y[sub], self.patch, sub, syaw, sz)
                else:  # the goal's foothold: its own yaw change (the full filter, one candidate)
                    res = checker.filter.evaluate(x[sub], y[sub], wrap_angle(yaw[sub] - syaw), syaw, sz)
                    ok_f, reasons, zf = res.accepted, res.reasons, res.z
                ok = ok_f.nonzero()[0]
                if ok.size < sub.size:
                    _count(rej, reasons)
                if ok.size:  # the sole check (`StepChecker.sole_clear`): no rise off level ground is hidden under the sole
                    rows = sub[ok]
                    clear = checker.sole_clear(x[rows], y[rows], yaw[rows])
                    if not clear.all():
                        rej["sole_collision"] += int(clear.size - np.count_nonzero(clear))
                        ok = ok[clear]
            batch = first_batch = max(want - n_got, p.swing_first_batch)  # type: ignore[attr-defined]
            while ok.size and n_got < want:
                # The swing check (the dearest part) runs on as many accepted candidates as are
                # still wanted, best first; when some fail it, the next batch is `swing_batch_growth`
                # times larger (one call on many candidates costs little more than on a few). The
                # survivors are the first clear ones in order, whatever the batch sizes.
                take, ok = ok[:batch], ok[batch:]
                # After a batch with failures, more are likely: screen the next by the toe first.
                rows = sub[take]
                swh = checker.swing_heights(swing_from, x[rows], y[rows], zf[take], yaw[rows], screen=batch > first_batch)
                clear = swh <= model.max_swing_height
                ci = clear.nonzero()[0][: want - n_got]
                used = ci[-1] + 1 if n_got + ci.size >= want else take.size
                rej["swing_collision"] += int(used - np.count_nonzero(clear[:used]))
                got_i.append(rows[ci])
                got_z.append(zf[take[ci]])
                got_h.append(swh[ci])
                n_got += ci.size
                batch = max(batch, want) * p.swing_batch_growth  # type: ignore[attr-defined]
            if n_got >= want:
                break
        if not got_i:
            return np.zeros(0, np.int64), np.zeros(0), np.zeros(0), c0
        return np.concatenate(got_i), np.concatenate(got_z), np.concatenate(got_h), c0


#: An empty row list (never written to).
_NONE = np.zeros(0, np.int64)
_NONE.flags.writeable = False


class _BestFirst:
    """The in-reach candidates of an expansion best first by their estimated f: a stable sort of
    every finite f (ties by row), with the goal's foothold (row `goal_row` ≥ 0) moved to the
    front when it is not in the first `first`, screened by reach (`screen`: the verdicts of the
    rows it is given). The sort is lazy: the best ones first (`kernels.best_first`: the `block`
    smallest, with their ties), the rest only when `upto` asks beyond them."""

    def __init__(self, f: np.ndarray, screen: object, goal_row: int, first: int) -> None:
        self.f, self.screen = f, screen
        self.ranked, self._tail = best_first(f, goal_row, first, max(2 * first, 64))  # rows sorted (finite f), best first; the rest
        ok = np.asarray(screen(self.ranked), bool)  # type: ignore[operator]
        self.passed = ok.nonzero()[0]  # positions in `ranked` of the in-reach ones
        self.in_reach = self.ranked[self.passed]

    def _rest(self) -> None:
        """Sort and screen the rows not yet ranked (every f above the ranked ones')."""
        rows, self._tail = self._tail[np.argsort(self.f[self._tail], kind="stable")], self._tail[:0]
        ok = np.asarray(self.screen(rows), bool)  # type: ignore[operator]
        self.passed = np.concatenate([self.passed, self.ranked.size + ok.nonzero()[0]])
        self.in_reach = np.concatenate([self.in_reach, rows[ok]])
        self.ranked = np.concatenate([self.ranked, rows])

    def upto(self, n: int) -> np.ndarray:
        """The first `n` in-reach candidates (fewer when there are no more)."""
        if self.in_reach.size < n and self._tail.size:
            self._rest()
        return self.in_reach[:n]

    def rejected_before(self, evaluated: int) -> int:
        """Candidates screened out by reach ahead of the `evaluated`-th in-reach one (all of them
        when the chunks ran through every in-reach candidate)."""
        if evaluated >= self.upto(evaluated + 1).size:  # every in-reach candidate was evaluated
            return int(self.ranked.size - self.in_reach.size)
        return int(self.passed[evaluated - 1] + 1 - evaluated) if evaluated > 0 else 0


@dataclass(frozen=True)
class _LatticeTables:
    """The per-search tables of `Expansion` that depend only on the step model and the search
    parameters (cached per checker)."""

    dx: np.ndarray
    dy: np.ndarray
    dyaw: np.ndarray
    pre: np.ndarray
    patch: object
    reach: _LatticeReach
    level: LevelPatches


class _LatticeReach:
    """`StepChecker.reach_screen` on lattice rows, with what depends on the row alone computed
    once. The box and ellipse tests of a row (`StepModel.reach_ok` at the target's rise dz, with
    its arithmetic: the forward limit at dz, the rise limits, the ellipse's forward term) pass on
    an interval of rises: every operation in them is monotone in |dz| on each side of 0 (the
    forward limit falls as |dz| grows), and the lattice lies inside the step model at dz = 0
    (`search_params.lattice`). So each row keeps the exact float bounds of that interval, found
    once by bisection over the float64 values with the same arithmetic, and the screen compares
    dz with them; the swing foot's own rise and, for a high swing, its travel are tested per call
    (`swing_rise_ok`'s arithmetic): the same verdicts."""

    def __init__(self, model: object, dx: np.ndarray, dy_side: np.ndarray) -> None:
        self.model = model
        out = np.maximum(dy_side - model.nominal_width, 0.0) / (model.lateral_max - model.nominal_width)  # type: ignore[attr-defined]
        out2 = out**2
        behind = (dx / max(model.max_backward, 1e-9)) ** 2 + out2  # type: ignore[attr-defined]
        ahead = dx >= 0.0
        ellipse = model.reach_shape == "ellipse"  # type: ignore[attr-defined]

        def passes(dz: np.ndarray) -> np.ndarray:
            forward = model.forward_limit(dz)  # type: ignore[attr-defined]
            ok = (dx <= forward + 1e-9) & (dz <= model.step_up) & (dz >= -model.step_down)  # type: ignore[attr-defined]
            if ellipse:
                ok &= np.where(ahead, (dx / forward) ** 2 + out2, behind) <= 1.0 + 1e-9
            return ok

        #: Rise bounds of each row: it passes the box and ellipse tests iff low ≤ dz ≤ high.
        self.high = _largest_passing(passes, float(model.step_up), dx.size)  # type: ignore[attr-defined]
        self.low = -_largest_passing(lambda t: passes(-t), float(model.step_down), dx.size)  # type: ignore[attr-defined]
        m, stride = model, model.stride_limits  # type: ignore[attr-defined]
        #: `kernels.lattice_reach`'s swing limits: the swing rise (its limit, with its 1e-9) and the high stride.
        self._limits = (
            m.max_swing_rise is not None, m.max_swing_rise + 1e-9 if m.max_swing_rise is not None else 0.0,  # type: ignore[attr-defined]
            stride is not None, m.high_step_rise - 1e-9, stride[0] + 1e-9 if stride else 0.0, stride[1] + 1e-9 if stride else 0.0,  # type: ignore[attr-defined]
        )  # fmt: skip

    def screen(self, rows: np.ndarray, z: np.ndarray, stance_z: float, swing_from: np.ndarray, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """The verdicts of lattice rows `rows` at map heights `z` (theirs), beside a stance foot at
        `stance_z`, for the swing foot at `swing_from`; `x`, `y`: every candidate's position (rows
        index them). A NaN height (off the map, which the filter rejects) counts as level, as in
        `StepChecker._reach`."""
        sx, sy, sz = (float(v) for v in swing_from[:3])
        return lattice_reach(rows, np.asarray(z, dtype=float), self.high, self.low, float(stance_z), sx, sy, sz, *self._limits, x, y)


def _largest_passing(passes: Callable[[np.ndarray], np.ndarray], limit: float, n: int) -> np.ndarray:
    """Per row, the largest float t in [0, limit] with `passes(t)` (a vector of n verdicts,
    monotone: true up to some t, false beyond), −inf where even 0 fails; exact (a bisection over
    the non-negative float64 values, whose bit patterns are ordered like the values)."""
    lo = np.zeros(n, np.int64)
    hi = np.full(n, np.array(limit, np.float64).view(np.int64) + 1)
    if not np.all(~passes(hi.view(np.float64))):
        raise ValueError("reach bounds: a row passes beyond its rise limit")
    zero_ok = passes(np.zeros(n))
    while np.any(hi - lo > 1):
        mid = lo + (hi - lo) // 2
        ok = passes(mid.view(np.float64))
        lo, hi = np.where(ok, mid, lo), np.where(ok, hi, mid)
    return np.where(zero_ok, lo.view(np.float64), -np.inf)


def _lattice_tables(checker: StepChecker, params: object) -> _LatticeTables:

    cache = checker.__dict__.setdefault("_lattice_tables", {})
    t = cache.get(params)
    if t is None:
        dx, dy, dyaw = lattice(checker.model, params)
        pre = pre_cost(dx, dy, dyaw, checker.model, params)
        t = cache[params] = _LatticeTables(dx, dy, dyaw, pre, checker.filter.patch_offsets(dyaw), _LatticeReach(checker.model, dx, dy), LevelPatches(checker.hm, checker.filter.params, dyaw))
    return t


def _count(rej: dict[str, int], reasons: np.ndarray) -> None:
    """Add each reason bit's count (one bincount over the uint8 reason codes)."""
    from .step_model import REASON_NAMES

    counts = np.bincount(reasons.astype(np.uint8, copy=False), minlength=1)
    for code in np.flatnonzero(counts[1:]) + 1:
        for bit, name in REASON_NAMES.items():
            if code & bit:
                rej[name] += int(counts[code])
