"""What steers the step search: the toe-against-riser cost, the pelvis region, the walking
direction of a body path, the toe-screened swing check (same verdicts as the full one)."""

import numpy as np
import pytest

from strider_plan.footholds.filter import FilterParams
from strider_plan.planning import FootstepPlanner, PlannerParams
from strider_plan.planning.ompl_body import plan_body_path
from strider_plan.planning.search import BodyPath
from strider_plan.planning.step_model import StepModel
from strider_plan.planning.swing import required_clearance
from strider_plan.planning.toe import ToeRise
from strider_plan.robots import load_robot_config

from .conftest import G1_SOLE, make_terrain

CFG = load_robot_config("g1")
MODEL = StepModel.from_robot(CFG)
FPARAMS = FilterParams.from_robot(CFG)
RISER = [{"type": "box", "center": [2.0, 0.0], "size": [2.0, 3.0], "height": 0.10}]  # riser at x = 1.0


def test_toe_rise_sees_a_riser_ahead_only():
    hm = make_terrain(RISER, resolution=0.02).heightmap()
    toe = ToeRise(hm, G1_SOLE, (0.01, 0.03, 0.05))
    # Foot frames at x0: toe 1 cm before the riser, 10 cm before it, and the toe against it but walking back.
    x = np.array([1.0 - G1_SOLE.l_f - 0.01, 1.0 - G1_SOLE.l_f - 0.10, 1.0 - G1_SOLE.l_f - 0.01])
    direction = np.array([0.0, 0.0, np.pi])
    r = toe.rise(x, np.zeros(3), np.zeros(3), np.zeros(3), direction, 0.02)
    assert r[0] == pytest.approx(0.08) and r[1] == 0.0 and r[2] == 0.0
    # Off the map nothing rises.
    assert toe.rise(np.array([50.0]), np.array([0.0]), np.zeros(1), np.zeros(1), np.zeros(1), 0.02)[0] == 0.0


def test_pelvis_region_excludes_a_gap_floor_beside_a_corridor():
    w = 0.5
    feats = [
        {"type": "gap", "center": [1.7, 0.0], "length": 2.2, "width": 3.2, "floor": -1.0},
        {"type": "box", "center": [1.7, 0.0], "size": [2.3, w], "height": 0.0},
        {"type": "gap", "center": [3.4, 0.0], "length": 0.10, "width": 3.2, "floor": -1.0},
    ]  # a crossable one
    hm = make_terrain(feats, size=(5.0, 3.0), resolution=0.02).heightmap()
    pl = FootstepPlanner(hm, FPARAMS, MODEL, PlannerParams(time_limit=20.0))
    st = pl.stance_at((0.0, 0.0, 0.0))
    region = pl.terrain.region([(f.x, f.y, f.z) for f in (st.left, st.right)])
    inside = pl.terrain.body_checker(region)
    assert pl.terrain.body_ok(1.7, -0.55, 0.6)  # shape alone: the gap floor beside the corridor passes ...
    assert not inside(1.7, -0.55, 0.6)  # ... the region does not
    assert inside(1.7, 0.0, 0.0) and inside(3.4, 0.0, 0.0)  # the corridor and the crossable gap do
    path, msg = plan_body_path(pl.terrain, (0.0, 0.0, 0.0), (3.8, 0.0, 0.0), region=region)
    assert path is not None, msg
    on = (path.xy[:, 0] > 0.8) & (path.xy[:, 0] < 2.6)
    assert on.any() and np.all(np.abs(path.xy[on, 1]) < w / 2 + 0.16)


def test_body_path_heading_is_its_walking_direction():
    xy = np.stack([np.linspace(0.0, 3.0, 61), np.zeros(61)], axis=1)
    yaw = np.random.default_rng(0).uniform(-1.0, 1.0, 61)  # OMPL's state yaw: anything the validity accepted
    yaw[-1] = 0.3  # the goal's
    path = BodyPath(xy, yaw)
    h = path.heading(0.5)
    assert np.allclose(h[path.s < 2.5], 0.0) and h[-1] == pytest.approx(0.3)
    assert np.all(np.diff(h[path.s >= 2.5]) >= -1e-12)  # turns into the goal yaw monotonically


def test_toe_screen_keeps_every_verdict():
    stairs = [{"type": "stairs", "start": [1.0, 0.0], "width": 1.6, "steps": 3, "tread": 0.30, "riser": 0.13}]
    hm = make_terrain(stairs, resolution=0.02).heightmap()
    rng = np.random.default_rng(3)
    m = 400
    start = np.c_[rng.uniform(0.5, 1.8, m), rng.uniform(-0.3, 0.3, m), np.zeros(m), rng.uniform(-0.4, 0.4, m)]
    target = start + np.c_[rng.uniform(0.0, 0.7, m), rng.uniform(-0.2, 0.2, m), np.zeros(m), rng.uniform(-0.4, 0.4, m)]
    start[:, 2], target[:, 2] = hm.lookup(start[:, 0], start[:, 1]), hm.lookup(target[:, 0], target[:, 1])
    full = required_clearance(hm, start, target, G1_SOLE, 0.08, 0.03)
    screened = required_clearance(hm, start, target, G1_SOLE, 0.08, 0.03, screen_above=MODEL.max_swing_height)
    ok = full <= MODEL.max_swing_height
    assert 0 < ok.sum() < m  # both kinds present
    assert np.array_equal(screened <= MODEL.max_swing_height, ok)
    assert np.array_equal(screened[ok], full[ok]) and np.all(screened <= full + 1e-12)


@pytest.mark.parametrize(
    "features",
    [
        [{"type": "stairs", "start": [1.0, 0.0], "width": 1.6, "steps": 3, "tread": 0.30, "riser": 0.13}],
        [{"type": "rough", "min": [0.5, -1.0], "max": [2.5, 1.0], "amplitude": 0.02, "seed": 4, "cell": 0.15}],
        [{"type": "gap", "center": [1.5, 0.0], "length": 0.10, "width": 3.2, "floor": -1.0}],
    ],
)
def test_flat_swing_certificate_is_exact(features):
    from strider_plan.planning.swing import SWING_SAMPLES, FlatSwings

    hm = make_terrain(features, resolution=0.02).heightmap()
    rng = np.random.default_rng(5)
    m = 600
    start = np.c_[rng.uniform(-0.9, 2.9, m), rng.uniform(-1.4, 1.4, m), np.zeros(m), rng.uniform(-1.0, 1.0, m)]
    target = start + np.c_[rng.uniform(-0.2, 0.7, m), rng.uniform(-0.3, 0.3, m), np.zeros(m), rng.uniform(-0.4, 0.4, m)]
    start[:, 2], target[:, 2] = hm.lookup(start[:, 0], start[:, 1]), hm.lookup(target[:, 0], target[:, 1])
    ok = np.isfinite(start[:, 2]) & np.isfinite(target[:, 2])
    start, target = start[ok], target[ok]
    flat = FlatSwings(hm, G1_SOLE)
    cleared = flat.clear(start, target, SWING_SAMPLES)
    assert 0.05 < cleared.mean() < 0.95  # both kinds present
    full = required_clearance(hm, start, target, G1_SOLE, 0.08, 0.03, tall=flat.tall)  # the same reads, no certificate
    assert np.all(full[cleared] == 0.08)  # certified swings really meet no obstacle
    assert np.array_equal(required_clearance(hm, start, target, G1_SOLE, 0.08, 0.03, flat=flat), full)
