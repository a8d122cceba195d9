"""Divergent component of motion (DCM) reference from a piecewise-linear ZMP plan.

LIPM: ξ = c + ċ/ω, ξ̇ = ω (ξ − p). For a ZMP moving linearly over a segment of duration T from
p0 to p1 (ṗ = (p1 − p0)/T) the exact solution is
ξ(t) = p(t) + ṗ/ω + (ξ(T) − p1 − ṗ/ω) e^{ω (t − T)}; the plan ends at rest (ξ = p), and the
recursion runs backwards to the current time. Feedback: p_cmd = p_ref + (1 + k/ω)(ξ − ξ_ref).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["ZmpSegment", "dcm_reference", "zmp_command", "lipm_omega", "GRAVITY"]

GRAVITY = 9.81


def lipm_omega(com_height: float) -> float:
    """ω = √(g / z_c) for the CoM height above the support (m)."""
    if com_height <= 0.0:
        raise ValueError(f"CoM height above the support must be positive, got {com_height}")
    return math.sqrt(GRAVITY / com_height)


@dataclass(frozen=True)
class ZmpSegment:
    """The ZMP moves linearly from ``p0`` to ``p1`` (xy, world) over ``duration`` seconds."""

    duration: float
    p0: np.ndarray
    p1: np.ndarray


def dcm_reference(segments: list[ZmpSegment], omega: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(ξ_ref, ξ̇_ref, p_ref) at the start of the first segment; the last segment ends at rest."""
    if not segments:
        raise ValueError("a ZMP plan needs at least one segment")
    xi = np.asarray(segments[-1].p1, dtype=float).copy()
    for seg in reversed(segments):
        T = max(seg.duration, 1e-9)
        pd = (np.asarray(seg.p1) - np.asarray(seg.p0)) / T
        xi = np.asarray(seg.p0) + pd / omega + (xi - np.asarray(seg.p1) - pd / omega) * np.exp(-omega * T)
    p_ref = np.asarray(segments[0].p0, dtype=float)
    return xi, omega * (xi - p_ref), p_ref


def zmp_command(xi: np.ndarray, xi_ref: np.ndarray, p_ref: np.ndarray, omega: float, gain: float) -> np.ndarray:
    """p_cmd = p_ref + (1 + k/ω)(ξ − ξ_ref)."""
    return p_ref + (1.0 + gain / omega) * (xi - xi_ref)
