"""The training-time foothold sampler (§III-B.3): 12 candidates, keep the accepted one with the
largest height difference from the current foothold, so the policy practises steps of all heights.

Batched over environments: every argument has a leading environment axis.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .filter import FootholdFilter


@dataclass(frozen=True)
class SamplerRanges:
    """Where candidates are drawn, in the stance-foot frame (m, rad)."""

    #: Candidates evaluated per draw (the paper's 12).
    candidates: int = 12
    forward: tuple[float, float] = (-0.15, 0.40)
    #: Lateral distance of the swing foot from the stance foot, toward the swing side.
    lateral: tuple[float, float] = (0.16, 0.35)
    yaw: tuple[float, float] = (-0.4, 0.4)


@dataclass
class SampledFootholds:
    """The chosen target per environment (NaN and `found` False where none was accepted)."""

    found: np.ndarray  # (E,)
    x: np.ndarray  # world
    y: np.ndarray
    z: np.ndarray
    yaw_rel: np.ndarray  # relative to the stance foot
    dx: np.ndarray  # stance frame
    dy: np.ndarray


def sample_footholds(
    filt: FootholdFilter,
    rng: np.random.Generator,
    stance_xy: np.ndarray,
    stance_yaw: np.ndarray,
    stance_height: np.ndarray,
    swing_is_left: np.ndarray,
    ranges: SamplerRanges = SamplerRanges(),
) -> SampledFootholds:
    """Draw `ranges.candidates` targets per environment, filter them together, keep the best."""
    e, n = len(stance_yaw), ranges.candidates
    dx = rng.uniform(*ranges.forward, size=(e, n))
    side = np.where(swing_is_left, 1.0, -1.0)[:, None]
    dy = side * rng.uniform(*ranges.lateral, size=(e, n))
    dyaw = rng.uniform(*ranges.yaw, size=(e, n))
    cs, sn = np.cos(stance_yaw)[:, None], np.sin(stance_yaw)[:, None]
    x = stance_xy[:, 0:1] + cs * dx - sn * dy
    y = stance_xy[:, 1:2] + sn * dx + cs * dy
    res = filt.evaluate(x, y, dyaw, stance_yaw[:, None], stance_height[:, None])
    score = np.where(res.accepted, np.abs(res.dz), -np.inf)
    best = np.argmax(score, axis=1)
    rows = np.arange(e)
    found = np.isfinite(score[rows, best])

    def pick(a: np.ndarray) -> np.ndarray:
        return np.where(found, a[rows, best], np.nan)

    return SampledFootholds(found, pick(x), pick(y), pick(res.z), pick(dyaw), pick(dx), pick(dy))
