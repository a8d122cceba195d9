"""The paper's three-criterion foothold filter (§III-B.3, eqs. 1-6), vectorised over candidates.

Pipeline for M candidates at once, no Python loop per candidate:
1. Envelope (eq. 1): half-extents a (rear), b (front), c (lateral) of the inflated sole turned by
   the candidate's yaw ψ relative to the stance foot.
2. Patch (eq. 2): heights h_ik = H(x + Δx_i, y + Δy_k) from the conservative height map, with
   Δx ∈ {−a, 0, b}, Δy ∈ {−c, 0, c} along the stance-foot frame's axes (an odd N×N patch when
   `patch` > 3: N/2 evenly spaced offsets each side of 0).
3. Criteria: C1 level band (eq. 3), C2 steady incline (eq. 4, planar form by default), C3
   reachability (eq. 5).
4. Acceptance (eq. 6): (C1 ∨ C2) ∧ C3, with a reason bit for every failed criterion.

C2 "planar" (default): along every row and column each interior sample deviates from the straight
line through that line's two end samples by ≤ ε (the ends sit at unequal offsets −a and b along x,
so plain second differences would reject a plain slope), and every 2×2 twist
h_{i+1,k+1} − h_{i+1,k} − h_{i,k+1} + h_{i,k} is ≤ ε. C2 "paper": eq. 4 read literally, which
bounds only the twist. The twist is zero for any edge parallel to a patch axis, so the literal form
admits a sole straddling a stair nosing; it is kept for reproducing the paper, never the default.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Literal

import numpy as np

from ..terrain.heightmap import HeightMap

if TYPE_CHECKING:
    from ..robots.config import RobotConfig

#: Reason bits of a rejected candidate.
REASON_C1 = 1
REASON_C2 = 2
REASON_C3 = 4
REASON_OFF_MAP = 8
REASON_NAMES = {REASON_C1: "c1", REASON_C2: "c2", REASON_C3: "c3", REASON_OFF_MAP: "off_map"}


@dataclass(frozen=True)
class SoleExtents:
    """Sole of the foot measured from the foot frame: rear, front and lateral half-width (m)."""

    l_r: float
    l_f: float
    w: float


@dataclass(frozen=True)
class FilterParams:
    """Thresholds of the filter. Robot configs carry the defaults (see `from_robot`)."""

    sole: SoleExtents
    #: C1 band height and C2 planarity tolerance ε (m).
    eps: float = 0.02
    #: C3 largest reachable height change |mean h − h_stance| (m).
    z_max: float = 0.25
    #: Inflation κ of the sole envelope (dimensionless, ≥ 1 keeps a margin round the sole).
    kappa: float = 1.2
    #: C2 form: "planar" (default) or "paper" (eq. 4 literally: twist only).
    c2: Literal["planar", "paper"] = "planar"
    #: Samples per patch side: 3 is the paper's 3×3; 5 or 7 see smaller risers.
    patch: int = 3

    def __post_init__(self) -> None:
        if self.patch < 3 or self.patch % 2 == 0:
            raise ValueError(f"patch must be an odd number ≥ 3, got {self.patch}")
        if self.c2 not in ("planar", "paper"):
            raise ValueError(f"c2 must be 'planar' or 'paper', got {self.c2!r}")
        if self.eps <= 0 or self.z_max <= 0 or self.kappa <= 0:
            raise ValueError("eps, z_max and kappa must be > 0")

    def with_(self, **changes: object) -> FilterParams:
        return replace(self, **{k: v for k, v in changes.items() if v is not None})

    @classmethod
    def from_robot(cls, cfg: RobotConfig, **overrides: object) -> FilterParams:
        """Defaults from a robot config (`cfg.feet.sole` and `cfg.filter`), then `overrides`."""
        s = cfg.feet.sole
        f = cfg.filter
        return cls(sole=SoleExtents(s.l_r, s.l_f, s.w), eps=f.eps, z_max=f.z_max, kappa=f.kappa, c2=f.c2, patch=f.samples).with_(**overrides)


@dataclass
class FilterResult:
    """Per-candidate verdicts; every array has the candidates' broadcast shape."""

    accepted: np.ndarray
    c1: np.ndarray
    c2: np.ndarray
    c3: np.ndarray
    z: np.ndarray  # conservative target height H(x, y) (NaN off the map)
    dz: np.ndarray  # mean patch height − stance height
    reasons: np.ndarray  # uint8 bitmask of REASON_* for rejected candidates, 0 when accepted
    heights: np.ndarray | None = field(default=None, repr=False)  # (..., N, N) samples, on request

    def reason_names(self, index: int | tuple[int, ...] = ()) -> list[str]:
        """Names of the failed criteria of one candidate (empty when accepted)."""
        bits = int(np.asarray(self.reasons)[index])
        return [name for bit, name in REASON_NAMES.items() if bits & bit]

    def record(self, index: int | tuple[int, ...] = ()) -> dict:
        """One candidate as the CLI's JSON record."""
        z = float(np.asarray(self.z)[index])
        return {
            "accepted": bool(np.asarray(self.accepted)[index]),
            "c1": bool(np.asarray(self.c1)[index]),
            "c2": bool(np.asarray(self.c2)[index]),
            "c3": bool(np.asarray(self.c3)[index]),
            "z": None if np.isnan(z) else z,
            "reasons": self.reason_names(index),
        }


def envelope(yaw_rel: np.ndarray, p: FilterParams) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Eq. 1: rear a, front b and lateral c half-extents for a foot turned by `yaw_rel`."""
    ay = np.abs(yaw_rel)
    cs, sn = np.cos(ay), np.sin(ay)
    s = p.sole
    a = p.kappa * (s.l_r * cs + s.w * sn)
    b = p.kappa * (s.l_f * cs + s.w * sn)
    c = p.kappa * (max(s.l_f, s.l_r) * sn + s.w * cs)
    return a, b, c


def _unit_offsets(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Offsets of an odd n-point side as (negative-side weights, positive-side weights).

    Offset_i = neg_i · (−a) + pos_i · b; 0 sits in the middle.
    """
    h = n // 2
    neg = np.concatenate([np.linspace(1.0, 0.0, h + 1), np.zeros(h)])
    pos = np.concatenate([np.zeros(h), np.linspace(0.0, 1.0, h + 1)])
    return neg, pos


@dataclass(frozen=True)
class PatchOffsets:
    """Patch geometry of fixed candidates (`FootholdFilter.patch_offsets`): sample offsets along
    the stance frame's x (N, M) and y (N, M) axes and the interior x samples' fractions (N−2, M)."""

    dxs: np.ndarray
    dys: np.ndarray
    fx: np.ndarray


#: FilterResult's per-candidate fields and their dtypes.
_FIELDS = (("accepted", bool), ("c1", bool), ("c2", bool), ("c3", bool), ("z", float), ("dz", float), ("reasons", np.uint8))


class FootholdFilter:
    """(C1 ∨ C2) ∧ C3 on a height map, for arrays of candidates.

    Internally candidates are flattened and processed in chunks of `chunk`; each of the N×N samples
    is a vector over the chunk, so every reduction is an elementwise operation over candidates.
    """

    chunk: int = 32768

    def __init__(self, heightmap: HeightMap, params: FilterParams) -> None:
        self.hm = heightmap
        self.params = params
        self._neg, self._pos = _unit_offsets(params.patch)
        #: C2's row fractions: interior y offsets, evenly spaced from −c to c, (1, N−2, 1).
        self._fy = (np.arange(1, params.patch - 1) / (params.patch - 1))[None, :, None]

    def evaluate(
        self,
        x: np.ndarray | float,
        y: np.ndarray | float,
        yaw_rel: np.ndarray | float = 0.0,
        stance_yaw: np.ndarray | float = 0.0,
        stance_height: np.ndarray | float = 0.0,
        *,
        keep_heights: bool = False,
    ) -> FilterResult:
        """Verdicts for candidates at world (x, y), yaw relative to the stance foot, whose stance
        frame has world yaw `stance_yaw` and stands on terrain at `stance_height`."""
        arrays = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (x, y, yaw_rel, stance_yaw, stance_height)))
        shape = arrays[0].shape
        flat = [a.ravel() for a in arrays]
        m = flat[0].size
        n = self.params.patch
        out = {k: np.empty(m, dtype) for k, dtype in _FIELDS}
        if m <= self.chunk:  # one chunk (the planners' case): its arrays are the result
            res = self._evaluate_chunk(*flat)
            fields = {k: np.asarray(res[k], dtype).reshape(shape) for k, dtype in _FIELDS}
            return FilterResult(**fields, heights=res["h"].transpose(2, 0, 1).reshape(shape + (n, n)).copy() if keep_heights else None)
        heights = np.empty((m, n, n)) if keep_heights else None
        for s0 in range(0, m, self.chunk):
            sl = slice(s0, min(m, s0 + self.chunk))
            res = self._evaluate_chunk(*(a[sl] for a in flat))
            for k in out:
                out[k][sl] = res[k]
            if heights is not None:
                heights[sl] = res["h"].transpose(2, 0, 1)
        fields = {k: v.reshape(shape) for k, v in out.items()}
        return FilterResult(**fields, heights=None if heights is None else heights.reshape(shape + (n, n)))

    def patch_offsets(self, yaw_rel: np.ndarray) -> PatchOffsets:
        """The patch geometry of candidates turned by `yaw_rel` (1-D) relative to their stance
        foot, for `evaluate_rows` (the planner's batch path: computed once per lattice)."""
        a, b, c = envelope(np.asarray(yaw_rel, dtype=float).ravel(), self.params)
        return PatchOffsets(*self._offsets(a, b, c))

    def evaluate_rows(self, x: np.ndarray, y: np.ndarray, offsets: PatchOffsets, rows: np.ndarray, stance_yaw: float, stance_height: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The batch path: (accepted, reasons, z) of candidates at world (x, y) (1-D) whose patch
        geometry is row `rows` of `offsets` (`patch_offsets`), all beside one stance foot (world
        yaw `stance_yaw`, height `stance_height`). The same samples and criteria as `evaluate`,
        without its broadcasting and its per-criterion record: C2 is evaluated only on the
        candidates C1 rejects (C1 ∨ C2 is all acceptance needs), and an off-map sample fails C1,
        C2 and C3 through its NaN alone."""
        n = self.params.patch
        # One compiled loop for a chunk; for a single candidate numpy sums C3's mean pairwise,
        # so the numpy form (the reference) runs there.
        rows_of = self._rows_compiled if x.size > 1 else self._rows_numpy
        h, shape_ok, c3, off_map = rows_of(x, y, offsets, rows, np.cos(stance_yaw), np.sin(stance_yaw), stance_height)
        accepted = shape_ok & c3
        if accepted.all():
            reasons = np.zeros(accepted.shape, np.uint8)
        else:
            reasons = np.where(shape_ok, 0, REASON_C1 | REASON_C2) | np.where(c3, 0, REASON_C3) | np.where(off_map, REASON_OFF_MAP, 0)
        return accepted, reasons, h[n // 2, n // 2]

    def _rows_numpy(self, x: np.ndarray, y: np.ndarray, offsets: PatchOffsets, rows: np.ndarray, cs: float, sn: float, stance_height: float) -> tuple[np.ndarray, ...]:
        """`evaluate_rows`' patch heights (N, N, M), C1 ∨ C2 (C2 only where C1 fails), C3 and
        off-map flags, as numpy expressions."""
        p, n = self.params, self.params.patch
        h = self._heights(x, y, offsets.dxs[:, rows], offsets.dys[:, rows], cs, sn)
        flat = h.reshape(n * n, -1)
        hmax = np.maximum.reduce(flat, axis=0)
        shape_ok = (hmax - np.minimum.reduce(flat, axis=0)) <= p.eps
        if not shape_ok.all():
            bad = (~shape_ok).nonzero()[0]
            shape_ok[bad] = self._c2(h[:, :, bad], offsets.fx[:, rows[bad]])
        c3 = np.abs(np.add.reduce(flat, axis=0) / (n * n) - stance_height) <= p.z_max
        return h, shape_ok, c3, np.isnan(hmax)

    def _rows_compiled(self, x: np.ndarray, y: np.ndarray, offsets: PatchOffsets, rows: np.ndarray, cs: float, sn: float, stance_height: float) -> tuple[np.ndarray, ...]:
        """`_rows_numpy` bit for bit for two or more candidates, in one compiled loop
        (`footholds.kernels`, numba: imported here, so only the planner, which imports it with
        itself, loads numba)."""
        from .kernels import patch_rows

        p, hm = self.params, self.hm
        inv = 1.0 / hm.resolution
        ny, nx = hm.shape
        axes = (cs * inv, sn * inv, -sn * inv, cs * inv)  # the stance frame's axes in map cells, as `_heights` has them
        planar = p.c2 == "planar" and p.patch > 2
        return patch_rows(
            x, y, offsets.dxs, offsets.dys, offsets.fx, rows, float(hm.origin[0]), float(hm.origin[1]), inv, *axes, nx, ny, hm._flat, self._fy.ravel(), planar, p.eps, p.z_max, float(stance_height)
        )

    def _c2(self, h: np.ndarray, fx: np.ndarray) -> np.ndarray:
        """C2 (eq. 4, see the module docstring) on patch heights `h` (N, N, M) with column fractions `fx` (False where a sample is NaN)."""
        p, n = self.params, self.params.patch
        twist = np.maximum.reduce(np.abs(h[1:, 1:] - h[1:, :-1] - h[:-1, 1:] + h[:-1, :-1]).reshape((n - 1) ** 2, -1), axis=0)
        c2 = twist <= p.eps
        if p.c2 == "planar" and n > 2:
            tol = p.eps
            # Columns: interior x offsets, a fraction fx of the way from −a to b.
            col = np.abs(h[1:-1] - h[:1] - (h[-1:] - h[:1]) * fx[:, None, :]) <= tol
            # Rows: interior y offsets, evenly spaced from −c to c.
            row = np.abs(h[:, 1:-1] - h[:, :1] - (h[:, -1:] - h[:, :1]) * self._fy) <= tol
            c2 &= np.logical_and.reduce(col.reshape(-1, col.shape[-1]), axis=0) & np.logical_and.reduce(row.reshape(-1, row.shape[-1]), axis=0)
        return c2

    def _offsets(self, a: np.ndarray, b: np.ndarray, c: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Sample offsets (eq. 2) along the stance frame's x (N, M) and y (N, M) axes of
        envelopes (a, b, c), and the interior x samples' fractions of the way from −a to b (N−2, M)."""
        dxs = -a * self._neg[:, None] + b * self._pos[:, None]
        dys = c * (self._pos - self._neg)[:, None]
        fx = (a * (1 - self._neg[1:-1, None]) + b * self._pos[1:-1, None]) / (a + b)
        return dxs, dys, fx

    def _heights(self, x: np.ndarray, y: np.ndarray, dxs: np.ndarray, dys: np.ndarray, cs: np.ndarray | float, sn: np.ndarray | float) -> np.ndarray:
        """Conservative heights (N, N, M) of the patch samples (NaN off the map): sample (i, k)
        sits dxs[i] along the stance frame's x axis (world yaw with cosine `cs`, sine `sn`) and
        dys[k] along its y axis."""
        hm = self.hm
        inv = 1.0 / hm.resolution
        ny, nx = hm.shape
        # Candidate centre and the stance-frame axes in cell units.
        gx, gy = (x - hm.origin[0]) * inv, (y - hm.origin[1]) * inv
        ux, uy, vx, vy = cs * inv, sn * inv, -sn * inv, cs * inv
        row_x, row_y = (gx + ux * dxs)[:, None, :], (gy + uy * dxs)[:, None, :]
        ci = np.floor(row_x + vx * dys[None, :, :]).astype(np.int64)
        cj = np.floor(row_y + vy * dys[None, :, :]).astype(np.int64)
        idx = cj * nx + ci
        # Off the map: a negative index reads as a huge unsigned one, so two comparisons do.
        np.putmask(idx, (ci.view(np.uint64) >= nx) | (cj.view(np.uint64) >= ny), ny * nx)
        return hm._flat[idx]

    def _evaluate_chunk(self, x: np.ndarray, y: np.ndarray, yaw_rel: np.ndarray, stance_yaw: np.ndarray, stance_height: np.ndarray) -> dict:
        dxs, dys, fx = self._offsets(*envelope(yaw_rel, self.params))
        return self._verdicts(self._heights(x, y, dxs, dys, np.cos(stance_yaw), np.sin(stance_yaw)), fx, stance_height)

    def _verdicts(self, h: np.ndarray, fx: np.ndarray, stance_height: np.ndarray | float) -> dict:
        """The criteria (eqs. 3-6) on patch heights `h` (N, N, M) with column fractions `fx`."""
        p, n = self.params, self.params.patch
        flat = h.reshape(n * n, -1)
        hmax = flat.max(axis=0)
        hmin = flat.min(axis=0)
        off_map = np.isnan(hmax)
        # A NaN sample (off the map) fails every comparison below: C1, C2 and C3 are False there.
        c1 = (hmax - hmin) <= p.eps
        c2 = self._c2(h, fx)
        dz = np.add.reduce(flat, axis=0) / (n * n) - stance_height
        c3 = np.abs(dz) <= p.z_max
        shape_ok = c1 | c2
        accepted = shape_ok & c3
        reasons = np.where(shape_ok, 0, REASON_C1 | REASON_C2) | np.where(c3, 0, REASON_C3)
        reasons = np.where(off_map, reasons | REASON_OFF_MAP, reasons)
        reasons = np.where(accepted, 0, reasons)
        z = h[n // 2, n // 2]  # the centre sample: H(x, y)
        return {"accepted": accepted, "c1": c1, "c2": c2, "c3": c3, "z": z, "dz": dz, "reasons": reasons, "h": h}
