"""Stage 4 of the tick: the external-load observer.

A disturbance observer on the robot's linear momentum, F = m (a_CoM − g) − Σ f_feet from the
measured CoM acceleration and the foot contact forces, low-passed. Its vertical part is a carried
object's weight (applied at the holding hands while the command says an object is attached); its
horizontal part is a steady push (a knee against a table: applied at the CoM while standing, the DCM
reference shifted so the CoP stays where it was planned).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .command import Mode
from .geometry import clip, norm
from .wbc import WholeBodyQP

__all__ = ["LoadParams", "LoadObserver"]


@dataclass(frozen=True)
class LoadParams:
    """External-load estimate and its compensation (forces in N)."""

    filter_tau: float = 0.15  #: low-pass time constant of the estimate (s)
    max_vertical: float = 60.0  #: largest carried weight compensated
    max_horizontal: float = 80.0  #: largest horizontal force compensated
    horizontal_deadband: float = 5.0  #: horizontal estimates below this are ignored (noise)
    max_shift: float = 0.07  #: largest DCM-reference shift from the horizontal force (m)


class LoadObserver:
    """The low-passed external force on the robot (``f_ext``, world) and the part compensated."""

    def __init__(self, params: LoadParams, mass: float, gravity: np.ndarray) -> None:
        self.p, self.mass, self.gravity = params, mass, np.asarray(gravity, float)
        self.reset()

    def reset(self) -> None:
        self.f_ext = np.zeros(3)
        self._prev: tuple[float, np.ndarray] | None = None

    def update(self, t: float, comv: np.ndarray, foot_force3: np.ndarray | None, mode: Mode, holding: bool, known_payload: bool) -> tuple[float | None, np.ndarray | None]:
        """Update the estimate from the CoM velocity and the feet's 3-D contact forces ((2, 3), world;
        ``None``: nothing is estimated); return the vertical load at the holding hands (N, ≤ 0; None
        unless ``holding`` an object whose mass is not ``known_payload``) and the horizontal force at the
        CoM (N; None unless standing)."""
        lp = self.p
        if foot_force3 is None:
            self.f_ext[:] = 0.0
            self._prev = None
            return None, None
        if self._prev is not None and t > self._prev[0]:
            t0, v0 = self._prev
            acc = (comv - v0) / (t - t0)
            raw = self.mass * (acc - self.gravity) - np.asarray(foot_force3, float).sum(axis=0)
            k = min(1.0, (t - t0) / lp.filter_tau)
            self.f_ext += k * (raw - self.f_ext)
        self._prev = (t, comv.copy())
        f_hand = float(clip(self.f_ext[2], -lp.max_vertical, 0.0)) if holding and not known_payload else None
        f_xy = None
        if mode == "stand":
            f = self.f_ext[:2].copy()
            n = norm(f)
            if n > lp.horizontal_deadband:
                f *= min(1.0, lp.max_horizontal / n)
                f_xy = f
        return f_hand, f_xy

    def dcm_shift(self, f_xy: np.ndarray, omega: float) -> np.ndarray:
        """LIPM with a steady force F: c̈ = ω²(c − p) + F/m, so the DCM (and CoM) rest F/(mω²) ahead of
        the CoP: the shift of the DCM reference that keeps the CoP where it was planned."""
        shift = -f_xy / (self.mass * omega**2)
        n = norm(shift)
        if n > self.p.max_shift:
            shift *= self.p.max_shift / n
        return shift

    @staticmethod
    def generalized_force(qp: WholeBodyQP, holding: tuple[str, ...], f_hand: float | None, f_xy: np.ndarray | None) -> np.ndarray | None:
        """Generalized force (nv) of the compensated load on ``qp``'s model (a
        :class:`~.wbc.WholeBodyQP` after ``com()``): the carried weight split over the holding hands
        (``Jᵀ F`` at the hand sites), the horizontal force at the CoM."""
        if f_hand is None and f_xy is None:
            return None
        out = np.zeros(qp.nv)
        if f_hand is not None:
            for side in holding:
                out += qp.site(f"{side}_hand").J[2] * (f_hand / len(holding))
        if f_xy is not None:
            out += qp.com_jacobian()[:2].T @ f_xy
        return out
