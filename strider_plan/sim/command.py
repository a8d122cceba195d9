"""What the runner hands the policies each policy step: the 15-D command and its context.

``CommandFrame`` is the sim layer's view of the command stream (layout in ``strider_plan.commands.layout``); the
command generator's output is adapted to it in ``strider_plan.sim.sources``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from strider_plan.commands.layout import CHANNELS, COMMAND_DIM, H, channel_index
from strider_plan.commands.state import CommandedStep

__all__ = ["CHANNELS", "channel_index", "Posture", "CommandFrame", "CommandedStep"]


@dataclass
class Posture:
    """A whole-body posture (the IK's output): pelvis pose and joints in ``cfg.joints`` order."""

    base_pos: np.ndarray
    base_R: np.ndarray
    q: np.ndarray


@dataclass
class CommandFrame:
    """The command at one policy step.

    ``hand_pos``/``hand_R``: world targets of the hands (None: no target, hold q0);
    ``posture``: the IK posture behind the command (read by the ``replay`` policy);
    ``step``: index into the source's ``commanded_steps`` of the step being executed.
    """

    t: float
    command: np.ndarray  # (COMMAND_DIM,), laid out as in strider_plan.commands.layout
    phase: np.ndarray  # (2,) left, right in [0, 1)
    mode: str  # stand | walk | step
    hand_pos: np.ndarray | None = None  # (2, 3)
    hand_R: np.ndarray | None = None  # (2, 3, 3)
    posture: Posture | None = None
    step: int | None = None
    attach: dict[str, list[str]] = field(default_factory=dict)  # object -> hands holding it
    attach_mass: dict[str, float] = field(default_factory=dict)  # held object -> its mass (kg, privileged: the scenario's ObjectSpec.mass)

    @staticmethod
    def standing(t: float, height: float) -> CommandFrame:
        c = np.zeros(COMMAND_DIM)
        c[H] = height
        return CommandFrame(t=t, command=c, phase=np.zeros(2), mode="stand")
