"""The 15-D command layout: the one definition every producer and reader of a command uses.

Index layout (see ``docs/command.md``):

* 0-2   ``vx, vy, vyaw`` — pelvis velocity in the heading frame (walk mode);
* 3     ``h`` — pelvis height above the supporting sole;
* 4-5   ``roll, pitch`` — torso roll and pitch in the heading frame;
* 6     ``yaw`` — torso yaw relative to the pelvis;
* 7-10  ``left_x, left_y, left_z, left_yaw`` — left foot target in the stance (right) foot frame;
* 11-14 the same for the right foot, in the left foot frame.

A leaf module (numpy only) so the command generator, the simulator and the experts import it
without importing each other.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

__all__ = [
    "COMMAND_DIM",
    "CHANNELS",
    "VEL",
    "POSTURE",
    "H",
    "ROLL",
    "PITCH",
    "YAW",
    "FOOT",
    "FEET",
    "channel_index",
    "CommandParts",
    "make_command",
    "read_command",
]

#: Length of the command vector.
COMMAND_DIM = 15
#: Names of the 15 channels, in index order.
CHANNELS: tuple[str, ...] = (
    "vx", "vy", "vyaw", "h", "roll", "pitch", "yaw",
    "left_x", "left_y", "left_z", "left_yaw",
    "right_x", "right_y", "right_z", "right_yaw",
)  # fmt: skip  # one row each: velocity and posture, left foot, right foot
#: Pelvis velocity (vx, vy, vyaw).
VEL = slice(0, 3)
#: Posture (h, roll, pitch, yaw).
POSTURE = slice(3, 7)
#: Single posture channels.
H, ROLL, PITCH, YAW = 3, 4, 5, 6
#: Foot target (x, y, z, yaw) of each side, in the other foot's frame.
FOOT: dict[str, slice] = {"left": slice(7, 11), "right": slice(11, 15)}
#: Both foot targets.
FEET = slice(7, 15)


def channel_index(names: list[str] | tuple[str, ...]) -> np.ndarray:
    """Indices of command channels by name; a clear error for an unknown one."""
    bad = [n for n in names if n not in CHANNELS]
    if bad:
        raise KeyError(f"unknown command channels {bad}; channels are {list(CHANNELS)}")
    return np.array([CHANNELS.index(n) for n in names], dtype=int)


class CommandParts(NamedTuple):
    """A command split by meaning (views into the vector, not copies)."""

    vel: np.ndarray  # (3,) vx, vy, vyaw
    posture: np.ndarray  # (4,) h, roll, pitch, yaw
    left: np.ndarray  # (4,) x, y, z, yaw of the left foot in the right foot frame
    right: np.ndarray  # (4,) the same for the right foot


def make_command(vel: ArrayLike | None = None, posture: ArrayLike | None = None, feet: dict[str, ArrayLike] | None = None) -> np.ndarray:
    """A command vector from its parts; parts left out are zero."""
    c = np.zeros(COMMAND_DIM)
    if vel is not None:
        c[VEL] = vel
    if posture is not None:
        c[POSTURE] = posture
    for side, target in (feet or {}).items():
        if side not in FOOT:
            raise KeyError(f"unknown foot {side!r}; feet are {list(FOOT)}")
        c[FOOT[side]] = target
    return c


def read_command(c: np.ndarray) -> CommandParts:
    """The parts of a command vector; a clear error for a wrong shape."""
    c = np.asarray(c)
    if c.shape != (COMMAND_DIM,):
        raise ValueError(f"a command has shape ({COMMAND_DIM},), got {c.shape}")
    return CommandParts(c[VEL], c[POSTURE], c[FOOT["left"]], c[FOOT["right"]])
