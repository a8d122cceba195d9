"""Swing-foot reference of one step: eq. 11 height profile along a smoothstep-timed path."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from strider_plan.frames import wrap_angle
from strider_plan.planning.swing import swing_height, swing_horizontal

__all__ = ["SwingPlan", "SwingRef", "riser_window_start"]


@dataclass
class SwingRef:
    pos: np.ndarray
    vel: np.ndarray
    acc: np.ndarray
    yaw: float
    yaw_rate: float


@dataclass
class SwingPlan:
    """A swing from ``start`` to ``target`` (foot-frame positions, world) and yaws, apex ``clearance``."""

    side: str
    start: np.ndarray
    start_yaw: float
    target: np.ndarray
    target_yaw: float
    clearance: float
    #: swing-progress window of the horizontal motion (and yaw); the height uses the whole swing
    horizontal: tuple[float, float] = (0.0, 1.0)

    def ref(self, s: float, s_rate: float) -> SwingRef:
        """Reference at progress ``s`` ∈ [0, 1] moving at ``s_rate`` = ds/dt (1/s).

        The horizontal motion (and yaw) runs over the ``horizontal`` window; the height
        follows eq. 11 over the whole swing, so the swing begins with a lift and ends with a
        vertical descent.
        """
        s = float(np.clip(s, 0.0, 1.0))
        horizontal_start, horizontal_end = self.horizontal
        span = horizontal_end - horizontal_start
        sh = float(np.clip((s - horizontal_start) / span, 0.0, 1.0))
        rh = s_rate / span if horizontal_start <= s < horizontal_end else 0.0
        wh = float(swing_horizontal(sh))
        dwh = 6.0 * sh * (1.0 - sh)
        ddwh = 6.0 - 12.0 * sh if horizontal_start <= s < horizontal_end else 0.0
        d = self.target - self.start
        pos = self.start + wh * d
        vel = dwh * rh * d
        acc = ddwh * rh**2 * d
        # Eq. 11 evaluated at the smoothstep weight w(s): the paper's height profile with zero
        # vertical velocity at lift-off and touch-down.
        w = float(swing_horizontal(s))
        dw = 6.0 * s * (1.0 - s)
        ddw = 6.0 - 12.0 * s
        pos[2] = float(swing_height(w, self.start[2], self.target[2], self.clearance))
        dzdw = (self.target[2] - self.start[2]) + 4.0 * self.clearance * (1.0 - 2.0 * w)
        vel[2] = dzdw * dw * s_rate
        acc[2] = (-8.0 * self.clearance * dw**2 + dzdw * ddw) * s_rate**2
        dyaw = float(wrap_angle(self.target_yaw - self.start_yaw))
        return SwingRef(pos, vel, acc, self.start_yaw + wh * dyaw, dwh * rh * dyaw)


def riser_window_start(z_start: float, z_target: float, clearance: float, distance: float, gap: float, z_clear: float, horizontal_end: float, s_max: float, samples: int = 101) -> float:
    """Earliest start s0 of the horizontal window [s0, horizontal_end] such that the foot has moved
    forward at most ``gap`` (of ``distance``) until its eq. 11 height reaches ``z_clear``: the toe stays
    short of a riser ``gap`` ahead of it until the sole is above the riser's top. ``s_max`` if none."""
    s = np.linspace(0.0, 1.0, samples)
    z = swing_height(swing_horizontal(s), z_start, z_target, clearance)
    low = (z < z_clear) & (np.arange(samples) < int(np.argmax(z)))  # still rising toward the apex
    for s0 in np.linspace(0.0, s_max, 61):
        wh = swing_horizontal(np.clip((s - s0) / (horizontal_end - s0), 0.0, 1.0))
        if not np.any(low & (wh * distance > gap)):
            return float(s0)
    return float(s_max)
