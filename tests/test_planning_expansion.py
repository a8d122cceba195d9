"""The vectorised expansion: the filter's batch path gives `evaluate`'s verdicts, the flat-area
certificate gives the full checks' verdicts, and an expansion keeps only candidates that
`StepChecker.check` accepts."""

import numpy as np
import pytest

from strider_plan.footholds.filter import FilterParams
from strider_plan.frames import wrap_angle
from strider_plan.planning.expansion import Expansion
from strider_plan.planning.search import SearchParams, astar_heuristic, lattice
from strider_plan.planning.step_model import StepChecker, StepModel, side_sign
from strider_plan.robots import load_robot_config

from .conftest import make_terrain

CFG = load_robot_config("g1")
MODEL = StepModel.from_robot(CFG)
FPARAMS = FilterParams.from_robot(CFG).with_(patch=5)
SP = SearchParams()
COURSES = [
    [{"type": "stairs", "start": [1.0, 0.0], "width": 1.6, "steps": 3, "tread": 0.30, "riser": 0.13}],
    [{"type": "rough", "min": [0.5, -1.0], "max": [2.0, 1.0], "amplitude": 0.02, "seed": 4, "cell": 0.15}],
    [{"type": "gap", "center": [1.5, 0.0], "length": 0.10, "width": 3.2, "floor": -1.0}, {"type": "box", "center": [2.6, 0.8], "size": [0.3, 0.3], "height": 0.8}],
]


def _stances(hm, rng, m):
    """Random stance feet (x, y, z, yaw) on the map and swing feet beside them."""
    st = np.c_[rng.uniform(-1.2, 3.4, m), rng.uniform(-1.5, 1.5, m), np.zeros(m), rng.uniform(-np.pi, np.pi, m)]
    st[:, 2] = hm.lookup(st[:, 0], st[:, 1])
    sw = st + np.c_[rng.uniform(-0.3, 0.3, m), rng.uniform(-0.3, 0.3, m), np.zeros(m), rng.uniform(-0.3, 0.3, m)]
    sw[:, 2] = hm.lookup(sw[:, 0], sw[:, 1])
    ok = np.isfinite(st[:, 2]) & np.isfinite(sw[:, 2])
    return st[ok], sw[ok]


@pytest.mark.parametrize("features", COURSES, ids=["stairs", "rough", "gap_wall"])
def test_batch_filter_path_matches_evaluate(features):
    hm = make_terrain(features, size=(6.0, 4.0), origin=(-2.0, -2.0), resolution=0.02).heightmap()
    ck = StepChecker(hm, FPARAMS, MODEL)
    ldx, ldy, ldyaw = lattice(MODEL, SP)
    offsets = ck.filter.patch_offsets(ldyaw)
    rng = np.random.default_rng(7)
    for stance, _ in zip(*_stances(hm, rng, 30), strict=True):
        sx, sy, sz, syaw = stance
        rows = rng.choice(ldx.size, 200, replace=False)
        c, s = np.cos(syaw), np.sin(syaw)
        x, y = sx + c * ldx[rows] - s * ldy[rows], sy + s * ldx[rows] + c * ldy[rows]
        acc, reasons, z = ck.filter.evaluate_rows(x, y, offsets, rows, syaw, sz)
        ref = ck.filter.evaluate(x, y, wrap_angle(ldyaw[rows]), syaw, sz)
        assert np.array_equal(acc, ref.accepted) and np.array_equal(reasons, ref.reasons)
        assert np.array_equal(z, ref.z, equal_nan=True)


@pytest.mark.parametrize("features", COURSES, ids=["stairs", "rough", "gap_wall"])
def test_flat_area_certificate_is_exact(features):
    hm = make_terrain(features, size=(6.0, 4.0), origin=(-2.0, -2.0), resolution=0.02).heightmap()
    ck = StepChecker(hm, FPARAMS, MODEL)
    ck.precompute_flat_swings()
    flat = ck.flat_area(SP.toe_ahead, SP.toe_tolerance)
    toe = ck.toe_rise(SP.toe_ahead)
    ldx, ldy, ldyaw = lattice(MODEL, SP)
    rng = np.random.default_rng(11)
    covered = 0
    for stance, swing in zip(*_stances(hm, rng, 80), strict=True):
        if not flat.covers(stance, swing):
            continue
        covered += 1
        sign = 1.0 if rng.random() < 0.5 else -1.0
        sx, sy, _, syaw = stance
        c, s = np.cos(syaw), np.sin(syaw)
        x, y, yaw = sx + c * ldx - s * sign * ldy, sy + s * ldx + c * sign * ldy, syaw + ldyaw
        reach = ck.reach_screen(stance, swing, sign, x, y, yaw)
        chk = ck.check(stance, swing, sign, x[reach], y[reach], yaw[reach])
        assert chk.accepted.all() and np.all(chk.swing_height == MODEL.swing_clearance)
        assert np.all(toe.rise(x, y, yaw, hm.lookup(x, y), rng.uniform(-np.pi, np.pi, x.size), SP.toe_tolerance) == 0.0)
    assert 0 < covered < 80  # both kinds of stance present


STONES = [
    {"type": "gap", "center": [1.5, 0.0], "length": 2.0, "width": 3.2, "floor": -0.5},
    {"type": "stones", "centers": [[0.6 + 0.3 * k, 0.13 * (-1) ** k, 0.02 * (k % 3)] for k in range(8)], "radius": 0.17},
]


@pytest.mark.parametrize(("features", "dips"), [*zip(COURSES, (False, False, True), strict=True), (STONES, True)], ids=["stairs", "rough", "gap_wall", "stones"])
def test_flat_swing_certificate_is_exact(features, dips):
    """Every swing `FlatSwings.clear` certifies (the flat test, or the end test over a dip)
    needs exactly the base clearance by the full check; the end test certifies some swings
    where the ground dips between the feet (a gap, a pit between stones)."""
    from strider_plan.planning.swing import SWING_SAMPLES, FlatSwings, _progress_weights, required_clearance

    hm = make_terrain(features, size=(6.0, 4.0), origin=(-2.0, -2.0), resolution=0.02).heightmap()
    sole = FPARAMS.sole
    flat = FlatSwings(hm, sole)
    rng = np.random.default_rng(17)
    ldx, ldy, ldyaw = lattice(MODEL, SP)
    by_end = certified = 0
    for stance, swing in zip(*_stances(hm, rng, 60), strict=True):
        sx, sy, _, syaw = stance
        c, s = np.cos(syaw), np.sin(syaw)
        x, y = sx + c * ldx - s * ldy, sy + s * ldx + c * ldy
        target = np.c_[x, y, hm.lookup(x, y), syaw + ldyaw]
        target = target[np.isfinite(target[:, 2])]
        start = swing.reshape(1, 4)
        clear = flat.clear(start, target, SWING_SAMPLES)
        w = _progress_weights(SWING_SAMPLES)[None, :]  # the foot frame's path
        fx, fy = start[:, :1] + w * (target[:, :1] - start[:, :1]), start[:, 1:2] + w * (target[:, 1:2] - start[:, 1:2])
        idx = hm.flat_index(fx, fy)
        plain = (flat._hi[idx].max(axis=1) - flat._lo[idx].min(axis=1)) <= 0.01
        full = required_clearance(hm, start, target[clear], sole, MODEL.swing_clearance, MODEL.swing_margin, tall=flat.tall)
        assert np.all(full == MODEL.swing_clearance)
        certified += int(clear.sum())
        by_end += int((clear & ~plain).sum())
    assert certified > 0 and (by_end > 0 or not dips)


@pytest.mark.parametrize("features", COURSES, ids=["stairs", "rough", "gap_wall"])
def test_expansion_keeps_only_checked_candidates(features):
    from strider_plan.planning.plan import FootPose

    hm = make_terrain(features, size=(6.0, 4.0), origin=(-2.0, -2.0), resolution=0.02).heightmap()
    ck = StepChecker(hm, FPARAMS, MODEL)
    ck.precompute_flat_swings()
    goal = {"left": FootPose(2.8, 0.12, float(hm.lookup(np.array(2.8), np.array(0.12))), 0.0), "right": FootPose(2.8, -0.12, float(hm.lookup(np.array(2.8), np.array(-0.12))), 0.0)}
    from strider_plan.planning.search import GoalSpec

    h = astar_heuristic(GoalSpec(goal), MODEL, SP, height=hm.lookup)
    exp = Expansion(ck, SP)
    rng = np.random.default_rng(13)
    kept = 0
    for stance, swing in zip(*_stances(hm, rng, 25), strict=True):
        side = "left" if rng.random() < 0.5 else "right"
        rej = {k: 0 for k in ("c1", "c2", "c3", "off_map", "reach", "swing_collision")}
        ch = exp.expand(side, stance, swing, 0.0, goal[side], h, rej)
        if ch is None:
            continue
        i = ch.idx
        chk = ck.check(stance, swing, side_sign(side), ch.cand.x[i], ch.cand.y[i], ch.cand.yaw[i])
        assert chk.accepted.all(), [chk.reasons]
        assert np.allclose(chk.swing_height, ch.swing_h) and np.array_equal(chk.z, ch.z)
        kept += i.size
    assert kept > 0


def test_best_first_order_is_the_stable_sort_screened():
    from strider_plan.planning.expansion import _BestFirst

    rng = np.random.default_rng(5)
    for trial in range(40):
        n = int(rng.integers(1, 900))
        f = np.round(rng.normal(size=n), 1)  # many ties
        f[rng.random(n) < 0.1] = np.inf
        reach = rng.random(n) < 0.7
        goal_row = int(rng.integers(-1, n))
        ref = np.argsort(f, kind="stable")
        ref = ref[np.isfinite(f[ref])]
        if goal_row >= 0 and goal_row in ref[32:]:
            ref = np.concatenate([[goal_row], ref[ref != goal_row]])
        ok = reach[ref]
        order = _BestFirst(f, reach.__getitem__, goal_row, 32)
        for m in (6, 32, 96, n + 1):
            assert np.array_equal(order.upto(m), ref[ok][:m])
        for ev in (0, 3, 32, int(ok.sum())):
            passed = np.flatnonzero(ok)
            want = int(ok.size - passed.size) if ev >= passed.size else (int(passed[ev - 1] + 1 - ev) if ev > 0 else 0)
            fresh = _BestFirst(f, reach.__getitem__, goal_row, 32)
            assert fresh.rejected_before(ev) == want, (trial, ev)


def test_vectorised_body_check_matches_the_closure():
    from strider_plan.planning.terrain_model import TerrainModel

    hm = make_terrain(COURSES[2], size=(6.0, 4.0), origin=(-2.0, -2.0), resolution=0.02).heightmap()
    ck = StepChecker(hm, FPARAMS, MODEL)
    tm = TerrainModel(ck.filter, MODEL)
    rng = np.random.default_rng(3)
    x, y, yaw = rng.uniform(-2.3, 4.3, 3000), rng.uniform(-2.3, 2.3, 3000), rng.uniform(-7.0, 7.0, 3000)
    region = tm.region([(0.0, 0.12, float(hm.lookup(np.array(0.0), np.array(0.12))))])
    clear = rng.random(tm.body_valid.shape[1:]) < 0.8
    for reg, cl in ((None, None), (region, None), (region, clear), (None, clear)):
        ok = tm.body_checker(reg, cl)
        assert np.array_equal(tm.body_ok_many(x, y, yaw, reg, cl), [ok(a, b, c) for a, b, c in zip(x, y, yaw, strict=True)])


@pytest.mark.parametrize("features", COURSES, ids=["stairs", "rough", "gap_wall"])
def test_lattice_reach_bounds_give_the_step_checks_verdicts(features):
    """`_LatticeReach.screen` (per-row rise bounds) against `StepChecker.reach_screen`, at random
    stances and at rises on either side of every row's bounds (and NaN heights)."""
    hm = make_terrain(features, size=(6.0, 4.0), origin=(-2.0, -2.0), resolution=0.02).heightmap()
    ck = StepChecker(hm, FPARAMS, MODEL)
    ldx, ldy, ldyaw = lattice(MODEL, SP)
    exp = Expansion(ck, SP)
    rng = np.random.default_rng(17)
    rows = np.arange(ldx.size)
    for stance, swing in zip(*_stances(hm, rng, 20), strict=True):
        sign = 1.0 if rng.random() < 0.5 else -1.0
        sx, sy, sz, syaw = stance
        c, s = np.cos(syaw), np.sin(syaw)
        x, y, yaw = sx + c * ldx - s * sign * ldy, sy + s * ldx + c * sign * ldy, syaw + ldyaw
        edges = [exp._reach.high, exp._reach.low]
        for z in [hm.lookup(x, y), *(sz + e for e in edges), *(sz + np.nextafter(e, np.inf) for e in edges), *(sz + np.nextafter(e, -np.inf) for e in edges)]:
            z = np.where(rng.random(z.size) < 0.02, np.nan, z)
            ref = ck.reach_screen(stance, swing, sign, x, y, yaw, z, offsets=(ldx, sign * ldy, ldyaw))
            assert np.array_equal(exp._reach.screen(rows, z, float(sz), swing, x, y), ref)


@pytest.mark.parametrize("features", COURSES, ids=["stairs", "rough", "gap_wall"])
def test_level_patch_and_toe_certificates_are_exact(features):
    """Where `LevelPatches.accepts`, the filter's batch path accepts every candidate at its map
    height; where `ToeRise.none_rises`, every toe rise is 0."""
    hm = make_terrain(features, size=(6.0, 4.0), origin=(-2.0, -2.0), resolution=0.02).heightmap()
    ck = StepChecker(hm, FPARAMS, MODEL)
    exp = Expansion(ck, SP)
    toe = ck.toe_rise(SP.toe_ahead)
    ldx, ldy, ldyaw = lattice(MODEL, SP)
    rng = np.random.default_rng(19)
    level = rises = 0
    for stance, _ in zip(*_stances(hm, rng, 300), strict=True):
        sx, sy, sz, syaw = stance
        rows = rng.choice(ldx.size, 24, replace=False)
        c, s = np.cos(syaw), np.sin(syaw)
        x, y = sx + c * ldx[rows] - s * ldy[rows], sy + s * ldx[rows] + c * ldy[rows]
        cells = hm.flat_index(x, y)
        if exp.level.accepts(cells, float(sz)):
            level += 1
            acc, _, z = ck.filter.evaluate_rows(x, y, exp.patch, rows, syaw, sz)
            assert acc.all() and np.array_equal(z, hm.lookup(x, y))
        z = hm.lookup(x, y)
        if toe.none_rises(cells, z, SP.toe_tolerance):
            rises += 1
            assert np.all(toe.rise(x, y, syaw + ldyaw[rows], z, rng.uniform(-np.pi, np.pi, x.size), SP.toe_tolerance) == 0.0)
    assert level > 0 and rises > 0


def test_scalar_lookups_match_the_vectorised_ones():
    """`LaneField.lookup_one` and `GoalField.cell_of` (Python floats) against their array forms."""
    from strider_plan.planning.search import BodyPath, LaneField
    from strider_plan.planning.terrain_model import TerrainModel

    rng = np.random.default_rng(23)
    xy = np.cumsum(rng.normal(0.05, 0.02, (60, 2)), axis=0)
    lane = LaneField(xy, BodyPath(xy, np.zeros(len(xy))).s, 0.55)
    px, py = rng.uniform(-1.0, 5.0, 2000), rng.uniform(-1.0, 5.0, 2000)
    prog, dist, cell = lane.lookup(px, py, with_cell=True)
    one = np.array([lane.lookup_one(a, b) for a, b in zip(px.tolist(), py.tolist(), strict=True)])
    assert np.array_equal(one[:, 0], prog) and np.array_equal(one[:, 1], dist) and np.array_equal(one[:, 2], cell)
    hm = make_terrain(COURSES[2], size=(6.0, 4.0), origin=(-2.0, -2.0), resolution=0.02).heightmap()
    ck = StepChecker(hm, FPARAMS, MODEL)
    field = TerrainModel(ck.filter, MODEL).goal_field([(2.8, 0.12, 0.0), (2.8, -0.12, 0.0)])
    gx, gy = rng.uniform(-2.5, 4.5, 2000), rng.uniform(-2.5, 2.5, 2000)
    assert np.array_equal([field.cell_of(a, b) for a, b in zip(gx.tolist(), gy.tolist(), strict=True)], field.cells(gx, gy))


def test_a_lane_field_reused_from_its_twin_is_the_one_computed():
    """`LaneField(like=...)`: where the second lane of a path rasterizes like the first (a
    straight path), it reuses the first's transform, and its tables equal a fresh computation."""
    from strider_plan.planning.search import BodyPath, LaneField

    for yaw in (0.0, 0.3, 1.2):
        line = np.stack([np.linspace(0.0, 3.0, 300) * np.cos(yaw), np.linspace(0.0, 3.0, 300) * np.sin(yaw)], axis=1)
        s = BodyPath(line, np.full(300, yaw)).s
        nl = np.array([-np.sin(yaw), np.cos(yaw)])
        left = LaneField(line + 0.12 * nl, s, 0.55)
        fresh, twin = LaneField(line - 0.12 * nl, s, 0.55), LaneField(line - 0.12 * nl, s, 0.55, like=left)
        assert np.array_equal(twin._nearest, fresh._nearest) and np.array_equal(twin.dist, fresh.dist)
        assert np.array_equal(twin._progress_flat, fresh._progress_flat) and np.array_equal(twin._dist_flat, fresh._dist_flat)
