"""The step model: kinematic limits of one step, and the one check every planned foothold passes.

`StepChecker.check` is the only gate through which the planners place a foot: a candidate is
accepted when (1) it respects the step model in the stance-foot frame (reach box, its outer
corners rounded off when `reach_shape` is "ellipse" as for the G1, the forward reach shrinking
with the rise or drop; legs never cross, yaw change, step up/down, the swing foot's own rise),
(2) the three-criterion filter accepts it against the stance
foot ((C1 ∨ C2) ∧ C3, `strider_plan.footholds.filter`), and (3) its swing, with eq. 11's clearance
raised to clear the height map (`swing.required_clearance`), stays below the highest allowed
apex, and (4) no point of its sole stands where the conservative lookup hides a rise (the edge
minimum lets a sole straddle a riser by up to a map cell: `StepChecker.sole_clear`). Every
rejection names its reasons as bits, the filter's plus `REASON_REACH`, `REASON_SWING` and
`REASON_SOLE`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from typing import TYPE_CHECKING

import numpy as np

from ..footholds.filter import REASON_NAMES as FILTER_REASON_NAMES
from ..footholds.filter import FilterParams, FootholdFilter
from ..frames import wrap_angle
from ..terrain.heightmap import HeightMap
from .swing import OBSTACLE_TOLERANCE, FlatSwings, _sole_points, required_clearance

if TYPE_CHECKING:
    from .toe import ToeRise

#: Reason bits beyond the filter's (c1 = 1, c2 = 2, c3 = 4, off_map = 8).
REASON_REACH = 16
REASON_SWING = 32
REASON_SOLE = 64
#: A sole point whose exact map height exceeds the conservative one by more than this (m) stands
#: on a rise the edge minimum hides: the sole would be inside a riser (`StepChecker.sole_clear`).
#: Accepted footholds on the bundled courses read at most 1 mm there; a heel 5 mm into a 0.12 m
#: riser reads 0.12 m.
SOLE_HIDDEN_RISE = 0.02
#: Shapes of the horizontal reach limit (`StepModel.reach_shape`).
REACH_SHAPES = ("box", "ellipse")
REASON_NAMES: dict[int, str] = {**FILTER_REASON_NAMES, REASON_REACH: "reach", REASON_SWING: "swing_collision", REASON_SOLE: "sole_collision"}

_NOMINAL_WIDTH_CACHE: dict[str, float] = {}


def nominal_stance_width(cfg: object) -> float:
    """Lateral distance between the two foot frames at q0 (Pinocchio FK, cached per robot name).

    The robot config's step model has no stance width; the robot's own nominal posture defines it
    (G1: 0.237 m), so no second number can disagree with the URDF.
    """
    name = cfg.name  # type: ignore[attr-defined]
    if name not in _NOMINAL_WIDTH_CACHE:
        import pinocchio as pin

        from ..robots import build_pinocchio, pin_q0

        model = build_pinocchio(cfg)  # type: ignore[arg-type]
        data = model.createData()
        pin.framesForwardKinematics(model, data, pin_q0(cfg, model))  # type: ignore[arg-type]
        yl = data.oMf[model.getFrameId("left_foot")].translation[1]
        yr = data.oMf[model.getFrameId("right_foot")].translation[1]
        _NOMINAL_WIDTH_CACHE[name] = float(abs(yl - yr))
    return _NOMINAL_WIDTH_CACHE[name]


@dataclass(frozen=True)
class StepModel:
    """Limits of one step in the stance-foot frame (defaults: the robot config's `step_model`)."""

    #: Swing-foot advance ahead of / retreat behind the stance foot (m).
    max_forward: float
    max_backward: float
    #: |y| of the swing foot in the stance-foot frame, toward the swing side (m): lateral_min > 0
    #: keeps the legs from crossing.
    lateral_min: float
    lateral_max: float
    #: Largest |yaw change| of the swing foot relative to the stance foot (rad).
    max_yaw: float
    #: Largest rise / drop of the swing foot's target relative to the stance foot (m).
    step_up: float
    step_down: float
    #: Eq. 11's swing apex h on clear ground (m).
    swing_clearance: float
    #: Lateral distance between the foot frames at q0 (m): the nominal stance, from FK.
    nominal_width: float
    #: Duration of one discrete step, prepare + swing + land (s).
    step_duration: float = 1.0
    #: Vertical margin by which the swing sole clears the height map above an obstacle (m).
    swing_margin: float = 0.03
    #: Highest swing apex the step model allows; a step needing more is a swing collision (m).
    max_swing_height: float = 0.40
    #: Shape of the horizontal reach limit (see `reach_ok`): "box" (dx and the lateral offset each
    #: within their bounds) or "ellipse" (the box with its outer corners rounded off).
    reach_shape: str = "box"
    #: Forward reach at the largest rise / drop (|dz| = step_up / step_down) (m): the forward
    #: limit falls linearly from max_forward at dz = 0 to this (None: no fall-off).
    forward_at_max_rise: float | None = None
    #: Forward step length beyond which the search charges its comfort cost (m,
    #: `SearchParams.w_long`; None: no comfort length); not a limit.
    comfort_forward: float | None = None
    #: Largest rise / drop of the swing foot's own path, lift-off to touch-down (m; None: no
    #: limit). Rejected with reason "reach".
    max_swing_rise: float | None = None
    #: Steps whose swing foot rises or drops at least `high_step_rise` (m) take
    #: `high_step_duration` (s) instead of `step_duration` (None: all steps take step_duration).
    high_step_rise: float = 0.08
    high_step_duration: float | None = None
    #: Largest horizontal travel of a swing whose foot rises or drops at least `high_step_rise`
    #: (m, lift-off to touch-down; None: no limit). Rejected with reason "reach".
    max_high_stride: float | None = None
    #: Largest horizontal travel of a swing whose foot drops at least `high_step_rise` (m; None:
    #: `max_high_stride`): a long step down passes the edge with its heel low. Reason "reach".
    max_down_stride: float | None = None

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            if isinstance(v, str) or v is None:
                continue
            if not np.isfinite(v) or v < 0:
                raise ValueError(f"step model: {f.name} must be a finite number ≥ 0, got {v}")
        if self.reach_shape not in REACH_SHAPES:
            raise ValueError(f"step model: reach_shape must be one of {REACH_SHAPES}, got {self.reach_shape!r}")
        for name in ("forward_at_max_rise", "comfort_forward"):
            v = getattr(self, name)
            if v is not None and not 0.0 < v <= self.max_forward:
                raise ValueError(f"step model: {name} must lie in (0, max_forward = {self.max_forward}], got {v}")
        if self.high_step_duration is not None and self.high_step_duration <= 0.0:
            raise ValueError(f"step model: high_step_duration must be > 0, got {self.high_step_duration}")
        if not self.lateral_min < self.nominal_width < self.lateral_max:
            raise ValueError(f"step model: nominal_width {self.nominal_width} must lie in (lateral_min, lateral_max)")

    @classmethod
    def from_robot(cls, cfg: object, **overrides: float | str | None) -> StepModel:
        """The robot config's `step_model` block plus the FK stance width, then `overrides`."""
        s = cfg.step_model  # type: ignore[attr-defined]
        base = cls(
            s.max_forward,
            s.max_backward,
            s.lateral_min,
            s.lateral_max,
            s.max_yaw,
            s.step_up,
            s.step_down,
            s.swing_clearance,
            nominal_stance_width(cfg),
            reach_shape=s.reach_shape,
            forward_at_max_rise=s.forward_at_max_rise,
            comfort_forward=s.comfort_forward,
            max_swing_rise=s.max_swing_rise,
            high_step_rise=s.high_step_rise,
            high_step_duration=s.high_step_duration,
            max_high_stride=s.max_high_stride,
            max_down_stride=s.max_down_stride,
        )
        return replace(base, **{k: v for k, v in overrides.items() if v is not None})

    @property
    def reach(self) -> float:
        """Bound on the horizontal distance between the stance foot and a swing target (m): the
        box's corner, which the ellipse lies inside."""
        return float(np.hypot(max(self.max_forward, self.max_backward), self.lateral_max))

    def forward_limit(self, dz: np.ndarray | float) -> np.ndarray:
        """Largest forward step at rise `dz` (m): max_forward on the level, falling linearly to
        `forward_at_max_rise` at dz = step_up (up) or −step_down (down)."""
        dz = np.asarray(dz, dtype=float)
        if self.forward_at_max_rise is None:
            return np.full(dz.shape, self.max_forward)
        zmax = np.where(dz >= 0.0, max(self.step_up, 1e-9), max(self.step_down, 1e-9))
        frac = np.clip(np.abs(dz) / zmax, 0.0, 1.0)
        return self.max_forward - (self.max_forward - self.forward_at_max_rise) * frac

    def ellipse_q(self, dx: np.ndarray, dy_side: np.ndarray, dz: np.ndarray | float = 0.0) -> np.ndarray:
        """(dx / a)² + (max(0, dy_side − w) / (lateral_max − w))², a = `forward_limit(dz)` ahead
        and max_backward behind, w the nominal width: ≤ 1 inside the rounded reach limit."""
        return self._ellipse_q(dx, dy_side, self.forward_limit(dz))

    def _ellipse_q(self, dx: np.ndarray, dy_side: np.ndarray, forward: np.ndarray) -> np.ndarray:
        """`ellipse_q` with the forward limit `forward_limit(dz)` already known."""
        ax = np.where(dx >= 0.0, forward, max(self.max_backward, 1e-9))
        out = np.maximum(dy_side - self.nominal_width, 0.0) / (self.lateral_max - self.nominal_width)
        return (dx / ax) ** 2 + out**2

    @property
    def stride_limits(self) -> tuple[float, float] | None:
        """(up, down): the largest travel of a swing rising / dropping `high_step_rise` or more
        (inf: no limit); None when neither is limited."""
        down = self.max_down_stride if self.max_down_stride is not None else self.max_high_stride
        if self.max_high_stride is None and down is None:
            return None
        return (np.inf if self.max_high_stride is None else self.max_high_stride, np.inf if down is None else down)

    def swing_rise_ok(self, swing_rise: np.ndarray, travel: np.ndarray | None = None) -> np.ndarray:
        """`max_swing_rise` on the swing foot's own height change (lift-off to touch-down) and,
        with its horizontal `travel` given, `max_high_stride` / `max_down_stride` on high swings."""
        signed = np.asarray(swing_rise, dtype=float)
        rise = np.abs(signed)
        ok = np.ones(rise.shape, dtype=bool) if self.max_swing_rise is None else rise <= self.max_swing_rise + 1e-9
        limits = self.stride_limits
        if limits is not None and travel is not None:
            limit = np.where(signed < 0.0, limits[1], limits[0])
            ok &= (rise < self.high_step_rise - 1e-9) | (np.asarray(travel, dtype=float) <= limit + 1e-9)
        return ok

    def duration(self, swing_rise: float, base: float | None = None) -> float:
        """Duration of a step whose swing foot rises / drops `swing_rise` (m): `high_step_duration`
        for a high one, else `base` (default `step_duration`)."""
        if self.high_step_duration is not None and abs(swing_rise) >= self.high_step_rise - 1e-9:
            return max(self.high_step_duration, base or 0.0)
        return self.step_duration if base is None else base

    def reach_ok(self, dx: np.ndarray, dy_side: np.ndarray, dyaw: np.ndarray, dz: np.ndarray) -> np.ndarray:
        """Step-model limits; `dy_side` is the lateral offset toward the swing side (> 0 = legs apart).

        Box: −max_backward ≤ dx ≤ forward_limit(dz) (max_forward on the level, less for a long
        rise or drop: `forward_at_max_rise`), lateral_min ≤ dy_side ≤ lateral_max,
        |dyaw| ≤ max_yaw, −step_down ≤ dz ≤ step_up. "ellipse" adds, for targets wider than the
        nominal stance, the quarter ellipse centred on the nominal stance (0, w) through
        (±max_forward/backward, w) and (0, lateral_max): full reach straight ahead or straight
        out, but a diagonal (0.40, 0.40) step — 0.57 m, which gap crossings would exploit with
        yawed feet — is out of reach. Inward of the nominal stance the box holds (lateral_min
        keeps the legs from crossing; narrow steps keep their full length for corridors).
        """
        forward = self.forward_limit(dz)
        ok = (
            (dx <= forward + 1e-9)
            & (dx >= -self.max_backward - 1e-9)
            & (dy_side >= self.lateral_min - 1e-9)
            & (dy_side <= self.lateral_max + 1e-9)
            & (np.abs(dyaw) <= self.max_yaw + 1e-9)
            & (dz <= self.step_up)
            & (dz >= -self.step_down)
        )
        if self.reach_shape == "ellipse":
            ok &= self._ellipse_q(np.asarray(dx, dtype=float), np.asarray(dy_side, dtype=float), forward) <= 1.0 + 1e-9
        return ok

    def clamp(self, rel: np.ndarray, sign: float) -> np.ndarray:
        """The nearest-in-spirit target inside the step model for a swing target `rel` = (x, y, z,
        yaw) in the stance-foot frame, `sign` = side_sign(swing side): z clipped to the rise
        limits, the rest to the box (forward: `forward_limit` at that z), then (ellipse) pulled
        toward the nominal stance (0, w) onto the ellipse."""
        out = np.asarray(rel, dtype=float).copy()
        out[2] = np.clip(out[2], -self.step_down, self.step_up)
        out[0] = np.clip(out[0], -self.max_backward, float(self.forward_limit(out[2])))
        lat = float(np.clip(sign * out[1], self.lateral_min, self.lateral_max))
        out[3] = np.clip(wrap_angle(out[3]), -self.max_yaw, self.max_yaw)
        if self.reach_shape == "ellipse":
            q = float(self.ellipse_q(np.asarray(out[0]), np.asarray(lat), out[2]))
            if q > 1.0:
                k = 1.0 / np.sqrt(q)
                out[0] *= k
                lat = self.nominal_width + k * (lat - self.nominal_width)
        out[1] = sign * lat
        return out


def nan_to_zero(a: np.ndarray) -> np.ndarray:
    """NaN → 0 (np.nan_to_num's result for the finite-or-NaN heights of a map, without its overhead)."""
    a = np.asarray(a, dtype=float)
    return np.where(np.isnan(a), 0.0, a)


def reason_names(bits: int) -> list[str]:
    return [name for bit, name in REASON_NAMES.items() if bits & bit]


@dataclass
class StepCheck:
    """Verdicts of M step candidates (arrays of shape (M,))."""

    accepted: np.ndarray
    reasons: np.ndarray  # uint8 bits of REASON_NAMES, 0 when accepted
    z: np.ndarray  # conservative target height
    dx: np.ndarray  # target in the stance-foot frame
    dy: np.ndarray
    dz: np.ndarray
    dyaw: np.ndarray
    swing_height: np.ndarray  # eq. 11's h, raised to clear the map (NaN where not evaluated)


def side_sign(side: str) -> float:
    """+1 for a left swing foot (it sits at +y of the right stance foot), −1 for a right one."""
    if side not in ("left", "right"):
        raise ValueError(f"side must be 'left' or 'right', got {side!r}")
    return 1.0 if side == "left" else -1.0


class StepChecker:
    """Step model + foothold filter + swing clearance, vectorised over candidates."""

    def __init__(self, hm: HeightMap, filter_params: FilterParams, model: StepModel) -> None:
        self.hm = hm
        self.filter = FootholdFilter(hm, filter_params)
        self.model = model
        self._toe: dict[tuple[float, ...], object] = {}
        self._flat: FlatSwings | None = None  # see precompute_flat_swings
        self._flat_areas: dict[tuple, FlatArea] = {}
        self._near_hidden: np.ndarray | None = None  # see sole_clear

    def toe_rise(self, ahead: tuple[float, ...]) -> ToeRise:
        """The map's `planning.toe.ToeRise` for these shifts, built once per checker."""
        from .toe import ToeRise

        key = tuple(float(a) for a in ahead)
        if key not in self._toe:
            self._toe[key] = ToeRise(self.hm, self.filter.params.sole, key)
        return self._toe[key]  # type: ignore[return-value]

    def flat_area(self, ahead: tuple[float, ...], toe_tolerance: float) -> FlatArea:
        """The map's `FlatArea` for the toe cost's shifts and tolerance, built once per checker."""
        key = (tuple(float(a) for a in ahead), float(toe_tolerance))
        if key not in self._flat_areas:
            self._flat_areas[key] = FlatArea(self, max(key[0], default=0.0), key[1])
        return self._flat_areas[key]

    def check(self, stance: np.ndarray, swing_from: np.ndarray, sign: float, x: np.ndarray, y: np.ndarray, yaw: np.ndarray, *, with_swing: bool = True, screened: bool = False) -> StepCheck:
        """Candidates (x, y, yaw) (world) for the swing foot now at `swing_from` = (x, y, z, yaw),
        beside the stance foot `stance` = (x, y, z, yaw); `sign` = side_sign(swing side).

        The swing clearance is computed only for candidates that pass the other checks; with
        `with_swing=False` it is skipped (the caller runs `swing` on the few it keeps). With
        `screened=True` the caller guarantees that every candidate passed `reach_screen` (the
        same verdict), and the step-model test is not run again.
        """
        x, y, yaw = (np.asarray(v, dtype=float).ravel() for v in (x, y, yaw))
        sz, syaw = float(stance[2]), float(stance[3])
        dx, dy, dyaw = self._offsets(stance, x, y, yaw)
        res = self.filter.evaluate(x, y, dyaw, syaw, sz)
        dz = res.z - sz
        if screened:
            reasons, accepted = res.reasons.astype(np.uint8), res.accepted.copy()
        else:
            reach = self._reach(dx, dy, dyaw, dz, res.z, swing_from, sign, x, y)
            reasons = res.reasons.astype(np.uint8) | np.where(reach, 0, REASON_REACH).astype(np.uint8)
            accepted = res.accepted & reach
        if accepted.any():
            idx = np.flatnonzero(accepted)
            bad = idx[~self.sole_clear(x[idx], y[idx], yaw[idx])]
            reasons[bad] |= REASON_SOLE
            accepted[bad] = False
        h = np.full(x.shape, np.nan)
        out = StepCheck(accepted, reasons, res.z, dx, dy, dz, dyaw, h)
        if with_swing and accepted.any():
            self.swing(out, swing_from, x, y, yaw, np.flatnonzero(accepted))
        return out

    def sole_clear(self, x: np.ndarray, y: np.ndarray, yaw: np.ndarray) -> np.ndarray:
        """(M,) False where a point of the sole (its 3×3 points, not inflated) at world (x, y, yaw)
        stands on a rise the conservative lookup hides by more than `SOLE_HIDDEN_RISE`."""
        hm, pts = self.hm, _sole_points(self.filter.params.sole)
        if self._near_hidden is None:  # cells within a sole's reach of a hidden rise, once per map
            from scipy import ndimage

            n = int(np.ceil(float(np.max(np.hypot(*pts.T))) / hm.resolution)) + 1
            hidden = (hm.hidden_rise[:-1] > SOLE_HIDDEN_RISE).reshape(hm.shape)
            self._near_hidden = np.append(ndimage.maximum_filter(hidden, size=2 * n + 1, mode="constant", cval=False).ravel(), False)
        out = np.ones(x.shape, dtype=bool)
        near = np.flatnonzero(self._near_hidden[hm.flat_index(x, y)])
        if near.size:
            c, s = np.cos(yaw[near])[:, None], np.sin(yaw[near])[:, None]
            px = x[near, None] + c * pts[:, 0] - s * pts[:, 1]
            py = y[near, None] + s * pts[:, 0] + c * pts[:, 1]
            out[near] = np.logical_and.reduce(hm.hidden_rise[hm.flat_index(px, py)] <= SOLE_HIDDEN_RISE, axis=1)
        return out

    @staticmethod
    def _offsets(stance: np.ndarray, x: np.ndarray, y: np.ndarray, yaw: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Candidates' (dx, dy, dyaw) in the stance-foot frame."""
        sx, sy, _, syaw = (float(v) for v in stance)
        c, s = np.cos(syaw), np.sin(syaw)
        dxw, dyw = x - sx, y - sy
        return c * dxw + s * dyw, -s * dxw + c * dyw, wrap_angle(yaw - syaw)

    def _reach(self, dx: np.ndarray, dy: np.ndarray, dyaw: np.ndarray, dz: np.ndarray, z: np.ndarray, swing_from: np.ndarray, sign: float, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """The step model's verdict (reach box / ellipse at the rise, swing foot's own rise and, for
        a high swing, its travel from `swing_from` to (x, y)); NaN heights (off the map, which the
        filter rejects) count as level."""
        travel = np.hypot(x - float(swing_from[0]), y - float(swing_from[1])) if self.model.stride_limits is not None else None
        return self.model.reach_ok(dx, sign * dy, dyaw, nan_to_zero(dz)) & self.model.swing_rise_ok(nan_to_zero(z - float(swing_from[2])), travel)

    def reach_screen(
        self, stance: np.ndarray, swing_from: np.ndarray, sign: float, x: np.ndarray, y: np.ndarray, yaw: np.ndarray, z: np.ndarray | None = None, offsets: tuple[np.ndarray, ...] | None = None
    ) -> np.ndarray:
        """`check`'s step-model verdict alone, for a fraction of its cost: the target height it
        tests is the map's conservative H(x, y), which is exactly the filter's centre sample, so a
        candidate this rejects is rejected by `check` with reason "reach", and one it passes
        passes `check`'s reach test (the filter and swing checks still apply). `z`: those
        heights when the caller has already read them (`hm.lookup(x, y)`); `offsets`: the
        candidates' (dx, dy, dyaw) in the stance-foot frame when the caller knows them (a
        lattice laid out in that frame)."""
        x, y, yaw = (np.asarray(v, dtype=float).ravel() for v in (x, y, yaw))
        dx, dy, dyaw = self._offsets(stance, x, y, yaw) if offsets is None else offsets
        z = self.hm.lookup(x, y) if z is None else np.asarray(z, dtype=float).ravel()
        return self._reach(dx, dy, dyaw, z - float(stance[2]), z, swing_from, sign, x, y)

    def swing_heights(self, swing_from: np.ndarray, x: np.ndarray, y: np.ndarray, z: np.ndarray, yaw: np.ndarray, screen: bool = False) -> np.ndarray:
        """Eq. 11's h for swings from `swing_from` (x, y, z, yaw) to each target (x, y, z, yaw);
        a value above `model.max_swing_height` means the swing cannot clear the map. `screen`:
        swings whose toe alone needs more than that limit get that lower bound instead of their
        exact h (cheaper where many fail; the verdict is the same)."""
        if np.size(x) == 0:
            return np.zeros(0)
        m = self.model
        start = np.asarray(swing_from, dtype=float).reshape(1, 4)  # one row, shared by every swing
        target = np.empty((np.size(x), 4))
        for k, v in enumerate((x, y, z, yaw)):
            target[:, k] = v
        return required_clearance(self.hm, start, target, self.filter.params.sole, m.swing_clearance, m.swing_margin, screen_above=m.max_swing_height if screen else None, flat=self._flat)

    def precompute_flat_swings(self) -> None:
        """Build the map's `swing.FlatSwings` tables (tens of ms, once): from then on swings over
        flat ground skip the full clearance check (same results)."""
        if self._flat is None:
            self._flat = FlatSwings(self.hm, self.filter.params.sole)

    def swing(self, chk: StepCheck, swing_from: np.ndarray, x: np.ndarray, y: np.ndarray, yaw: np.ndarray, idx: np.ndarray) -> None:
        """Fill `chk.swing_height[idx]`; reject (REASON_SWING) those needing more than the limit."""
        if idx.size == 0:
            return
        h = self.swing_heights(swing_from, x[idx], y[idx], chk.z[idx], yaw[idx])
        chk.swing_height[idx] = h
        bad = idx[h > self.model.max_swing_height]
        chk.accepted[bad] = False
        chk.reasons[bad] |= REASON_SWING


class LevelPatches:
    """Lattice candidates whose filter verdict is known without sampling their patches: those
    whose map cell lies in level ground.

    Every patch sample of a candidate turned by one of the lattice's yaw changes lies within
    r = max hypot(max(a, b), c) of it (eq. 1's envelope), so the conservative map cell it reads
    lies within r / res + 1 cells of the candidate's. Tables of the highest and lowest
    conservative height within that square of every cell (NaN and off the map: unbounded) bound
    every sample: where highest − lowest ≤ ε, C1 holds, and where both lie within z_max of the
    stance height (less 1e-9 for the mean's rounding), C3 holds — the filter accepts, at the
    candidate's own map height (its centre sample)."""

    def __init__(self, hm: HeightMap, fp: FilterParams, yaw_rel: np.ndarray) -> None:
        from scipy import ndimage

        from ..footholds.filter import envelope

        a, b, c = envelope(np.asarray(yaw_rel, dtype=float), fp)
        n = int(np.ceil(float(np.max(np.hypot(np.maximum(a, b), c))) / hm.resolution)) + 1
        cons = hm.conservative
        hi = ndimage.maximum_filter(np.where(np.isnan(cons), np.inf, cons), size=2 * n + 1, mode="constant", cval=np.inf)
        lo = ndimage.minimum_filter(np.where(np.isnan(cons), -np.inf, cons), size=2 * n + 1, mode="constant", cval=-np.inf)
        self._hi, self._lo = np.append(hi.ravel(), np.inf), np.append(lo.ravel(), -np.inf)  # trailing cell: off the map
        self.eps, self.z_max = fp.eps, fp.z_max

    def accepts(self, cells: np.ndarray, stance_height: float) -> bool:
        """Whether the filter accepts every candidate in map cells `cells` (`HeightMap.flat_index`)
        beside a stance foot at `stance_height` (see the class docstring)."""
        hi, lo = self._hi[cells], self._lo[cells]
        zmax = self.z_max - 1e-9
        return bool(((hi - lo <= self.eps) & (hi <= stance_height + zmax) & (lo >= stance_height - zmax)).all())


class FlatArea:
    """Where a whole expansion's verdicts are known without running the filter, the swing check
    or the toe cost: map cells round which the terrain is level.

    A cell is flat when every exact height within `n` cells of it (a square) lies within `tol`
    of every other, all on the map, with `n` covering the step model's reach plus the farthest
    patch sample (eq. 1's envelope at the largest yaw change), sole point or toe shift from a
    candidate, plus two cells (the cell holding a point, the conservative map's 3×3 minimum).
    `tol` is the smallest of the swing check's `OBSTACLE_TOLERANCE`, the filter's ε and z_max
    and the toe cost's tolerance. For a stance foot on a flat cell, and a swing foot no farther
    from it than the reach, every candidate the step model accepts is then exactly accepted by
    the filter (range ≤ ε: C1; |mean − stance| ≤ z_max: C3), swings at the base clearance (no
    point rises above its blend by more than `OBSTACLE_TOLERANCE`: no obstacle) and has no rise
    ahead of its toe — what the full checks return, for none of their cost.
    """

    def __init__(self, checker: StepChecker, toe_ahead: float, toe_tolerance: float) -> None:
        from scipy import ndimage

        from ..footholds.filter import envelope

        hm, fp, m = checker.hm, checker.filter.params, checker.model
        a, b, c = envelope(np.linspace(0.0, m.max_yaw, 65), fp)
        patch = float(np.max(np.hypot(np.maximum(a, b), c)))
        sole = float(np.max(np.hypot(*_sole_points(fp.sole).T))) + toe_ahead + hm.resolution
        self.reach = m.reach
        self.n = int(np.ceil((m.reach + max(patch, sole)) / hm.resolution)) + 2
        self.tol = min(OBSTACLE_TOLERANCE, fp.eps, fp.z_max, toe_tolerance)
        size = 2 * self.n + 1
        hi = ndimage.maximum_filter(np.where(np.isnan(hm.grid), np.inf, hm.grid), size=size, mode="constant", cval=np.inf)
        lo = ndimage.minimum_filter(np.where(np.isnan(hm.grid), -np.inf, hm.grid), size=size, mode="constant", cval=-np.inf)
        #: Flat per map cell, flattened, a trailing False off the map (`HeightMap.flat_index`).
        self.flat = np.append((hi - lo <= self.tol).ravel(), False)
        self.hm = hm

    def covers(self, stance: np.ndarray, swing_from: np.ndarray) -> bool:
        """Whether every candidate step of the foot at `swing_from` beside the stance foot
        `stance` (x, y, ...) has the verdicts the class docstring names."""
        if math.hypot(float(swing_from[0] - stance[0]), float(swing_from[1] - stance[1])) > self.reach:
            return False
        return bool(self.flat[self.cell(float(stance[0]), float(stance[1]))])

    def cell(self, x: float, y: float) -> int:
        """`HeightMap.flat_index` of one point, in Python floats (the same arithmetic, without
        numpy's per-call cost)."""
        hm = self.hm
        ny, nx = hm.shape
        i = math.floor((x - hm.origin[0]) * (1.0 / hm.resolution))
        j = math.floor((y - hm.origin[1]) * (1.0 / hm.resolution))
        return j * nx + i if 0 <= i < nx and 0 <= j < ny else ny * nx
