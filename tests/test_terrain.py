import mujoco
import numpy as np
import pytest

from strider_plan.scenario import ScenarioError, load_scenario
from strider_plan.terrain.mujoco_scene import TerrainSceneError, ground_rectangles, terrain_spec
from strider_plan.terrain.terrain import Terrain

from .conftest import SCENARIOS, make_terrain


def test_feature_semantics():
    t = make_terrain(
        [
            {"type": "stairs", "start": [0.0, 0.0], "width": 1.0, "steps": 3, "tread": 0.3, "riser": 0.1},
            {"type": "box", "center": [1.2, 0.0], "size": [0.4, 1.0], "height": 0.3},
            {"type": "gap", "center": [1.6, 0.0], "length": 0.2, "width": 3.0, "floor": -0.5},
        ]
    )
    x = np.array([-0.1, 0.05, 0.35, 0.65, 0.95, 1.2, 1.6, 2.0])
    np.testing.assert_allclose(t.height(x, np.zeros_like(x)), [0, 0.1, 0.2, 0.3, 0.0, 0.3, -0.5, 0.0])  # nothing past the last tread
    assert t.height(0.45, 0.6) == 0.0  # outside the stairs' width


def test_yawed_stairs_climb_along_yaw():
    t = make_terrain([{"type": "stairs", "start": [0.0, 0.0], "yaw": np.pi / 2, "width": 1.0, "steps": 2, "tread": 0.3, "riser": 0.1}])
    assert t.height(0.0, 0.45) == pytest.approx(0.2)
    assert t.height(0.6, 0.1) == 0.0  # beside the flight (|v| > width / 2)


def test_slope_and_rough():
    t = make_terrain(
        [
            {"type": "slope", "start": [0.0, 0.0], "length": 1.0, "width": 1.0, "angle_deg": 10},
            {"type": "rough", "min": [-1.0, 0.8], "max": [1.0, 1.4], "amplitude": 0.02, "seed": 1},
        ]
    )
    assert t.height(0.5, 0.0) == pytest.approx(0.5 * np.tan(np.radians(10)))
    z = t.height(np.linspace(-1, 1, 200), np.full(200, 1.0))
    assert 0.0 <= z.min() and z.max() <= 0.02 and z.std() > 0.001


def test_conservative_lookup_never_above_support():
    t = make_terrain([{"type": "box", "center": [0.5, 0.0], "size": [0.4, 0.4], "height": 0.2}])
    hm = t.heightmap()
    _gx, _gy = hm.cell_centres()
    # Near the box rim the conservative height takes the lower neighbour ...
    assert hm.lookup(0.305, 0.0) == pytest.approx(0.0)
    # ... and it is never above the exact surface anywhere.
    assert np.all(hm.conservative <= hm.grid + 1e-12)
    # Off the map reads NaN.
    assert np.isnan(hm.lookup(100.0, 0.0))


def test_slope_is_not_an_edge():
    t = make_terrain([{"type": "slope", "start": [0.0, 0.0], "length": 1.5, "width": 1.0, "angle_deg": 20}])
    hm = t.heightmap()
    assert hm.lookup(0.75, 0.0) == pytest.approx(hm.lookup_exact(0.75, 0.0))


def test_ground_rectangles_cover_extent_minus_holes():
    rects = ground_rectangles((0, 0, 4, 2), [(1, -1, 1.5, 3), (3, 0.5, 3.5, 1.0)])
    area = sum((r[2] - r[0]) * (r[3] - r[1]) for r in rects)
    assert area == pytest.approx(8 - 0.5 * 2 - 0.25)


def _ray_heights(model, data, xs, ys):
    out = []
    gid = np.zeros(1, np.int32)
    for x, y in zip(xs, ys):
        d = mujoco.mj_ray(model, data, np.array([x, y, 5.0]), np.array([0.0, 0.0, -1.0]), None, 1, -1, gid)
        out.append(5.0 - d if d >= 0 else np.nan)
    return np.array(out)


@pytest.mark.parametrize("name", ["stairs_box", "stepping_stones", "slope", "rough", "gap", "trash_pedal"])
def test_mujoco_scene_matches_heightmap(name, rng):
    scen = load_scenario(SCENARIOS / f"{name}.yaml")
    terrain = Terrain.from_scenario(scen)
    hm = terrain.heightmap()
    model = terrain_spec(terrain, hm).compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    x0, y0, x1, y1 = hm.extent
    xs, ys = rng.uniform(x0, x1, 400), rng.uniform(y0, y1, 400)
    # Away from edges: the cell and its neighbours are not edge cells.
    flat = hm.flat_index(xs, ys)
    far = ~np.asarray(np.lib.stride_tricks.sliding_window_view(np.pad(hm.edge, 3), (7, 7)).any(axis=(-2, -1)).ravel()[flat])
    assert far.sum() > 100
    z_ray = _ray_heights(model, data, xs[far], ys[far])
    np.testing.assert_allclose(z_ray, terrain.height(xs[far], ys[far]), atol=2e-3)


def test_lowering_a_raised_feature_is_refused():
    t = make_terrain(
        [
            {"type": "box", "center": [0.5, 0.0], "size": [1.0, 1.0], "height": 0.3},
            {"type": "box", "center": [0.5, 0.0], "size": [0.4, 0.4], "height": 0.1},
        ]
    )
    with pytest.raises(TerrainSceneError, match="lower an earlier surface"):
        terrain_spec(t)


def test_bad_heightfield_file(tmp_path):
    np.save(tmp_path / "h.npy", np.zeros(5))
    (tmp_path / "s.yaml").write_text("name: s\nterrain: {size: [2, 2], origin: [-1, -1], features: [{type: heightfield, file: h.npy, origin: [0, 0], resolution: 0.1}]}\n")
    with pytest.raises(ScenarioError, match=r"terrain.features.0.file: .*2-D"):
        Terrain.from_scenario(load_scenario(tmp_path / "s.yaml"))


def test_heightfield_feature(tmp_path):
    grid = np.add.outer(np.linspace(0, 0.1, 11), np.zeros(21))  # rises along y
    np.save(tmp_path / "h.npy", grid)
    (tmp_path / "s.yaml").write_text("name: s\nterrain: {size: [3, 3], origin: [-1, -1], features: [{type: heightfield, file: h.npy, origin: [0, 0], resolution: 0.1}]}\n")
    t = Terrain.from_scenario(load_scenario(tmp_path / "s.yaml"))
    assert t.height(1.0, 0.5) == pytest.approx(0.05)
    assert t.height(-0.5, 0.5) == 0.0
    model = terrain_spec(t).compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    assert _ray_heights(model, data, [1.0], [0.55])[0] == pytest.approx(0.055, abs=1e-3)


def test_hfield_spacing_keeps_a_sole_below_the_contact_cap():
    from strider_plan.terrain.mujoco_scene import MAX_CONTACTS_PER_PAIR, TerrainStyle, _hfield_spacing, hfield_spacing_for_box

    s = hfield_spacing_for_box(0.18, 0.07)  # the G1 sole
    assert s == pytest.approx(0.04)
    assert 2 * (0.18 / s + 1) * (0.07 / s + 1) <= 0.7 * MAX_CONTACTS_PER_PAIR
    style = TerrainStyle(hfield_min_spacing=s)
    assert _hfield_spacing(0.01, style, 0.15) == pytest.approx(0.05)  # a rough lattice: cell / 3
    assert _hfield_spacing(0.01, style, 0.05) == pytest.approx(0.05)  # exactly the cell
    assert _hfield_spacing(0.01, style, 0.01) == pytest.approx(0.04)  # a heightfield: 4 of its samples
    assert _hfield_spacing(0.06, style, 0.06) == 0.06  # coarse already


#: A G1 sole's collision box (half sizes) pressed into a stone's top (0.2 m radius, top 0.09 m,
#: centred at the origin), its far end 2 cm past the edge: the pose from an expert run on
#: stepping_stones (seed 14400, σ 0.025 rad target noise, t 8.94 s) where the cylinder's contact
#: came out along the sole's length with 16 cm of penetration.
SOLE_HALF = [0.09, 0.035, 0.01]
SOLE_POS = [-0.1249, -0.0392, 0.0869]
SOLE_MAT = [0.8371, -0.5463, 0.0285, 0.5398, 0.8334, 0.1182, -0.0884, -0.0836, 0.9926]


def _sole_on_stone(style) -> tuple[np.ndarray, np.ndarray]:
    """Contact normals and distances of that sole on one stone built with ``style``."""
    from strider_plan.terrain.mujoco_scene import add_terrain

    t = make_terrain([{"type": "stones", "radius": 0.2, "centers": [[0.0, 0.0, 0.09]]}])
    spec = mujoco.MjSpec()
    add_terrain(spec, t, style=style)
    body = spec.worldbody.add_body(name="sole")
    body.add_freejoint()
    body.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=SOLE_HALF)
    model = spec.compile()
    data = mujoco.MjData(model)
    data.qpos[:3] = SOLE_POS
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.array(SOLE_MAT, float))
    data.qpos[3:7] = q
    mujoco.mj_forward(model, data)
    return np.array([data.contact[i].frame[:3] for i in range(data.ncon)]), np.array([data.contact[i].dist for i in range(data.ncon)])


def test_stones_are_polygon_prisms_of_the_circles_area_with_sound_contacts():
    """A stone is a convex prism on a 24-gon of the circle's area: the sole gets contacts that push
    straight up where MuJoCo's box-cylinder collision pushes it along its length with a deep false
    penetration."""
    from strider_plan.terrain.mujoco_scene import TerrainStyle, stone_polygon_radius

    R, k = stone_polygon_radius(0.2, 24), 24
    assert 0.5 * k * R**2 * np.sin(2 * np.pi / k) == pytest.approx(np.pi * 0.2**2)
    assert 0.2 * 0.996 < R * np.cos(np.pi / k) < 0.2 < R < 0.2 * 1.007
    n, dist = _sole_on_stone(TerrainStyle())
    assert len(n) >= 2 and np.all(np.abs(n[:, 2]) > 0.99) and dist.min() > -0.03
    n_cyl, dist_cyl = _sole_on_stone(TerrainStyle(stone_sides=0))  # the cylinder: what the prism avoids
    assert np.all(np.abs(n_cyl[:, 2]) < 0.2) and dist_cyl.min() < -0.1
