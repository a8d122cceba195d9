"""Phase clock and swing-height profile of one discrete step (docs/command.md, "Phases and swing"; eq. 11).

A step's phase φ runs over [0, 1): prepare (double support) [0, 0.3), swing (single support)
[0.3, 0.7], land (double support) (0.7, 1).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

#: Phase at which the swing foot lifts off and touches down.
LIFT_OFF = 0.3
TOUCH_DOWN = 0.7


def swing_progress(phase: np.ndarray | float) -> np.ndarray:
    """s = clip((φ − 0.3) / 0.4, 0, 1)."""
    return np.clip((np.asarray(phase, dtype=float) - LIFT_OFF) / (TOUCH_DOWN - LIFT_OFF), 0.0, 1.0)


def swing_height(s: np.ndarray | float, z_start: np.ndarray | float, z_target: np.ndarray | float, clearance: np.ndarray | float) -> np.ndarray:
    """Eq. 11: z_ref(s) = (1 − s) z_start + s z_target + 4 s (1 − s) h."""
    s = np.asarray(s, dtype=float)
    return (1.0 - s) * z_start + s * z_target + 4.0 * s * (1.0 - s) * clearance


def swing_horizontal(s: np.ndarray | float) -> np.ndarray:
    """Horizontal interpolation weight: smoothstep 3s² − 2s³ (zero velocity at lift-off and touch-down)."""
    s = np.asarray(s, dtype=float)
    return s * s * (3.0 - 2.0 * s)


# --------------------------------------------------------------------------- clearance over the map

#: Swing samples (interior values of s) and sole points per sample used by the collision check.
SWING_SAMPLES = 24
#: Terrain this much above both ends of a swing (m) is read by the planner's check as the
#: highest cell within one cell of each sole point (`FlatSwings.tall`).
TALL_OBSTACLE = 0.2
#: Terrain under a sole point counts as an obstacle when it rises above the straight blend of
#: the heights under that point at lift-off and touch-down by more than this (m).
OBSTACLE_TOLERANCE = 0.01
#: Over its own lift-off / touch-down footprint the sole may dip this far below the sampled map (m).
FOOTPRINT_SLACK = 0.02


#: Tolerance of the over-the-footprint test (m): rounding, not geometry.
SOLE_EDGE = 1e-9


_SOLE_POINTS: dict[tuple[float, float, float], np.ndarray] = {}


def _sole_points(sole: object) -> np.ndarray:
    """3×3 points spanning the sole rectangle in the foot frame (rear, middle, front × right,
    centre, left); cached per sole (read-only)."""
    key = (float(sole.l_r), float(sole.l_f), float(sole.w))  # type: ignore[attr-defined]
    pts = _SOLE_POINTS.get(key)
    if pts is None:
        xs = np.array([-key[0], 0.5 * (key[1] - key[0]), key[1]])
        ys = np.array([-key[2], 0.0, key[2]])
        gx, gy = np.meshgrid(xs, ys, indexing="ij")
        pts = _SOLE_POINTS[key] = np.stack([gx.ravel(), gy.ravel()], axis=1)
        pts.flags.writeable = False
    return pts


@functools.cache
def _progress(samples: int) -> np.ndarray:
    """The check's swing progress values: `samples` interior ones plus both ends (read-only)."""
    s = np.linspace(0.0, 1.0, samples + 2)
    s.flags.writeable = False
    return s


@functools.cache
def _progress_weights(samples: int) -> np.ndarray:
    """`swing_horizontal` at `_progress(samples)` (read-only)."""
    w = swing_horizontal(_progress(samples))
    w.flags.writeable = False
    return w


def _foot_yaw(start: np.ndarray, target: np.ndarray, w: np.ndarray) -> np.ndarray:
    """The foot frame's yaw along each swing at horizontal weights `w` ((1, K): `swing_poses`' arithmetic): (M, K)."""
    dyaw = (target[:, 3] - start[:, 3] + np.pi) % (2 * np.pi) - np.pi
    return start[:, 3:4] + w * dyaw[:, None]


def swing_poses(start: np.ndarray, target: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Horizontal foot pose (x, y, yaw) along the swing at progress `s`: (M, S, 3) for (M, 4) ends."""
    w = swing_horizontal(s)[None, :]
    x = start[:, 0:1] + w * (target[:, 0:1] - start[:, 0:1])
    y = start[:, 1:2] + w * (target[:, 1:2] - start[:, 1:2])
    return np.stack([x, y, _foot_yaw(start, target, w)], axis=-1)


def _obstacles(
    hm: object,
    start: np.ndarray,
    target: np.ndarray,
    sole: object,
    samples: int,
    margin: float,
    dilate: bool = False,
    pts: np.ndarray | None = None,
    reads: _Reads | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Swing progress s (S,), straight line of the foot heights (M, S) and the height z_ref must
    reach at each sample (M, S): the highest obstacle plus its margin, −inf without obstacles.

    A sole point over the lift-off or touch-down footprint needs no margin there, only to stay
    above the ground it leaves or lands on, less `FOOTPRINT_SLACK` (otherwise no finite h could
    bring the foot down). `pts` (P, 2) replaces the 3×3 sole points (a subset gives a lower
    bound of the need, point by point the same numbers). `reads` (`_Reads`): with a tall table,
    terrain more than `TALL_OBSTACLE` above both ends of the swing is read as its 3×3-cell
    maximum; the tables the caller already has. With `dilate`, also what a
    sole point passes over between its neighbouring samples (edges are steps): the need is the
    larger of the plain and the dilated one. The point-by-point work is `kernels.swing_need`'s.
    """
    from .kernels import swing_need  # (here: importing this module stays cheap without the compiled kernels)

    tall, exact = (None, None) if reads is None else (reads.tall, reads.exact)
    s = _progress(samples)
    if pts is None:
        pts = _sole_points(sole)
    if exact is None:
        exact = hm.exact_floor  # type: ignore[attr-defined]
    need = swing_need(
        start, target, np.array(pts), np.array(s), np.array(_progress_weights(samples)), exact, tall is not None, _NO_TABLE if tall is None else tall, dilate,
        -sole.l_r - SOLE_EDGE, sole.l_f + SOLE_EDGE, sole.w + SOLE_EDGE, margin, FOOTPRINT_SLACK, OBSTACLE_TOLERANCE, TALL_OBSTACLE,
        float(hm.origin[0]), float(hm.origin[1]), 1.0 / hm.resolution, hm.shape[1], hm.shape[0],
    )  # type: ignore[attr-defined]  # fmt: skip
    line = (1 - s)[None, :] * start[:, 2:3] + s[None, :] * target[:, 2:3]
    return s[1:-1], line[:, 1:-1], need[:, 1:-1]


#: `kernels.swing_need`'s tall table without one.
_NO_TABLE = np.zeros(0)


def _rows_of(start: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """Rows `rows` of swings' start poses (M, 4), or the one shared row (1, 4) itself: every
    computation broadcasts it against the targets, element for element as the repeated rows."""
    return start if start.shape[0] == 1 else start[rows]


class FlatSwings:
    """Certifies swings that pass over no obstacle at all, for a fraction of the full check.

    Every sole point the check samples lies within r = (the farthest sole point from the foot
    frame) of the foot frame at its sample, so the map cell it reads lies within r + √2·res of
    the foot frame's cell. Tables of the highest and lowest exact height within that radius of
    every cell (within a square holding it) bound all heights the check reads; if along the foot frame's samples the
    highest minus the lowest is ≤ `OBSTACLE_TOLERANCE`, no point can rise above its blend by
    more than that, the check finds no obstacle, and h is the base clearance — exactly what the
    full check returns.

    Where that fails (the ground dips between the feet: a gap, a pit between stones, a lower
    floor beside the path), a second test reads the exact heights under the sole's 3×3 points at
    lift-off and touch-down, the two ends of every point's blend: each blend lies at or above
    the lower of its ends, so if the highest bound along the path is at most the lowest of those
    heights plus `OBSTACLE_TOLERANCE` (less `END_SLACK` for the blend's rounding), again no
    point rises above its blend by more than that. The end points are computed with the check's
    own arithmetic (`kernels.flat_swings_clear` and `kernels.swing_need` lay the sole points out
    alike), so they read the same cells. Off the map, or where both bounds are wider, the full check runs.
    """

    #: Taken off the end test's tolerance (m): the blend's rounding, not geometry.
    END_SLACK = 1e-9

    def __init__(self, hm: object, sole: object) -> None:
        from scipy import ndimage

        self.hm = hm
        self.pts = _sole_points(sole)
        res = hm.resolution  # type: ignore[attr-defined]
        reach = float(np.max(np.hypot(*self.pts.T))) + np.sqrt(2.0) * res
        n = int(np.ceil(reach / res))
        # A square of ± n cells holds the disc: looser bounds, but separable filters (ms, not tens).
        grid = hm.grid  # type: ignore[attr-defined]
        hi = ndimage.maximum_filter(np.where(np.isnan(grid), np.inf, grid), size=2 * n + 1, mode="constant", cval=np.inf)
        #: Highest exact height within one cell of each cell, flattened, a trailing −inf off the map.
        self.tall = np.append(ndimage.maximum_filter(np.where(np.isnan(grid), -np.inf, grid), size=3, mode="nearest").ravel(), -np.inf)
        lo = ndimage.minimum_filter(np.where(np.isnan(grid), -np.inf, grid), size=2 * n + 1, mode="constant", cval=-np.inf)
        self._hi, self._lo = np.append(hi.ravel(), np.inf), np.append(lo.ravel(), -np.inf)  # trailing cell: off the map
        #: The map's exact heights with −inf where they are NaN (`HeightMap.exact_floor`).
        self.exact = hm.exact_floor  # type: ignore[attr-defined]
        from .kernels import flat_swings_clear

        #: `kernels.flat_swings_clear` (imported here, with the planner's tables, so that importing
        #: this module stays cheap), its sole points (a writable copy) and map grid.
        self._kernel = flat_swings_clear
        self._pts = np.array(self.pts)
        self._map_args = (float(hm.origin[0]), float(hm.origin[1]), 1.0 / res, hm.shape[1], hm.shape[0])  # type: ignore[attr-defined]

    def clear(self, start: np.ndarray, target: np.ndarray, samples: int) -> np.ndarray:
        """(M,) True where the swing from `start` to `target` ((M, 4); `start` may be one shared
        row) certainly meets no obstacle (see the class docstring; `kernels.flat_swings_clear`)."""
        w = np.array(_progress_weights(samples))
        return self._kernel(start, target, w, self._pts, self._hi, self._lo, self.exact, OBSTACLE_TOLERANCE, OBSTACLE_TOLERANCE - self.END_SLACK, *self._map_args)


def required_clearance(
    hm: object,
    start: np.ndarray,
    target: np.ndarray,
    sole: object,
    base: float,
    margin: float,
    samples: int = SWING_SAMPLES,
    screen_above: float | None = None,
    flat: FlatSwings | None = None,
    tall: np.ndarray | None = None,
) -> np.ndarray:
    """Eq. 11's h for each swing from `start` to `target` ((M, 4) arrays of x, y, z, yaw; `start`
    may be one row, shared by every swing): the base clearance, raised until z_ref(s) clears
    every obstacle under the sole by `margin`.

    An obstacle is terrain under a sole point that rises above the straight blend of the heights
    under that point at lift-off and touch-down (a riser nosing, a bump, a stone rim); a slope or
    a drop is none. At such a sample z_ref(s) ≥ obstacle + margin needs
    h ≥ (obstacle + margin − line(s)) / (4 s (1 − s)). Each sample takes the highest terrain of
    its two neighbouring samples as well, so an edge crossed between samples is not missed.

    With `flat` (the map's `FlatSwings`), swings it certifies get the base clearance unchecked,
    and the others are read with its `tall` table (`TALL_OBSTACLE`; or pass `tall` itself).
    With `screen_above` (a limit, e.g. the highest allowed apex), the sole's front row is checked
    first: its h is a lower bound of the full one, so a swing whose front row alone needs more
    than the limit is returned with that bound (still above the limit) and the full 3×3 check
    runs only on the rest. Swings at or below the limit get the exact h either way.
    """
    start, target = np.atleast_2d(start), np.atleast_2d(target)
    if flat is None:
        return _screened(hm, start, target, sole, base, margin, samples, screen_above, _Reads(tall))
    # Swings over flat ground need no check (exactly: see FlatSwings).
    rest = (~flat.clear(start, target, samples)).nonzero()[0]
    h = np.full(target.shape[0], float(base))
    if rest.size:
        if rest.size < target.shape[0]:
            start, target = _rows_of(start, rest), target[rest]
        h[rest] = _screened(hm, start, target, sole, base, margin, samples, screen_above, _Reads(flat.tall if tall is None else tall, flat.exact))
    return h


@dataclass(frozen=True)
class _Reads:
    """What `_obstacles` reads the map with: the tall table (`FlatSwings.tall`; None: the exact
    map only) and the exact heights with −inf for NaN (`FlatSwings.exact`; None: read them)."""

    tall: np.ndarray | None = None
    exact: np.ndarray | None = None


def _screened(hm: object, start: np.ndarray, target: np.ndarray, sole: object, base: float, margin: float, samples: int, screen_above: float | None, reads: _Reads) -> np.ndarray:
    """`required_clearance` without the flat-ground certificate."""
    if screen_above is not None and target.shape[0] > 1:
        h = _clearance(hm, start, target, sole, base, margin, samples, _front_points(sole), reads)
        rest = (h <= screen_above).nonzero()[0]
        if rest.size:
            h[rest] = _clearance(hm, _rows_of(start, rest), target[rest], sole, base, margin, samples, None, reads)
        return h
    return _clearance(hm, start, target, sole, base, margin, samples, None, reads)


def _clearance(hm: object, start: np.ndarray, target: np.ndarray, sole: object, base: float, margin: float, samples: int, pts: np.ndarray | None, reads: _Reads) -> np.ndarray:
    s, line, need = _obstacles(hm, start, target, sole, samples, margin, dilate=True, pts=pts, reads=reads)
    h = (need - line) / (4.0 * s * (1.0 - s))[None, :]
    return np.maximum(base, np.maximum.reduce(h, axis=1, initial=-np.inf))


def _front_points(sole: object) -> np.ndarray:
    """The front row of `_sole_points` (toe: where a swing meets a riser)."""
    return _sole_points(sole)[6:]


def swing_min_clearance(hm: object, start: np.ndarray, target: np.ndarray, sole: object, h: np.ndarray, margin: float, samples: int = 4 * SWING_SAMPLES) -> np.ndarray:
    """Smallest z_ref(s) − (obstacle + its margin) over the swing (+inf without obstacles), on a
    denser sampling than the planner's: the collision check of a planned swing (≥ 0: clear)."""
    start, target = np.atleast_2d(start), np.atleast_2d(target)
    s, line, need = _obstacles(hm, start, target, sole, samples, margin)
    z = line + 4.0 * s[None, :] * (1.0 - s[None, :]) * np.asarray(h, dtype=float).reshape(-1, 1)
    return np.min(z - need, axis=1)
