"""What an expert reads each tick: the 15-D command (docs/command.md), the leg phases, hand targets.

The index layout is defined once in ``strider_plan.commands.layout``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from strider_plan.commands.layout import COMMAND_DIM, FEET, FOOT, PITCH, ROLL, VEL, YAW, H
from strider_plan.robots.config import SIDES

__all__ = ["Mode", "ExpertInput", "infer_mode", "VEL", "H", "ROLL", "PITCH", "YAW", "FOOT", "COMMAND_DIM"]

Mode = Literal["stand", "walk", "step"]

#: |φ_L − φ_R| within this of 0.5 (mod 1) reads as the anti-phase walking gait.
_ANTIPHASE_TOL = 0.05


@dataclass
class ExpertInput:
    """One tick's input.

    ``phase`` = (φ_left, φ_right) in [0, 1). ``phase_rate`` (1/s) is dφ/dt of the advancing leg(s);
    ``None`` lets the expert estimate it from successive ticks (falling back to its defaults).
    ``hand_targets`` maps ``left``/``right`` to a 4x4 hand pose in the torso frame (upper expert);
    ``None`` holds the nominal arm posture.
    """

    command: np.ndarray
    phase: np.ndarray
    phase_rate: float | None = None
    hand_targets: dict[str, np.ndarray] | None = None
    mode: Mode | None = None

    def __post_init__(self) -> None:
        self.command = np.asarray(self.command, dtype=float)
        self.phase = np.asarray(self.phase, dtype=float)
        if self.command.shape != (COMMAND_DIM,):
            raise ValueError(f"command must have shape ({COMMAND_DIM},), got {self.command.shape}")
        if self.phase.shape != (2,):
            raise ValueError(f"phase must be (φ_left, φ_right), got shape {self.phase.shape}")
        if self.command[H] <= 0.0:
            raise ValueError(f"command[3] (pelvis height h) must be positive, got {self.command[H]}")

    def foot_target(self, side: str) -> np.ndarray:
        return self.command[FOOT[side]]

    def swing_side(self) -> str | None:
        """The stepping leg: the one whose foot channels or phase are non-zero (step mode)."""
        for i, side in enumerate(SIDES):
            if np.count_nonzero(self.command[FOOT[side]]) or self.phase[i] > 0.0:
                return side
        return None


def infer_mode(inp: ExpertInput) -> Mode:
    """Mode from command and phases (paper §III-D): stand (phases 0), walk (anti-phase), step."""
    if inp.mode is not None:
        return inp.mode
    pl, pr = inp.phase
    d = abs(((pl - pr) % 1.0) - 0.5)
    if d < _ANTIPHASE_TOL and not np.count_nonzero(inp.command[FEET]):
        return "walk"
    if inp.swing_side() is not None:
        return "step"
    return "stand"
