"""`planning.kernels` gives, bit for bit, the numbers of the numpy expressions it replaced (kept
here as the references) on random inputs over bench-like maps."""

import itertools

import numpy as np
import pytest

from strider_plan.footholds.filter import FilterParams
from strider_plan.frames import wrap_angle
from strider_plan.planning import kernels
from strider_plan.planning.expansion import Expansion
from strider_plan.planning.plan import FootPose
from strider_plan.planning.search import BodyPath, GoalSpec, SearchParams, guided_heuristic
from strider_plan.planning.step_model import StepChecker, StepModel
from strider_plan.planning.swing import (
    FOOTPRINT_SLACK,
    OBSTACLE_TOLERANCE,
    SOLE_EDGE,
    TALL_OBSTACLE,
    FlatSwings,
    _foot_yaw,
    _front_points,
    _obstacles,
    _progress_weights,
    _Reads,
    _sole_points,
)
from strider_plan.planning.terrain_model import TerrainModel
from strider_plan.planning.toe import ToeRise
from strider_plan.robots import load_robot_config

from .conftest import make_terrain

CFG = load_robot_config("g1")
MODEL = StepModel.from_robot(CFG)
FPARAMS = FilterParams.from_robot(CFG).with_(patch=5)
SP = SearchParams()
COURSE = [
    {"type": "stairs", "start": [0.6, -1.0], "width": 1.2, "steps": 3, "tread": 0.30, "riser": 0.13},
    {"type": "gap", "center": [1.2, 1.0], "length": 0.10, "width": 1.0, "floor": -1.0},
    {"type": "box", "center": [2.6, 0.8], "size": [0.3, 0.3], "height": 0.8},
    {"type": "rough", "min": [-1.5, 0.2], "max": [0.2, 1.8], "amplitude": 0.03, "seed": 2, "cell": 0.1},
]


@pytest.fixture(scope="module")
def hm():
    return make_terrain(COURSE, size=(6.0, 4.0), origin=(-2.0, -2.0), resolution=0.02).heightmap()


def _foot_path(start, target, samples):
    """The foot frame's x and y along each swing at `_progress(samples)` ((M, S+2) each)."""
    w = _progress_weights(samples)[None, :]
    return start[:, 0:1] + w * (target[:, 0:1] - start[:, 0:1]), start[:, 1:2] + w * (target[:, 1:2] - start[:, 1:2])


def _sole_xy(fx, fy, fyaw, pts):
    """World x and y of sole points `pts` (P, 2) of foot frames at (fx, fy, fyaw): (*A, P) each."""
    c, sn = np.cos(fyaw)[..., None], np.sin(fyaw)[..., None]
    return fx[..., None] + c * pts[:, 0] - sn * pts[:, 1], fy[..., None] + sn * pts[:, 0] + c * pts[:, 1]


def same(a, b) -> bool:
    """Equal element for element, NaN where NaN, and of one sign at zero."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return a.shape == b.shape and np.array_equal(a, b, equal_nan=True) and np.array_equal(np.signbit(a), np.signbit(b))


def test_scalar_helpers_match_numpy():
    rng = np.random.default_rng(0)
    a = np.concatenate([rng.uniform(-50, 50, 4000), [np.pi, -np.pi, 0.0, -0.0, 3 * np.pi, np.inf, np.nan]])
    with np.errstate(invalid="ignore"):  # (inf and NaN wrap to NaN)
        assert same([kernels.wrap(v) for v in a.tolist()], wrap_angle(a))
    b = np.concatenate([rng.uniform(-50, 50, a.size - 4), [np.nan, 1.0, -np.inf, 0.0]])
    assert same([kernels.maximum(u, v) for u, v in zip(a.tolist(), b.tolist(), strict=True)], np.maximum(a, b))
    assert same([kernels.minimum(u, v) for u, v in zip(a.tolist(), b.tolist(), strict=True)], np.minimum(a, b))


def test_map_cells_match_the_height_map(hm):
    rng = np.random.default_rng(1)
    x, y = rng.uniform(-2.5, 4.5, 5000), rng.uniform(-2.5, 2.5, 5000)
    x[:3] = np.nan, np.inf, -np.inf
    cells = [kernels.map_cell(u, v, *hm.origin, 1.0 / hm.resolution, hm.shape[1], hm.shape[0]) for u, v in zip(x.tolist(), y.tolist(), strict=True)]
    with np.errstate(invalid="ignore"):  # (NaN and inf cast to an off-map index)
        assert np.array_equal(cells, hm.flat_index(x, y))


def test_candidates_match_the_lattice_laid_out_in_numpy(hm):
    """`Expansion.candidates` against the rotation and lookups it replaced."""
    ck = StepChecker(hm, FPARAMS, MODEL)
    field = TerrainModel(ck.filter, MODEL).goal_field([(2.8, 0.12, 0.0), (2.8, -0.12, 0.0)])
    rng = np.random.default_rng(2)
    for exp in (Expansion(ck, SP, field), Expansion(ck, SP)):
        for _ in range(40):
            stance = np.array([rng.uniform(-1.5, 3.5), rng.uniform(-1.5, 1.5), 0.0, rng.uniform(-np.pi, np.pi)])
            goal = FootPose(stance[0] + rng.uniform(-0.3, 0.3), stance[1] + rng.uniform(-0.3, 0.3), 0.0, rng.uniform(-np.pi, np.pi))
            cand, _, _, row = exp.candidates("left", stance, goal)
            c, s = np.cos(stance[3]), np.sin(stance[3])
            x = stance[0] + c * exp.ldx - s * exp.ldy
            y = stance[1] + s * exp.ldx + c * exp.ldy
            yaw = stance[3] + exp.ldyaw
            if row >= 0:
                x, y, yaw = np.append(x, goal.x), np.append(y, goal.y), np.append(yaw, goal.yaw)
            cell = hm.flat_index(x, y)
            assert same(cand.x, x) and same(cand.y, y) and same(cand.yaw, yaw)
            assert np.array_equal(cand.cell, cell) and same(cand.z, hm._flat[cell])
            assert (cand.field_cell is None) if exp.map_field is None else np.array_equal(cand.field_cell, exp.map_field[cell])


def _guided_reference(path, goal, params, field):
    """`guided_heuristic`'s h and extra cost as numpy expressions (before `kernels.guided_terms`)."""
    from strider_plan.planning.search import LaneField, _heading_cost_abs, _turn_bound_abs, wall_cost

    stride, w2 = 2.0 * MODEL.max_forward, 0.5 * MODEL.nominal_width
    scale = params.guided_weight * params.w_step / stride
    heading_at = path.heading(params.heading_blend)
    nl = np.stack([-np.sin(heading_at), np.cos(heading_at)], axis=1)
    left = LaneField(path.xy + w2 * nl, path.s, params.corridor_halfwidth + 0.05)
    lanes = {"left": left, "right": LaneField(path.xy + -1.0 * w2 * nl, path.s, params.corridor_halfwidth + 0.05, like=left)}
    heads = {side: lane.along(np.interp(lane.q, path.s, heading_at)) for side, lane in lanes.items()}
    ap = SearchParams(astar_weight=1.0, w_step=params.w_step)
    a_scale, res2 = ap.w_step / stride, 2.0 * field.walk.res

    def dist(x, y, g, ci):
        d = np.hypot(x - g.x, y - g.y)
        fd = field.dist[ci]
        walk = np.where(np.isfinite(fd), fd, d + ap.cut_off_distance)
        return np.where(walk > ap.detour_ratio * d + res2, walk, d)

    def h(side, cand, other):
        other_side = "right" if side == "left" else "left"
        x, y, yaw = cand.x, cand.y, cand.yaw
        prog, dev, cell = lanes[side].lookup(x, y, with_cell=True)
        prog_o, dev_o, cell_o = lanes[other_side].lookup_one(float(other[0]), float(other[1]))
        rem_o = (path.length - prog_o) + min(dev_o, 1e3)
        g, go = goal.feet.get(side), goal.feet.get(other_side)
        d = dist(x, y, g, cand.field_cell) if g is not None else np.zeros(x.shape)
        if go is not None:
            d = d + float(dist(np.array([other[0]]), np.array([other[1]]), go, np.array([field.cell_of(float(other[0]), float(other[1]))]))[0])
        hv = scale * (((path.length - prog) + np.minimum(dev, 1e3)) + rem_o) + a_scale * d
        err = np.abs(wrap_angle(yaw - heads[side][cell]))
        hv = hv + _turn_bound_abs(err, float(other[3]) - float(heads[other_side][cell_o]), MODEL, params, params.guided_weight)
        extra = params.w_lane * dev + _heading_cost_abs(err, params)
        if field.has_obstacles:
            extra = extra + wall_cost(field, cand.field_cell, params)
        return hv, np.where(dev <= params.corridor_halfwidth, extra, np.inf)

    return h


@pytest.mark.parametrize("goal_sides", [("left", "right"), ("left",), ("right",)])
def test_guided_heuristic_matches_its_numpy_form(hm, goal_sides):
    ck = StepChecker(hm, FPARAMS, MODEL)
    feet = {"left": FootPose(2.8, 0.12, 0.0, 0.0), "right": FootPose(2.8, -0.12, 0.0, 0.0)}
    goal = GoalSpec({s: feet[s] for s in goal_sides})
    field = TerrainModel(ck.filter, MODEL).goal_field([(f.x, f.y, f.z) for f in goal.feet.values()])
    t = np.linspace(0.0, 1.0, 80)
    xy = np.stack([-1.5 + 4.3 * t, 0.9 * np.sin(3.0 * t)], axis=1)
    path = BodyPath(xy, np.zeros(len(xy)))
    h, ref = guided_heuristic(path, goal, MODEL, SP, field), _guided_reference(path, goal, SP, field)
    exp = Expansion(ck, SP, field)
    rng = np.random.default_rng(3)
    for _ in range(30):
        k = rng.integers(len(xy))
        stance = np.array([xy[k, 0], xy[k, 1] + rng.uniform(-0.3, 0.3), 0.0, rng.uniform(-0.5, 0.5)])
        for side in ("left", "right"):
            cand, _, _, _ = exp.candidates(side, stance, None)
            for got, want in zip(h(side, cand, stance), ref(side, cand, stance), strict=True):
                assert same(got, want)


def test_toe_rise_matches_its_numpy_form(hm):
    toe = ToeRise(hm, FPARAMS.sole, SP.toe_ahead)
    rng = np.random.default_rng(4)
    x, y, yaw = rng.uniform(-2.2, 4.2, 3000), rng.uniform(-2.2, 2.2, 3000), rng.uniform(-4, 4, 3000)
    z, direction = hm.lookup(x, y), rng.uniform(-7, 7, 3000)
    pts = _sole_points(FPARAMS.sole)
    c, s = np.cos(yaw)[:, None], np.sin(yaw)[:, None]
    cell = hm.flat_index(x[:, None] + c * pts[:, 0] - s * pts[:, 1], y[:, None] + s * pts[:, 0] + c * pts[:, 1])
    k = (np.round(direction * (toe.bins / (2 * np.pi))).astype(np.int64) % toe.bins)[:, None]
    r = np.maximum.reduce(toe._flat[k * toe._stride + cell], axis=1) - z - SP.toe_tolerance
    assert same(toe.rise(x, y, yaw, z, direction, SP.toe_tolerance), np.where(np.isfinite(r), np.maximum(r, 0.0), 0.0))
    tx, ty = x - 0.1, y + 0.2
    tx[:50], ty[:50] = 0.0, 0.0
    x[:50], y[:50] = 0.1, -0.2
    got, want = kernels.travel_directions(x, y, yaw, 0.1, -0.2), np.where(np.hypot(x - 0.1, y + 0.2) < 1e-6, yaw, np.arctan2(y + 0.2, x - 0.1))
    assert same(got[:50], want[:50])  # turned in place: the heading itself
    # atan2: the kernel's libm and numpy's vectorised loop may differ in the last bit (1 ulp on AMD EPYC)
    assert np.all(np.abs(got - want) <= 2 * np.spacing(np.abs(want)))


def _random_swings(hm, rng, m, shared):
    """m random swings (start, target: x, y, map z, yaw) over the map; one shared start row if `shared`."""
    start = np.c_[rng.uniform(-2, 4, m), rng.uniform(-2, 2, m), np.zeros(m), rng.uniform(-4, 4, m)]
    target = start + np.c_[rng.uniform(-0.4, 0.4, m), rng.uniform(-0.4, 0.4, m), np.zeros(m), rng.uniform(-1, 1, m)]
    if shared:
        start = start[:1]
    start[:, 2], target[:, 2] = hm.lookup(start[:, 0], start[:, 1]), hm.lookup(target[:, 0], target[:, 1])
    return start, target


def test_flat_swing_certificate_matches_its_numpy_form(hm):
    flat = FlatSwings(hm, FPARAMS.sole)
    rng = np.random.default_rng(5)
    for shared in (True, False):
        start, target = _random_swings(hm, rng, 400, shared)
        x, y = _foot_path(start, target, 24)
        idx = hm.flat_index(x, y)
        bound = flat._hi[idx]
        hi = np.maximum.reduce(bound, axis=1)
        want = (hi - np.minimum.reduce(flat._lo[idx], axis=1)) <= OBSTACLE_TOLERANCE
        rest = (~want & (hi <= np.minimum(bound[:, 0], bound[:, -1]) + OBSTACLE_TOLERANCE)).nonzero()[0]
        fyaw = _foot_yaw(start if shared else start[rest], target[rest], _progress_weights(24)[None, [0, -1]])
        px, py = _sole_xy(x[rest][:, [0, -1]], y[rest][:, [0, -1]], fyaw, flat.pts)
        low = np.minimum.reduce(flat.exact[hm.flat_index(px, py)].reshape(rest.size, -1), axis=1)
        want[rest] = hi[rest] <= low + (OBSTACLE_TOLERANCE - flat.END_SLACK)
        assert rest.size > 0 and np.array_equal(flat.clear(start, target, 24), want)


def _dilate_samples(a):
    """Each interior sample (axis 1) combined (max / or) with its two neighbours."""
    out = a.copy()
    mid = out[:, 1:-1]
    if a.dtype == bool:
        mid |= a[:, :-2]
        mid |= a[:, 2:]
    else:
        np.maximum(mid, a[:, :-2], out=mid)
        np.maximum(mid, a[:, 2:], out=mid)
    return out


def _over(px, py, foot, sole):
    c, s = np.cos(foot[:, 3])[:, None, None], np.sin(foot[:, 3])[:, None, None]
    dx, dy = px - foot[:, 0, None, None], py - foot[:, 1, None, None]
    u, v = c * dx + s * dy, -s * dx + c * dy
    return (u >= -sole.l_r - SOLE_EDGE) & (u <= sole.l_f + SOLE_EDGE) & (np.abs(v) <= sole.w + SOLE_EDGE)


def _need_reference(hm, start, target, sole, samples, margin, dilate, pts, tall, exact):
    """`swing._obstacles`' need (M, S+2) as numpy expressions (before `kernels.swing_need`)."""
    s = np.linspace(0.0, 1.0, samples + 2)
    fx, fy = _foot_path(start, target, samples)
    px, py = _sole_xy(fx, fy, _foot_yaw(start, target, _progress_weights(samples)[None, :]), pts)
    cell = hm.flat_index(px, py)
    terrain = exact[cell]
    blend = (1 - s)[None, :, None] * terrain[:, :1, :] + s[None, :, None] * terrain[:, -1:, :]
    blend = np.where(np.isfinite(blend), blend, np.inf)
    ex = terrain
    if tall is not None:
        hi = np.maximum(start[:, 2], target[:, 2])[:, None, None] + TALL_OBSTACLE
        terrain = np.where(tall[cell] > hi, np.maximum(terrain, tall[cell]), terrain)
    versions = [terrain, _dilate_samples(terrain)] if dilate else [terrain]
    lim = blend + OBSTACLE_TOLERANCE
    own = _over(px, py, start, sole) | _over(px, py, target, sole)
    best = None
    for k, terr in enumerate(versions):
        own_k = _dilate_samples(own) if k else own
        t = np.where(own_k, _dilate_samples(ex) if k else ex, terr) if tall is not None else terr
        nk = np.maximum.reduce(t + np.where(own_k, -FOOTPRINT_SLACK, margin), axis=2, where=t > lim, initial=-np.inf)
        best = nk if best is None else np.maximum(best, nk)
    return best


def test_swing_need_matches_its_numpy_form(hm):
    flat = FlatSwings(hm, FPARAMS.sole)
    sole = FPARAMS.sole
    rng = np.random.default_rng(6)
    found = 0
    for shared, dilate, tall, pts in itertools.product((True, False), (True, False), (None, flat.tall), (_sole_points(sole), _front_points(sole))):
        start, target = _random_swings(hm, rng, 300, shared)
        reads = _Reads(tall, flat.exact)
        _, _, need = _obstacles(hm, start, target, sole, 24, MODEL.swing_margin, dilate, pts, reads)
        with np.errstate(invalid="ignore"):  # (off-map blends)
            want = _need_reference(hm, start, target, sole, 24, MODEL.swing_margin, dilate, pts, tall, flat.exact)[:, 1:-1]
        assert same(need, want)
        found += int(np.isfinite(need).any(axis=1).sum())
    assert found > 100  # swings that met obstacles


def test_crossing_matches_its_numpy_form(hm):
    ck = StepChecker(hm, FPARAMS, MODEL)
    field = TerrainModel(ck.filter, MODEL).goal_field([(2.8, 0.12, 0.0), (2.8, -0.12, 0.0)])
    assert field.has_obstacles
    rng = np.random.default_rng(7)
    hits = 0
    for _ in range(30):
        start = np.array([rng.uniform(-2.2, 4.2), rng.uniform(-2.2, 2.2), 0.0, 0.0])
        x, y = start[0] + rng.uniform(-0.6, 0.6, 500), start[1] + rng.uniform(-0.6, 0.6, 500)
        t = (np.arange(1, 5) / 5)[:, None]
        px, py = start[0] + t * (x - start[0])[None, :], start[1] + t * (y - start[1])[None, :]
        got = field.crossing(start, x, y)
        assert np.array_equal(got, (field.obstacle_distance_flat[field.cells(px, py)] < field.CROSSING_NEAR).any(axis=0))
        hits += int(got.sum())
    assert hits > 0
