"""Phase clock and swing-height profile of one discrete step (DESIGN "Phases and swing", eq. 11).

A step's phase φ runs over [0, 1): prepare (double support) [0, 0.3), swing (single support)
[0.3, 0.7], land (double support) (0.7, 1).
"""

from __future__ import annotations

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
