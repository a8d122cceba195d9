"""The terrain's features as MuJoCo geoms, added to an `MjSpec`.

Exact solids where a feature has one (boxes for stairs, boxes, the ground; a convex wedge mesh
for slopes), a close polygon where MuJoCo's contact with the exact solid is not sound (stones:
see `stone_polygon_radius`) and height fields where the surface is sampled (rough,
heightfield). Every solid reaches down to a common bottom below the lowest surface, so the scene
is the union of solids over a ground at z = 0 that gaps cut out.

MuJoCo cannot subtract geometry. Gaps are the one lowering feature built in: they remove their
rectangle from the ground, and they must be axis-aligned (yaw a multiple of 90°) for that. Any
other case where a later feature lowers an earlier one is refused by `check_union`, which compares
the union of solids with the terrain's own height at every map cell away from edges.

Height fields and the contact cap: MuJoCo keeps at most `MAX_CONTACTS_PER_PAIR` contacts per geom
pair and drops the rest without a warning. A box sole over a height field gets about one contact
per triangle it presses on, so over cells much finer than the sole it loses part of its support
(on `scenarios/rough.yaml` at 0.01 m cells a sole pair sat at the cap on 122 of the 283 ticks
before the fall, at 0.02 m on 93 of 819; where contacts are dropped the sole sinks, rocks and
spins). `hfield_spacing_for_box` gives the finest spacing at which a sole stays well below the
cap, and `TerrainStyle.hfield_min_spacing` applies it.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import pairwise
from typing import TYPE_CHECKING

import mujoco
import numpy as np

from ..scenario import (
    BoxFeature,
    GapFeature,
    HeightfieldFeature,
    RoughFeature,
    SlopeFeature,
    StairsFeature,
    StonesFeature,
)
from .features import footprint, heightfield_extent
from .heightmap import HeightMap
from .terrain import Terrain

if TYPE_CHECKING:
    from ..robots.config import SoleConfig

#: MuJoCo's mjMAXCONPAIR: the most contacts one geom pair produces in one collision pass.
MAX_CONTACTS_PER_PAIR = 50


def hfield_spacing_for_box(length: float, width: float, budget: float = 0.7 * MAX_CONTACTS_PER_PAIR) -> float:
    """Finest height-field spacing (m, a multiple of 5 mm) at which a box footprint of ``length`` ×
    ``width`` (m) flat on the field covers at most ``budget`` triangles, 2 (length/s + 1)(width/s + 1):
    one contact each, below MuJoCo's per-pair cap (measured: a 0.18 × 0.07 m sole at 0.04 m
    reached 35 contacts on rough ground)."""
    s = 0.005
    while 2.0 * (length / s + 1.0) * (width / s + 1.0) > budget:
        s += 0.005
    return round(s, 3)


class TerrainSceneError(ValueError):
    """The terrain cannot be built as MuJoCo solids; the message names the feature."""


@dataclass(frozen=True)
class TerrainStyle:
    """Contact and look of terrain geoms."""

    friction: float = 1.0
    rgba: tuple[float, float, float, float] = (0.62, 0.6, 0.55, 1.0)
    feature_rgba: tuple[float, float, float, float] = (0.45, 0.55, 0.7, 1.0)
    contype: int = 1
    conaffinity: int = 1
    #: Metres of solid below the lowest surface of the scene.
    depth: float = 0.1
    #: Margin (m) the ground extends past the mapped rectangle.
    ground_margin: float = 2.0
    #: Height-field samples at least this far apart (m; `hfield_spacing_for_box` of the robot's sole).
    hfield_min_spacing: float = 0.0
    #: Each cylindrical stone is built as a convex mesh prism on a regular polygon of this many sides
    #: and the circle's area (`stone_polygon_radius`); 0 builds a MuJoCo cylinder.
    stone_sides: int = 24


def sole_terrain_style(sole: SoleConfig) -> TerrainStyle:
    """The default style with the height-field spacing a robot's sole needs (``sole``: a robot
    config's ``feet.sole``; a box collision spans its rectangle, spheres need no coarsening)."""
    if sole.collision.shape != "box":
        return TerrainStyle()
    return TerrainStyle(hfield_min_spacing=hfield_spacing_for_box(sole.l_r + sole.l_f, 2.0 * sole.w))


def stone_polygon_radius(radius: float, sides: int) -> float:
    """Circumradius of the regular polygon of ``sides`` sides with the area of a stone of
    ``radius`` (24 sides: corners 0.6 % outside the circle, edge midpoints 0.3 % inside).

    Why not the cylinder: MuJoCo collides a box with a cylinder by general convex collision, and a
    sole pressed on a stone's top near its edge now and then gets contacts along the sole's length
    with a false penetration of centimetres, carrying hundreds of newtons that shove the stance foot.
    With σ 0.025 rad of joint-target noise the model-based expert fell on
    ``scenarios/stepping_stones.yaml`` in 19 of 20 runs on cylinders and 8 of 20 on this prism
    (seeds 14400–14419; three turned boxes, whose overlapping contacts triple the contact stiffness:
    10 of 20, and more reset-noise falls). The prism's contacts with a sole come out vertical."""
    k = float(sides)
    return radius * float(np.sqrt(2.0 * np.pi / (k * np.sin(2.0 * np.pi / k))))


def _surface(style: TerrainStyle, rgba) -> dict:
    """The keywords every terrain geom takes: its colour, the style's friction and collision bits."""
    return {"rgba": list(rgba), "friction": [style.friction, 0.005, 0.0001], "contype": style.contype, "conaffinity": style.conaffinity}


def _hfield_spacing(fine: float, style: TerrainStyle, period: float) -> float:
    """``fine`` (m), or where that is finer than ``style.hfield_min_spacing`` the spacing nearest
    above it that keeps the nodes of the surface's lattice (``period``: a rough feature's cell, a
    heightfield's resolution) on the field's nodes: period / k or period · k, k whole."""
    m = style.hfield_min_spacing
    if fine >= m:
        return fine
    return period / np.floor(period / m + 1e-9) if period >= m else period * np.ceil(m / period - 1e-9)


def _quat_yaw(yaw: float) -> list[float]:
    return [float(np.cos(yaw / 2)), 0.0, 0.0, float(np.sin(yaw / 2))]


def _yaw_is_axis_aligned(yaw: float) -> bool:
    r = np.mod(yaw, np.pi / 2)
    return bool(min(r, np.pi / 2 - r) < 1e-9)


def _gap_rect(f: GapFeature) -> tuple[float, float, float, float]:
    swap = abs(np.sin(f.yaw)) > 0.5
    hx, hy = (f.width / 2, f.length / 2) if swap else (f.length / 2, f.width / 2)
    return f.center[0] - hx, f.center[1] - hy, f.center[0] + hx, f.center[1] + hy


def ground_rectangles(extent: tuple[float, float, float, float], holes: list[tuple[float, float, float, float]]) -> list[tuple[float, float, float, float]]:
    """Cover `extent` minus the `holes` with axis-aligned rectangles (x0, y0, x1, y1).

    The breakpoints of all rectangles cut the extent into cells; cells outside every hole are kept
    and merged along x into strips.
    """
    x0, y0, x1, y1 = extent
    xs = sorted({x0, x1, *(np.clip(h[0], x0, x1) for h in holes), *(np.clip(h[2], x0, x1) for h in holes)})
    ys = sorted({y0, y1, *(np.clip(h[1], y0, y1) for h in holes), *(np.clip(h[3], y0, y1) for h in holes)})
    out: list[tuple[float, float, float, float]] = []
    for ya, yb in pairwise(ys):
        run: list[float] | None = None
        for xa, xb in pairwise(xs):
            cx, cy = (xa + xb) / 2, (ya + yb) / 2
            solid = not any(h[0] <= cx <= h[2] and h[1] <= cy <= h[3] for h in holes)
            if solid and run is None:
                run = [xa, xb]
            elif solid:
                run[1] = xb
            elif run is not None:
                out.append((run[0], ya, run[1], yb))
                run = None
        if run is not None:
            out.append((run[0], ya, run[1], yb))
    return [r for r in out if r[2] - r[0] > 1e-9 and r[3] - r[1] > 1e-9]


def _add_box(spec: mujoco.MjSpec, name: str, cx: float, cy: float, hx: float, hy: float, top: float, bottom: float, yaw: float, rgba, style: TerrainStyle) -> None:
    spec.worldbody.add_geom(
        name=name,
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[hx, hy, (top - bottom) / 2],
        pos=[cx, cy, (top + bottom) / 2],
        quat=_quat_yaw(yaw),
        **_surface(style, rgba),
    )


def _add_hfield(spec: mujoco.MjSpec, name: str, terrain: Terrain, rect: tuple[float, float, float, float], res: float, bottom: float, rgba, style: TerrainStyle) -> None:
    x0, y0, x1, y1 = rect
    ncol = max(2, round((x1 - x0) / res) + 1)
    nrow = max(2, round((y1 - y0) / res) + 1)
    gx, gy = np.meshgrid(np.linspace(x0, x1, ncol), np.linspace(y0, y1, nrow))
    z = terrain.height(gx, gy)
    zmin, zmax = float(z.min()), float(z.max())
    span = max(zmax - zmin, 1e-6)
    spec.add_hfield(
        name=name,
        size=[(x1 - x0) / 2, (y1 - y0) / 2, span, max(zmin - bottom, 1e-3)],
        nrow=nrow,
        ncol=ncol,
        userdata=((z - zmin) / span).ravel().tolist(),  # row 0 is the lowest y
    )
    spec.worldbody.add_geom(
        name=name,
        type=mujoco.mjtGeom.mjGEOM_HFIELD,
        hfieldname=name,
        pos=[(x0 + x1) / 2, (y0 + y1) / 2, zmin],
        **_surface(style, rgba),
    )


def union_height(terrain: Terrain, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Height of the union of the solids `add_terrain` builds (ground minus gaps, then solids)."""
    x, y = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float))
    z = np.zeros(x.shape)
    for f in terrain.features:
        if isinstance(f, GapFeature):
            # The gap removes ground only; its floor is a solid of its own.
            fp = footprint(f, x, y, terrain.heightfields)
            z = np.where(fp.mask & (z == 0.0), f.floor, z)
    for f in terrain.features:
        if isinstance(f, (GapFeature, RoughFeature, HeightfieldFeature)):
            continue
        fp = footprint(f, x, y, terrain.heightfields)
        z = np.where(fp.mask, np.maximum(z, fp.values), z)
    return z


def _sampled_mask(terrain: Terrain, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    m = np.zeros(np.shape(x), bool)
    for f in terrain.features:
        if isinstance(f, (RoughFeature, HeightfieldFeature)):
            m |= footprint(f, x, y, terrain.heightfields).mask
    return m


def check_union(terrain: Terrain, hm: HeightMap, tol: float = 1e-6) -> None:
    """Refuse a terrain whose MuJoCo solids would not reproduce its surface away from edges."""
    gx, gy = hm.cell_centres()
    bad = (np.abs(union_height(terrain, gx, gy) - hm.grid) > tol) & ~hm.edge & ~_sampled_mask(terrain, gx, gy)
    if bad.any():
        j, i = np.argwhere(bad)[0]
        px, py = float(gx[j, i]), float(gy[j, i])
        culprits = [k for k, f in enumerate(terrain.features) if footprint(f, np.array(px), np.array(py), terrain.heightfields).mask]
        raise TerrainSceneError(
            f"terrain at ({px:.3f}, {py:.3f}): features {culprits} lower an earlier surface, which MuJoCo solids cannot carve (only axis-aligned gaps cut the ground); reorder or use a heightfield"
        )


def add_terrain(spec: mujoco.MjSpec, terrain: Terrain, hm: HeightMap | None = None, style: TerrainStyle = TerrainStyle()) -> None:
    """Add the terrain's geoms (named `terrain/...`) to the world body of `spec`."""
    hm = hm or terrain.heightmap()
    check_union(terrain, hm)
    bottom = min(0.0, float(np.min(hm.grid)), *(f.floor for f in terrain.features if isinstance(f, GapFeature))) - style.depth
    x0, y0, x1, y1 = hm.extent
    m = style.ground_margin
    holes = []
    for k, f in enumerate(terrain.features):
        if isinstance(f, GapFeature):
            if not _yaw_is_axis_aligned(f.yaw):
                raise TerrainSceneError(f"terrain.features.{k}: a gap's yaw must be a multiple of 90° for MuJoCo ({f.yaw})")
            holes.append(_gap_rect(f))
    for n, (ax, ay, bx, by) in enumerate(ground_rectangles((x0 - m, y0 - m, x1 + m, y1 + m), holes)):
        _add_box(spec, f"terrain/ground_{n}", (ax + bx) / 2, (ay + by) / 2, (bx - ax) / 2, (by - ay) / 2, 0.0, bottom, 0.0, style.rgba, style)
    for k, f in enumerate(terrain.features):
        name = f"terrain/f{k}_{f.type}"
        if isinstance(f, GapFeature):
            _add_box(spec, name, f.center[0], f.center[1], f.length / 2, f.width / 2, f.floor, bottom, f.yaw, style.rgba, style)
        elif isinstance(f, BoxFeature):
            _add_box(spec, name, f.center[0], f.center[1], f.size[0] / 2, f.size[1] / 2, f.height, bottom, f.yaw, style.feature_rgba, style)
        elif isinstance(f, StairsFeature):
            c, s = np.cos(f.yaw), np.sin(f.yaw)
            for n in range(1, f.steps + 1):
                u = (n - 0.5) * f.tread
                _add_box(spec, f"{name}_{n}", f.start[0] + c * u, f.start[1] + s * u, f.tread / 2, f.width / 2, n * f.riser, bottom, f.yaw, style.feature_rgba, style)
        elif isinstance(f, StonesFeature):
            if style.stone_sides > 0:  # the polygon's corners (x, y), the same for every stone of the feature
                ang = np.arange(style.stone_sides) * (2.0 * np.pi / style.stone_sides)
                corners = stone_polygon_radius(f.radius, style.stone_sides) * np.stack([np.cos(ang), np.sin(ang)], axis=1)
            for n, (cx, cy, top) in enumerate(f.centers):
                if style.stone_sides > 0:
                    verts = [(x, y, z) for x, y in corners for z in (bottom - top, 0.0)]  # the top at the geom's origin
                    spec.add_mesh(name=f"{name}_{n}", uservert=np.asarray(verts, float).ravel().tolist())
                    spec.worldbody.add_geom(
                        name=f"{name}_{n}",
                        type=mujoco.mjtGeom.mjGEOM_MESH,
                        meshname=f"{name}_{n}",
                        pos=[cx, cy, top],
                        **_surface(style, style.feature_rgba),
                    )
                    continue
                spec.worldbody.add_geom(
                    name=f"{name}_{n}",
                    type=mujoco.mjtGeom.mjGEOM_CYLINDER,
                    size=[f.radius, (top - bottom) / 2, 0],
                    pos=[cx, cy, (top + bottom) / 2],
                    **_surface(style, style.feature_rgba),
                )
        elif isinstance(f, SlopeFeature):
            top = f.length * np.tan(np.radians(f.angle_deg))
            w = f.width / 2
            verts = [(0, -w, bottom), (0, w, bottom), (0, -w, 0), (0, w, 0), (f.length, -w, bottom), (f.length, w, bottom), (f.length, -w, top), (f.length, w, top)]
            spec.add_mesh(name=name, uservert=np.asarray(verts, float).ravel().tolist())
            spec.worldbody.add_geom(
                name=name,
                type=mujoco.mjtGeom.mjGEOM_MESH,
                meshname=name,
                pos=[f.start[0], f.start[1], 0.0],
                quat=_quat_yaw(f.yaw),
                **_surface(style, style.feature_rgba),
            )
        elif isinstance(f, RoughFeature):
            _add_hfield(spec, name, terrain, (*f.min, *f.max), _hfield_spacing(hm.resolution / 2, style, f.cell), bottom, style.rgba, style)
        elif isinstance(f, HeightfieldFeature):
            ext = heightfield_extent(f, terrain.heightfields[id(f)])
            _add_hfield(spec, name, terrain, ext, _hfield_spacing(f.resolution, style, f.resolution), bottom, style.feature_rgba, style)


def terrain_spec(terrain: Terrain, hm: HeightMap | None = None) -> mujoco.MjSpec:
    """A spec holding only the terrain (tests, previews)."""
    spec = mujoco.MjSpec()
    add_terrain(spec, terrain, hm)
    return spec
