import numpy as np
import pytest

from strider_plan.footholds.filter import FilterParams, envelope
from strider_plan.footholds.reference import evaluate_one
from strider_plan.footholds.sampler import SamplerRanges, sample_footholds

from .conftest import G1_SOLE, make_filter

STAIRS = [{"type": "stairs", "start": [0.0, 0.0], "width": 1.2, "steps": 3, "tread": 0.30, "riser": 0.12}]
SLOPE = [{"type": "slope", "start": [0.0, 0.0], "length": 2.0, "width": 1.2, "angle_deg": 12}]
ROUGH = [{"type": "rough", "min": [-1.0, -1.5], "max": [3.0, 1.5], "amplitude": 0.03, "seed": 3, "cell": 0.06}]


def test_envelope_equation_1():
    p = FilterParams(sole=G1_SOLE, kappa=1.0)
    a, b, c = envelope(np.array([0.0, np.pi / 2]), p)
    np.testing.assert_allclose(a, [0.055, 0.035])
    np.testing.assert_allclose(b, [0.125, 0.035])
    np.testing.assert_allclose(c, [0.035, 0.125])


@pytest.mark.parametrize("features", [STAIRS, SLOPE, ROUGH], ids=["stairs", "slope", "rough"])
@pytest.mark.parametrize("c2", ["planar", "paper"])
@pytest.mark.parametrize("patch", [3, 5])
def test_vectorised_matches_reference(features, c2, patch, rng):
    filt, _terrain = make_filter(features, c2=c2, patch=patch)
    n = 300
    x, y = rng.uniform(-0.5, 2.5, n), rng.uniform(-1.0, 1.0, n)
    yaw, syaw, sh = rng.uniform(-0.6, 0.6, n), rng.uniform(-np.pi, np.pi, n), rng.uniform(0, 0.3, n)
    res = filt.evaluate(x, y, yaw, syaw, sh)
    for i in range(n):
        ref = evaluate_one(filt.hm, filt.params, x[i], y[i], yaw[i], syaw[i], sh[i])
        got = res.record(i)
        for key in ("accepted", "c1", "c2", "c3"):
            assert got[key] == ref[key], (i, key, got, ref)
        assert got["z"] == pytest.approx(ref["z"])


def test_table_iii_stairs_level_tread():
    filt, _ = make_filter(STAIRS)
    r = filt.evaluate(0.45, 0.0, 0.0, 0.0, stance_height=0.12)  # centre of tread 2, stance on tread 1
    assert r.record() == {"accepted": True, "c1": True, "c2": True, "c3": True, "z": pytest.approx(0.24), "reasons": []}


def test_table_iii_slope_admitted_by_c2():
    filt, terrain = make_filter(SLOPE)
    r = filt.evaluate(1.0, 0.0, 0.0, 0.0, stance_height=float(terrain.height(0.8, 0.0)))
    assert (bool(r.c1), bool(r.c2), bool(r.c3), bool(r.accepted)) == (False, True, True, True)
    # Yawed feet and a stance frame turned across the slope are still a steady incline.
    r = filt.evaluate(1.0, 0.1, 0.3, 0.7, stance_height=float(terrain.height(0.9, 0.0)))
    assert bool(r.c2) and bool(r.accepted)


def test_table_iii_rough_ground_admitted_by_c1(rng):
    filt, _ = make_filter(ROUGH)
    n = 4000
    r = filt.evaluate(rng.uniform(0, 2, n), rng.uniform(-1, 1, n), rng.uniform(-0.4, 0.4, n), 0.0, 0.015)
    only_c1 = r.accepted & r.c1 & ~r.c2
    # Bumpy patches that are not planar but stay inside the level band are admitted by C1 alone.
    assert only_c1.sum() > 0.05 * n
    assert np.all(r.c1[r.accepted & ~r.c2])


def test_stair_nosing_straddle_rejected_by_planar_c2_not_by_paper_c2():
    # The sole centre 3 cm past the first nosing: heel on the ground, toes on the tread.
    planar, _ = make_filter(STAIRS)
    r = planar.evaluate(0.03, 0.0, 0.0, 0.0, 0.0)
    assert r.record()["accepted"] is False and r.reason_names() == ["c1", "c2"]
    paper, _ = make_filter(STAIRS, c2="paper")
    assert paper.evaluate(0.03, 0.0, 0.0, 0.0, 0.0).record()["accepted"] is True  # the literal eq. 4 flaw


def test_cliff_rejected_by_c3():
    filt, _ = make_filter([{"type": "box", "center": [1.0, 0.0], "size": [0.8, 0.8], "height": 0.4}])
    r = filt.evaluate(1.0, 0.0, 0.0, 0.0, stance_height=0.0)
    assert r.record()["reasons"] == ["c3"] and bool(r.c1)
    # The same box top from a stance on the box is fine.
    assert filt.evaluate(1.0, 0.0, 0.0, 0.0, stance_height=0.4).record()["accepted"] is True


def test_edges_and_yawed_feet():
    feats = [{"type": "box", "center": [1.0, 0.5], "size": [2.0, 1.0], "height": 0.1}]  # edge along x at y = 0
    filt, _ = make_filter(feats)
    # Foot 6 cm from the edge: the straight sole clears it, a foot turned by 0.5 rad does not.
    assert filt.evaluate(1.0, 0.06 + 0.0, 0.0, 0.0, 0.1).record()["accepted"] is True
    turned = filt.evaluate(1.0, 0.06, 0.5, 0.0, 0.1).record()
    assert turned["accepted"] is False and turned["reasons"] == ["c1", "c2"]
    # Half the sole over the edge.
    assert filt.evaluate(1.0, 0.0, 0.0, 0.0, 0.1).record()["reasons"] == ["c1", "c2"]


def test_patch_follows_stance_frame():
    """Turning the terrain, the candidate and the stance frame together leaves every verdict unchanged."""
    rng = np.random.default_rng(1)
    box = {"type": "box", "center": [0.5, 0.2], "size": [0.6, 0.4], "height": 0.08, "yaw": 0.0}
    turned = {**box, "center": [-0.2, 0.5], "yaw": np.pi / 2}
    f0, _ = make_filter([box])
    f1, _ = make_filter([turned])
    n = 500
    x, y = rng.uniform(0.0, 1.0, n), rng.uniform(-0.3, 0.7, n)
    yaw, syaw = rng.uniform(-0.4, 0.4, n), rng.uniform(-0.3, 0.3, n)
    r0 = f0.evaluate(x, y, yaw, syaw, 0.0)
    r1 = f1.evaluate(-y, x, yaw, syaw + np.pi / 2, 0.0)
    # Grid quantisation differs between the two, so allow the odd disagreement right on an edge.
    assert np.mean(r0.accepted == r1.accepted) > 0.97
    assert 0.1 < r0.accepted.mean() < 0.9


def test_off_map_rejected():
    filt, _ = make_filter([])
    rec = filt.evaluate(2.95, 0.0).record()
    assert rec["accepted"] is False and "off_map" in rec["reasons"]


def test_denser_patch_sees_small_riser():
    feats = [{"type": "box", "center": [1.07, 0.0], "size": [0.08, 1.0], "height": 0.03}]  # a 3 cm ridge
    assert make_filter(feats)[0].evaluate(1.0, 0.0).record()["accepted"] is True  # falls between 3×3 samples
    assert make_filter(feats, patch=7)[0].evaluate(1.0, 0.0).record()["accepted"] is False


def test_sampler_picks_largest_accepted_height_change():
    filt, _ = make_filter(STAIRS)
    rng = np.random.default_rng(0)
    e = 64
    out = sample_footholds(filt, rng, np.tile([-0.25, -0.12], (e, 1)), np.zeros(e), np.zeros(e), np.ones(e, bool))
    assert out.found.all()
    res = filt.evaluate(out.x, out.y, out.yaw_rel, 0.0, 0.0)
    assert res.accepted.all()
    assert np.mean(out.z > 0.05) > 0.7  # a step up is preferred whenever one was drawn
    # Nothing acceptable: every candidate over a pit.
    pit, _ = make_filter([{"type": "gap", "center": [0.5, 0.0], "length": 2.0, "width": 3.0, "floor": -1.0}])
    none = sample_footholds(pit, rng, np.tile([0.2, 0.0], (4, 1)), np.zeros(4), np.zeros(4), np.ones(4, bool), SamplerRanges(forward=(0.1, 0.3)))
    assert not none.found.any() and np.isnan(none.x).all()


@pytest.mark.parametrize("features", [STAIRS, SLOPE, ROUGH], ids=["stairs", "slope", "rough"])
@pytest.mark.parametrize("c2", ["planar", "paper"])
@pytest.mark.parametrize("patch", [3, 5, 7])
def test_compiled_batch_path_is_the_numpy_form(features, c2, patch, rng):
    """`evaluate_rows`' compiled loop (`footholds.kernels`) gives the numpy form's heights and
    verdicts (C1 ∨ C2, C3, off the map) bit for bit."""
    filt, _terrain = make_filter(features, c2=c2, patch=patch)
    offsets = filt.patch_offsets(np.linspace(-0.6, 0.6, 7))
    n = 400
    x, y = rng.uniform(-1.2, 3.2, n), rng.uniform(-1.8, 1.8, n)  # partly off the map
    rows = rng.integers(0, 7, n)
    for syaw, sh in ((0.0, 0.0), (0.7, 0.12), (-2.5, 0.3)):
        cs, sn = np.cos(syaw), np.sin(syaw)
        got = filt._rows_compiled(x, y, offsets, rows, cs, sn, sh)
        want = filt._rows_numpy(x, y, offsets, rows, cs, sn, sh)
        for a, b in zip(got, want, strict=True):
            assert a.dtype == b.dtype and a.shape == b.shape and np.array_equal(a, b, equal_nan=a.dtype.kind == "f")
        assert got[3].any() and got[1].any() and not got[1].all() and not got[2].all()
