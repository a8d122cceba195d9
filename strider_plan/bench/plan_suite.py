"""The generated planning suite: seeded problems over stairs, stepping stones, gaps, slopes, rough
ground, narrow corridors and mixed courses of 3–8 m, including problems with no solution.

Each problem is a scenario document (docs/scenario.md) plus a pelvis goal and whether a
plan exists *by construction*: unsolvable problems span the whole map width with something no
step can pass — a gap far wider than any step (≥ 0.8 m, the longest step is ≈ 0.57 m), a run of
missing stepping stones (≥ 1.4 m), or a cliff higher than C3's z_max — so "no plan" is the only
right answer; solvable ones keep every feature inside the step model with margin.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

#: Map half-width (m) and margin past the goal (m).
HALF_WIDTH = 1.5
#: Features spanning the map's width use this (m), a little more than the map.
FULL = 3.2


#: Height of the suite's walls (m): twice the highest swing apex, so no foot passes over one.
WALL = 0.8

Offset = tuple[float, float, float]


@dataclass(frozen=True)
class Problem:
    name: str
    category: str
    scenario: dict
    goal: tuple[float, float, float]
    solvable: bool
    length: float  # straight-line start-goal distance (m)
    #: Start feet (left, right) as (dx, dy, dyaw) offsets from the nominal stance in the pelvis
    #: frame; None: the nominal stance under the scenario's start pose.
    start_feet: tuple[Offset, Offset] | None = None
    #: The problem this one is a noisy-start twin of ("" for none).
    twin_of: str = ""


def start_stance(planner: object, problem: Problem) -> object:
    """The problem's start stance (a `planning.Stance`) on `planner`'s map."""
    from ..planning.plan import Stance

    scen_start = problem.scenario["start"]
    stance = planner.stance_at(tuple(scen_start))  # type: ignore[attr-defined]
    if problem.start_feet is None:
        return stance
    yaw = float(scen_start[2])
    c, s = np.cos(yaw), np.sin(yaw)
    feet = []
    for f, (dx, dy, dyaw) in zip((stance.left, stance.right), problem.start_feet):
        feet.append(planner.foot_at(f.x + c * dx - s * dy, f.y + s * dx + c * dy, f.yaw + dyaw))  # type: ignore[attr-defined]
    return Stance(*feet)


def scenario_document(name: str, features: list[dict], x_max: float, x_min: float = -1.0) -> dict:
    """The scenario document of a course: its features on a map from ``x_min`` past ``x_max``, start at the origin."""
    size_x = float(np.ceil((x_max - x_min + 0.8) / 0.02) * 0.02)
    return {"name": name, "robot": "g1", "start": [0.0, 0.0, 0.0], "terrain": {"resolution": 0.02, "size": [size_x, 2 * HALF_WIDTH], "origin": [x_min, -HALF_WIDTH], "features": features}}


def _u(rng: np.random.Generator, a: float, b: float) -> float:
    return float(rng.uniform(a, b))


def _stone_xs(x0: float, pit: float, d: float) -> np.ndarray:
    """Stone centres from 0.2 m after the pit's start to 0.2 m before its end, about `d` apart, so
    the first and last stones are one ordinary step from the ground on either side."""
    n = max(2, int(round((pit - 0.4) / d)) + 1)
    return np.linspace(x0 + 0.2, x0 + pit - 0.2, n)


def stairs_up(rng: np.random.Generator, yawed: bool) -> tuple[list[dict], tuple[float, float, float], bool, float]:
    n = int(rng.integers(3, 6))
    riser, tread = _u(rng, 0.08, 0.15), _u(rng, 0.28, 0.34)
    yaw = _u(rng, -0.3, 0.3) if yawed else 0.0
    xs = _u(rng, 1.0, 1.8)
    run = _u(rng, 3.0, 4.5 if yawed else 8.0) - xs
    run = max(run, n * tread + 0.6)
    c, s = np.cos(yaw), np.sin(yaw)
    land = run - n * tread + 0.8
    mid = xs + n * tread + 0.5 * land
    feats = [
        {"type": "stairs", "start": [xs, 0.0], "yaw": yaw, "width": _u(rng, 1.4, 2.0), "steps": n, "tread": tread, "riser": riser},
        {"type": "box", "center": [float(xs + (mid - xs) * c), float((mid - xs) * s)], "size": [land, 2.0], "height": n * riser, "yaw": yaw},
    ]
    goal = (float(xs + run * c), float(run * s), yaw)
    return feats, goal, True, float(np.hypot(*goal[:2]))


def stairs_down(rng: np.random.Generator) -> tuple[list[dict], tuple[float, float, float], bool, float]:
    n = int(rng.integers(3, 6))
    riser, tread = _u(rng, 0.08, 0.15), _u(rng, 0.28, 0.34)
    xp = _u(rng, 0.7, 1.5)
    feats = [
        {"type": "box", "center": [0.5 * (xp - 1.2), 0.0], "size": [xp + 1.2, FULL], "height": n * riser},
        {"type": "stairs", "start": [xp + n * tread, 0.0], "yaw": float(np.pi), "width": FULL, "steps": n, "tread": tread, "riser": riser},
    ]
    gx = max(_u(rng, 3.0, 8.0), xp + n * tread + 0.6)
    return feats, (gx, 0.0, 0.0), True, gx


def stones(rng: np.random.Generator, broken: bool) -> tuple[list[dict], tuple[float, float, float], bool, float]:
    xa, pit = _u(rng, 0.7, 1.0), _u(rng, 1.6, 3.0)
    d, lane, r = _u(rng, 0.28, 0.31), _u(rng, 0.12, 0.14), _u(rng, 0.16, 0.18)
    xs = _stone_xs(xa, pit, d)
    first = 1.0 if rng.random() < 0.5 else -1.0
    centers = [[float(x), float(first * lane * (1 if k % 2 == 0 else -1)), _u(rng, 0.0, 0.10)] for k, x in enumerate(xs)]
    if broken:  # five stones gone from the middle (≥ 1.4 m); a short pit may keep none
        k0 = max(len(centers) // 2 - 2, 0)
        centers = centers[:k0] + centers[k0 + 5 :]
    feats = [{"type": "gap", "center": [xa + 0.5 * pit, 0.0], "length": pit, "width": FULL, "floor": -0.5}]
    if centers:
        feats.append({"type": "stones", "centers": centers, "radius": r})
    gx = min(8.0, xa + pit + _u(rng, 0.5, 2.0))
    return feats, (gx, 0.0, 0.0), not broken, gx


def gap(rng: np.random.Generator, wide: bool) -> tuple[list[dict], tuple[float, float, float], bool, float]:
    gx = _u(rng, 3.0, 8.0)
    length = _u(rng, 0.8, 1.2) if wide else _u(rng, 0.06, 0.12)
    xg = _u(rng, 1.0, gx - 1.0)
    return [{"type": "gap", "center": [xg, 0.0], "length": length, "width": FULL, "floor": -1.0}], (gx, 0.0, 0.0), not wide, gx


def slope(rng: np.random.Generator) -> tuple[list[dict], tuple[float, float, float], bool, float]:
    xs, ln, ang, plat = _u(rng, 0.8, 1.5), _u(rng, 1.0, 2.0), _u(rng, 5.0, 12.0), _u(rng, 0.6, 1.2)
    top = ln * np.tan(np.radians(ang))
    feats = [
        {"type": "slope", "start": [xs, 0.0], "length": ln, "width": FULL, "angle_deg": ang},
        {"type": "box", "center": [xs + ln + 0.5 * plat, 0.0], "size": [plat, FULL], "height": float(top)},
        {"type": "slope", "start": [xs + 2 * ln + plat, 0.0], "length": ln, "width": FULL, "angle_deg": ang, "yaw": float(np.pi)},
    ]
    gx = min(8.0, xs + 2 * ln + plat + _u(rng, 0.4, 1.5))
    return feats, (gx, 0.0, 0.0), True, gx


def rough(rng: np.random.Generator) -> tuple[list[dict], tuple[float, float, float], bool, float]:
    gx = _u(rng, 3.0, 8.0)
    return (
        [{"type": "rough", "min": [0.5, -HALF_WIDTH], "max": [gx - 0.4, HALF_WIDTH], "amplitude": _u(rng, 0.015, 0.035), "seed": int(rng.integers(0, 10_000)), "cell": _u(rng, 0.10, 0.20)}],
        (gx, 0.0, 0.0),
        True,
        gx,
    )


def cliff(rng: np.random.Generator) -> tuple[list[dict], tuple[float, float, float], bool, float]:
    gx = _u(rng, 3.0, 8.0)
    xc = _u(rng, 1.2, gx - 0.8)
    wall = rng.random() < 0.5  # a wall to climb over, or a ledge the goal stands on
    h = _u(rng, 0.6, 1.2) if wall else _u(rng, 0.32, 0.6)
    # A wall is longer than any step (0.8 m ≥ the ≈ 0.57 m longest step plus the sole), so it is
    # unsolvable by reach as well as by C3, not just by the swing-height limit.
    length = _u(rng, 0.8, 1.2) if wall else (gx - xc) + 1.0
    return [{"type": "box", "center": [xc + 0.5 * length, 0.0], "size": [length, FULL], "height": h}], (gx, 0.0, 0.0), False, gx


def corridor(rng: np.random.Generator) -> tuple[list[dict], tuple[float, float, float], bool, float]:
    w = _u(rng, 0.45, 0.6)
    x0, l1 = 0.6, _u(rng, 1.0, 2.5)
    yaw2, l2 = _u(rng, 0.3, 0.55) * (1 if rng.random() < 0.5 else -1), _u(rng, 1.0, 2.0)
    xm = x0 + l1
    xe, ye = xm + l2 * np.cos(yaw2), l2 * np.sin(yaw2)
    feats = [
        {"type": "gap", "center": [0.5 * (x0 + xe), 0.0], "length": xe - x0, "width": FULL, "floor": -1.0},
        {"type": "box", "center": [x0 + 0.5 * l1 + 0.1, 0.0], "size": [l1 + 0.2 + w, w], "height": 0.0},
        {"type": "box", "center": [float(xm + 0.5 * l2 * np.cos(yaw2)), float(0.5 * ye)], "size": [l2 + w, w], "height": 0.0, "yaw": yaw2},
        {"type": "box", "center": [float(xe + 0.3), float(ye)], "size": [0.6 + w, w + 0.4], "height": 0.0},
    ]
    goal = (float(xe + 0.5), float(ye), 0.0)
    return feats, goal, True, float(np.hypot(*goal[:2]))


def _wall(x0: float, y0: float, x1: float, y1: float, thick: float, height: float = WALL) -> dict:
    """A wall box from (x0, y0) to (x1, y1) (its centre line), `thick` m thick."""
    length = float(np.hypot(x1 - x0, y1 - y0))
    return {"type": "box", "center": [0.5 * (x0 + x1), 0.5 * (y0 + y1)], "size": [length + thick, thick], "height": height, "yaw": float(np.arctan2(y1 - y0, x1 - x0))}


def _x_extent(box: dict) -> tuple[float, float]:
    """x range of a (possibly yawed) box feature."""
    c, s = abs(np.cos(box.get("yaw", 0.0))), abs(np.sin(box.get("yaw", 0.0)))
    half = 0.5 * (c * box["size"][0] + s * box["size"][1])
    return box["center"][0] - half, box["center"][0] + half


def wall(rng: np.random.Generator, closed: bool) -> tuple[list[dict], tuple[float, float, float], bool, float]:
    """A wall across the map, 0.6–0.8 m of passage at one end (none when `closed`) and, at the
    other, a 0.10 m platform to step over; the goal 1.5–2.5 m behind it."""
    xw, thick, gap = _u(rng, 1.0, 2.2), _u(rng, 0.15, 0.3), _u(rng, 0.6, 0.8)
    side = 1.0 if rng.random() < 0.5 else -1.0
    low = _u(rng, 0.3, 0.5)
    end = HALF_WIDTH if closed else HALF_WIDTH - gap - 0.5 * thick  # the wall's end on the passage side (|y|)
    feats = [_wall(xw, -side * FULL / 2, xw, side * end, thick)]
    if not closed:  # the low stretch on the other side (a platform to step over), beside the wall, not carved out of it (MuJoCo's solids cannot carve)
        edge = FULL / 2 - low - 0.005  # |y| where the low stretch begins
        start = edge - 0.5 * thick  # the wall's centre-line end there (`_wall` adds half its thickness at each end)
        feats[0] = _wall(xw, -side * start, xw, side * end, thick)
        feats.append({"type": "box", "center": [xw, -side * (FULL / 2 - 0.5 * low)], "size": [thick, low + 0.01], "height": 0.10})
    else:
        feats[0]["size"][0] = FULL + 0.2
        feats[0]["center"] = [xw, 0.0]
    goal = (float(xw + _u(rng, 1.5, 2.5)), _u(rng, -0.5, 0.5), 0.0)
    return feats, goal, not closed, float(np.hypot(*goal[:2]))


def dead_end(rng: np.random.Generator, closed: bool) -> tuple[list[dict], tuple[float, float, float], bool, float]:
    """The start inside a U of walls whose closed end faces the goal: the way out is back (the U
    opens behind the start) or to one side; `closed`: a box of walls round the start."""
    inner, depth, thick = _u(rng, 0.9, 1.2), _u(rng, 1.0, 1.6), _u(rng, 0.12, 0.2)
    xe = _u(rng, 0.6, 0.9)  # the closed end, ahead of the start
    xb = xe - depth  # the open end, behind
    hw = 0.5 * inner
    feats = [_wall(xe, -hw, xe, hw, thick)]
    opening = "closed" if closed else ("back" if rng.random() < 0.5 else "side")
    side = 1.0 if rng.random() < 0.5 else -1.0
    if opening in ("back", "closed"):
        feats += [_wall(xb, hw, xe, hw, thick), _wall(xb, -hw, xe, -hw, thick)]
    if opening == "closed":
        feats.append(_wall(xb, -hw, xb, hw, thick))
    if opening == "side":  # closed behind and on one side
        feats += [_wall(xb, -side * hw, xe, -side * hw, thick), _wall(xb, -hw, xb, hw, thick)]
    goal = (float(xe + _u(rng, 1.2, 2.2)), _u(rng, -0.4, 0.4), 0.0)
    return feats, goal, not closed, float(np.hypot(*goal[:2]))


def walled_corridor(rng: np.random.Generator, closed: bool) -> tuple[list[dict], tuple[float, float, float], bool, float]:
    """A 0.6–0.8 m corridor between walls with one bend, the only way through a wall across the
    map; `closed`: a wall across its far end."""
    w, thick = _u(rng, 0.6, 0.8), _u(rng, 0.12, 0.2)
    l1, l2 = _u(rng, 1.0, 2.0), _u(rng, 1.0, 1.6)
    yaw2 = _u(rng, 0.3, 0.6) * (1 if rng.random() < 0.5 else -1)
    x0 = 0.6
    xm, ym = x0 + l1 + 0.5, 0.0
    xe, ye = xm + l2 * np.cos(yaw2), ym + l2 * np.sin(yaw2)
    off = 0.5 * (w + thick)
    nx2, ny2 = -np.sin(yaw2), np.cos(yaw2)
    feats = []
    for sgn in (1.0, -1.0):
        # The first leg's wall ends where the second's starts, on the inside of the bend.
        feats.append(_wall(x0, sgn * off, xm - sgn * off * np.tan(0.5 * yaw2) * 1.0, sgn * off, thick))
        a = (xm - sgn * off * np.tan(0.5 * yaw2), sgn * off)
        feats.append(_wall(a[0], a[1], float(xe + sgn * off * nx2), float(ye + sgn * off * ny2), thick))
    feats += [_wall(x0, off, x0, FULL / 2, thick), _wall(x0, -off, x0, -FULL / 2, thick)]  # the barrier round its mouth
    if closed:
        feats.append(_wall(float(xe - off * nx2 * 1.6), float(ye - off * ny2 * 1.6), float(xe + off * nx2 * 1.6), float(ye + off * ny2 * 1.6), thick))
    end = (float(xe + 0.5 * np.cos(yaw2)), float(ye + 0.5 * np.sin(yaw2)))
    goal = (end[0], float(np.clip(end[1], -0.9, 0.9)), float(yaw2) if not closed else 0.0)
    if closed:  # the goal beyond the closing wall, outside the corridor
        goal = (float(xe + 0.8 * np.cos(yaw2)), float(np.clip(ye + 0.8 * np.sin(yaw2), -0.9, 0.9)), 0.0)
    return feats, goal, not closed, float(np.hypot(*goal[:2]))


def maze(rng: np.random.Generator, closed: bool) -> tuple[list[dict], tuple[float, float, float], bool, float]:
    """A perfect maze of 3 × n cells of 1 m between walls (depth-first, seeded); the start in the
    first cell, the goal in the last. `closed`: the goal cell walled in."""
    ny, nxc, cell, thick = 3, int(rng.integers(3, 5)), 1.0, _u(rng, 0.1, 0.15)
    x0, y0 = -0.5, -HALF_WIDTH
    open_ = set()  # passages between cells ((i, j), (i2, j2))
    seen, stack = {(0, 1)}, [(0, 1)]
    while stack:
        i, j = stack[-1]
        nb = [(i + a, j + b) for a, b in ((1, 0), (-1, 0), (0, 1), (0, -1)) if 0 <= i + a < nxc and 0 <= j + b < ny and (i + a, j + b) not in seen]
        if not nb:
            stack.pop()
            continue
        n = nb[int(rng.integers(len(nb)))]
        open_.add(frozenset(((i, j), n)))
        seen.add(n)
        stack.append(n)
    goal_cell = (nxc - 1, int(rng.integers(0, ny)))
    if closed:
        open_ = {e for e in open_ if goal_cell not in e}
    feats = [_wall(x0, y0, x0, y0 + ny * cell, thick), _wall(x0 + nxc * cell, y0, x0 + nxc * cell, y0 + ny * cell, thick)]
    for i in range(nxc):  # walls between cells (i, j) and (i, j + 1), and the map's long sides are open ground
        for j in range(ny - 1):
            if frozenset(((i, j), (i, j + 1))) not in open_:
                feats.append(_wall(x0 + i * cell, y0 + (j + 1) * cell, x0 + (i + 1) * cell, y0 + (j + 1) * cell, thick))
    for i in range(nxc - 1):
        for j in range(ny):
            if frozenset(((i, j), (i + 1, j))) not in open_:
                feats.append(_wall(x0 + (i + 1) * cell, y0 + j * cell, x0 + (i + 1) * cell, y0 + (j + 1) * cell, thick))
    feats += [_wall(x0, y0 + 0.05, x0 + nxc * cell, y0 + 0.05, thick), _wall(x0, y0 + ny * cell - 0.05, x0 + nxc * cell, y0 + ny * cell - 0.05, thick)]
    goal = (float(x0 + (goal_cell[0] + 0.5) * cell), float(y0 + (goal_cell[1] + 0.5) * cell), 0.0)
    return feats, goal, not closed, float(np.hypot(*goal[:2]))


def edge_start(rng: np.random.Generator) -> tuple[list[dict], tuple[float, float, float], bool, float]:
    """A crossable gap whose near edge lies under the start stance's soles (the twin moves one
    sole half over it; the nominal start's toes are 1–3 cm short of it)."""
    length = _u(rng, 0.06, 0.12)
    xg = _u(rng, 0.135, 0.155)  # the gap's near edge: the sole's toe is at +0.125
    gx = _u(rng, 2.0, 4.0)
    return [{"type": "gap", "center": [xg + 0.5 * length, 0.0], "length": length, "width": FULL, "floor": -1.0}], (gx, 0.0, 0.0), True, gx


def mixed(rng: np.random.Generator) -> tuple[list[dict], tuple[float, float, float], bool, float]:
    gx = _u(rng, 5.0, 8.0)
    x, feats = 0.8, []
    while True:
        kind = str(rng.choice(["stairs", "gap", "rough", "slope", "stones"]))
        if kind == "stairs":
            n, riser, tread, land = int(rng.integers(2, 4)), _u(rng, 0.08, 0.14), _u(rng, 0.29, 0.34), _u(rng, 0.5, 0.8)
            span = 2 * n * tread + land
            if x + span > gx - 0.6:
                break
            feats += [
                {"type": "stairs", "start": [x, 0.0], "width": FULL, "steps": n, "tread": tread, "riser": riser},
                {"type": "box", "center": [x + n * tread + 0.5 * land, 0.0], "size": [land, FULL], "height": n * riser},
                {"type": "stairs", "start": [x + span, 0.0], "yaw": float(np.pi), "width": FULL, "steps": n, "tread": tread, "riser": riser},
            ]
        elif kind == "gap":
            span = _u(rng, 0.06, 0.12)
            if x + span > gx - 0.6:
                break
            feats.append({"type": "gap", "center": [x + 0.5 * span, 0.0], "length": span, "width": FULL, "floor": -1.0})
        elif kind == "rough":
            span = _u(rng, 0.6, 1.4)
            if x + span > gx - 0.6:
                break
            feats.append({"type": "rough", "min": [x, -HALF_WIDTH], "max": [x + span, HALF_WIDTH], "amplitude": _u(rng, 0.015, 0.03), "seed": int(rng.integers(0, 10_000)), "cell": 0.15})
        elif kind == "slope":
            ln, ang, plat = _u(rng, 0.8, 1.4), _u(rng, 5.0, 10.0), _u(rng, 0.5, 0.8)
            span = 2 * ln + plat
            if x + span > gx - 0.6:
                break
            feats += [
                {"type": "slope", "start": [x, 0.0], "length": ln, "width": FULL, "angle_deg": ang},
                {"type": "box", "center": [x + ln + 0.5 * plat, 0.0], "size": [plat, FULL], "height": float(ln * np.tan(np.radians(ang)))},
                {"type": "slope", "start": [x + span, 0.0], "length": ln, "width": FULL, "angle_deg": ang, "yaw": float(np.pi)},
            ]
        else:
            pit, d, lane = _u(rng, 0.9, 1.4), _u(rng, 0.28, 0.31), _u(rng, 0.12, 0.14)
            span = pit
            if x + span > gx - 0.6:
                break
            xs = _stone_xs(x, pit, d)
            feats += [
                {"type": "gap", "center": [x + 0.5 * pit, 0.0], "length": pit, "width": FULL, "floor": -0.5},
                {"type": "stones", "centers": [[float(v), float(lane * (1 if k % 2 == 0 else -1)), _u(rng, 0.0, 0.08)] for k, v in enumerate(xs)], "radius": 0.17},
            ]
        x += span + _u(rng, 0.5, 0.9)
    return feats, (gx, 0.0, 0.0), True, gx


#: Category → (builder, count) of the default suite.
DEFAULT_SUITE: dict[str, tuple[Callable[[np.random.Generator], tuple], int]] = {
    "stairs_up": (lambda r: stairs_up(r, yawed=False), 8),
    "stairs_up_yawed": (lambda r: stairs_up(r, yawed=True), 7),
    "stairs_down": (stairs_down, 12),
    "stepping_stones": (lambda r: stones(r, broken=False), 12),
    "stones_missing": (lambda r: stones(r, broken=True), 4),
    "gap_crossable": (lambda r: gap(r, wide=False), 10),
    "gap_uncrossable": (lambda r: gap(r, wide=True), 8),
    "slope": (slope, 10),
    "rough": (rough, 12),
    "corridor": (corridor, 8),
    "mixed": (mixed, 16),
    "cliff": (cliff, 8),
    "wall": (lambda r: wall(r, closed=False), 8),
    "wall_closed": (lambda r: wall(r, closed=True), 3),
    "dead_end": (lambda r: dead_end(r, closed=False), 8),
    "dead_end_closed": (lambda r: dead_end(r, closed=True), 3),
    "walled_corridor": (lambda r: walled_corridor(r, closed=False), 8),
    "walled_corridor_closed": (lambda r: walled_corridor(r, closed=True), 3),
    "maze": (lambda r: maze(r, closed=False), 8),
    "maze_closed": (lambda r: maze(r, closed=True), 3),
    "edge_start": (edge_start, 4),
}

#: The noise kinds that noisy-start twins cycle through.
NOISE_KINDS = ("yawed", "close", "wide", "jitter")

#: Suites: "default" (≥ 100 problems), "smoke" (the first problem of each category).
SUITES = {"default": DEFAULT_SUITE, "smoke": {k: (b, 1) for k, (b, _) in DEFAULT_SUITE.items()}}
#: Noisy-start twins per category (of its first problems), per suite.
NOISY_TWINS = {"default": 2, "smoke": 1}


def start_noise(rng: np.random.Generator, kind: str) -> tuple[Offset, Offset]:
    """Offsets (left, right) of the start feet for one noise kind (see the module docstring)."""
    if kind == "yawed":
        return (0.0, 0.0, _u(rng, -0.4, 0.4)), (0.0, 0.0, _u(rng, -0.4, 0.4))
    if kind == "close":  # feet 0.14–0.19 m apart (nominal 0.237)
        d = 0.5 * _u(rng, 0.05, 0.10)
        return (0.0, -d, 0.0), (0.0, d, 0.0)
    if kind == "wide":  # 0.32–0.40 m apart
        d = 0.5 * _u(rng, 0.08, 0.16)
        return (_u(rng, -0.05, 0.05), d, _u(rng, -0.15, 0.15)), (0.0, -d, 0.0)
    if kind == "jitter":
        return tuple((_u(rng, -0.05, 0.05), _u(rng, -0.04, 0.04), _u(rng, -0.25, 0.25)) for _ in range(2))  # type: ignore[return-value]
    if kind == "edge":  # one sole's toe 4–7 cm over the edge ahead
        return (_u(rng, 0.06, 0.09), 0.0, 0.0), (0.0, 0.0, 0.0)
    raise ValueError(f"unknown start noise {kind!r}")


def generate_suite(name: str = "default", seed: int = 0) -> list[Problem]:
    """The problems of a suite, identical for the same (name, seed)."""
    if name not in SUITES:
        raise ValueError(f"unknown suite {name!r}; choose from {sorted(SUITES)}")
    problems = []
    for ci, (cat, (build, count)) in enumerate(SUITES[name].items()):
        for k in range(count):
            rng = np.random.default_rng([seed, ci, k])
            feats, goal, solvable, length = build(rng)
            x_max = max(goal[0], max((f.get("center", f.get("start", [0.0]))[0] for f in feats), default=0.0))
            x_min = min([-1.0] + [_x_extent(f)[0] - 1.2 for f in feats if f["type"] == "box" and f["height"] >= WALL])
            pname = f"{cat}_{k:02d}"
            problems.append(Problem(pname, cat, scenario_document(pname, feats, x_max, float(np.floor(x_min / 0.02) * 0.02)), goal, solvable, length))
    if name in NOISY_TWINS:
        twins = []
        for ci, cat in enumerate(SUITES[name]):
            mine = [p for p in problems if p.category == cat][: NOISY_TWINS[name]]
            for k, p in enumerate(mine):
                rng = np.random.default_rng([seed, ci, k, 1])
                kind = "edge" if cat == "edge_start" else NOISE_KINDS[(ci + k) % len(NOISE_KINDS)]
                twins.append(Problem(f"{p.name}_{kind}", "noisy_start", p.scenario, p.goal, p.solvable, p.length, start_noise(rng, kind), p.name))
        problems += twins
    return problems
