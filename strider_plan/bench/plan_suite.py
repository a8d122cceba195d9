"""The generated planning suite: seeded problems over stairs, stepping stones, gaps, slopes, rough
ground, narrow corridors and mixed courses of 3–8 m, including problems with no solution.

Each problem is a scenario document (docs/scenario.md) plus a pelvis goal and whether a
plan exists *by construction*: unsolvable problems span the whole map width with something no
step can pass — a gap far wider than any step (≥ 0.8 m, the longest step is ≈ 0.57 m), a run of
missing stepping stones (≥ 1.4 m), or a cliff higher than C3's z_max — so "no plan" is the only
right answer; solvable ones keep every feature inside the step model with margin.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

#: Map half-width (m) and margin past the goal (m).
HALF_WIDTH = 1.5
#: Features spanning the map's width use this (m), a little more than the map.
FULL = 3.2


@dataclass(frozen=True)
class Problem:
    name: str
    category: str
    scenario: dict
    goal: tuple[float, float, float]
    solvable: bool
    length: float  # straight-line start-goal distance (m)


def _scenario(name: str, features: list[dict], x_max: float) -> dict:
    size_x = float(np.ceil((x_max + 1.0 + 0.8) / 0.02) * 0.02)
    return {"name": name, "robot": "g1", "start": [0.0, 0.0, 0.0], "terrain": {"resolution": 0.02, "size": [size_x, 2 * HALF_WIDTH], "origin": [-1.0, -HALF_WIDTH], "features": features}}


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
    if broken:
        k0 = len(centers) // 2 - 2
        centers = centers[:k0] + centers[k0 + 5 :]
    feats = [{"type": "gap", "center": [xa + 0.5 * pit, 0.0], "length": pit, "width": FULL, "floor": -0.5}, {"type": "stones", "centers": centers, "radius": r}]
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
}

SUITES = {"default": DEFAULT_SUITE, "smoke": {k: (b, 1) for k, (b, _) in DEFAULT_SUITE.items()}}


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
            pname = f"{cat}_{k:02d}"
            problems.append(Problem(pname, cat, _scenario(pname, feats, x_max), goal, solvable, length))
    return problems
