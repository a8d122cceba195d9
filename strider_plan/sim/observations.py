"""Observations as data: named terms with sizes, assembled from a list (mjlab style).

A layout is a list of :class:`TermSpec` (``name`` + optional ``scale``, ``joints``,
``channels``, ``period``, ``size``) plus a history length. Each frame is the concatenation of its
terms (each multiplied by its scale); ``history`` frames are stacked oldest first, newest last.
The layout is written into every checkpoint's model card (``policy.yaml``) and read back from it.

Terms (sizes for G1; ``n`` = number of joints selected by ``joints``):

===================  ====  ==========================================================================
name                 size  value
===================  ====  ==========================================================================
base_ang_vel            3  ω_b: IMU gyro, IMU frame
projected_gravity       3  g_b: unit gravity (world −z) in the IMU frame
command         15 / |ch|  the 15-D command (``channels`` selects and orders channels by name)
joint_pos               n  q − q0 (``joints``: all (default) | policy | lower | upper | [names])
joint_vel               n  q̇
last_action      |action|  the policy's own previous action a_{t−1}
phase_sin               2  sin 2πφ (left, right), φ from the command stream
phase_cos               2  cos 2πφ
clock                   2  [sin, cos] of 2π t / ``period`` (legged_gym-style gait clock; t since reset)
clock_legs              4  [sin, cos] for the left leg and for the right leg half a period later
base_lin_vel            3  pelvis linear velocity, pelvis frame
foot_contact_force_z    2  vertical contact force on each foot (N)
com_xy                  2  robot CoM − pelvis, heading frame
ext_force              18  external-pulse point (rel. pelvis) and force on left hand, right hand,
                           torso, heading frame
foot_pose               8  per foot: position rel. pelvis (heading frame) and yaw rel. heading
height_scan        n_s²=121  terrain height − pelvis height on an 11×11, 0.1 m grid around the pelvis
                           (turned with the heading; ``HeightMap.local_grid``)
hand_target            18  per hand: target position (3) + rotation (first two columns, 6) in the
                           torso frame
hand_pose              18  the same for the measured hand frames
===================  ====  ==========================================================================

The heading frame is the pelvis frame flattened to yaw (``frames.heading_frame``).
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from strider_plan.frames import heading_frame, projected_gravity, wrap_angle, yaw_of_mat
from strider_plan.robots import RobotConfig
from strider_plan.sim.command import CHANNELS, CommandFrame, channel_index
from strider_plan.sim.state import EXT_FORCE_BODIES, SimState
from strider_plan.terrain.heightmap import HeightMap

__all__ = [
    "TermSpec",
    "ObsContext",
    "ObsLayoutError",
    "ObservationBuilder",
    "TERMS",
    "PAPER_ACTOR_TERMS",
    "PAPER_CRITIC_TERMS",
    "PAPER_UPPER_TERMS",
    "PAPER_HISTORY",
    "rot6",
]

PAPER_HISTORY = 6


class ObsLayoutError(ValueError):
    """A layout that does not fit the robot or the policy; the message names the term."""


@dataclass(frozen=True)
class TermSpec:
    """One term of a layout, as written in a model card."""

    name: str
    scale: float | tuple[float, ...] = 1.0
    joints: str | tuple[str, ...] | None = None  # joint_pos / joint_vel selection
    channels: tuple[str, ...] | None = None  # command channel selection
    period: float | None = None  # clock period (s)
    size: int | None = None  # declared size; checked against the computed one

    def to_dict(self) -> dict[str, Any]:
        d = {k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(self).items() if v is not None}
        if d.get("scale") == 1.0:
            d.pop("scale")
        return d

    @staticmethod
    def from_dict(d: dict[str, Any] | str) -> TermSpec:
        if isinstance(d, str):
            return TermSpec(name=d)
        d = dict(d)
        extra = set(d) - {"name", "scale", "joints", "channels", "period", "size"}
        if extra or "name" not in d:
            raise ObsLayoutError(f"observation term {d}: needs 'name'; unknown keys {sorted(extra)}")
        for k in ("scale", "joints", "channels"):
            if isinstance(d.get(k), list):
                d[k] = tuple(d[k])
        return TermSpec(**d)


@dataclass
class ObsContext:
    """Everything the terms read at one policy step."""

    state: SimState
    command: CommandFrame
    last_action: np.ndarray
    t: float  # time since the policy's reset (s)
    hm: HeightMap
    scan_n: int = 11
    scan_spacing: float = 0.1


@dataclass(frozen=True)
class _Resolved:
    """A term bound to a robot and a policy: its size, its function and its scale vector."""

    spec: TermSpec
    size: int
    fn: Callable[[ObsContext], np.ndarray]
    scale: np.ndarray


def rot6(R: np.ndarray) -> np.ndarray:
    """Continuous 6-D rotation representation: the first two columns of R, column by column."""
    return np.concatenate([R[..., :, 0], R[..., :, 1]], axis=-1)


def _heading(s: SimState) -> np.ndarray:
    return heading_frame(s.base_R)


def select_joints(sel: str | tuple[str, ...] | None, cfg: RobotConfig, policy_joints: Sequence[str]) -> list[str]:
    if sel is None or sel == "all":
        return list(cfg.joints)
    if sel == "policy":
        return list(policy_joints)
    if sel == "lower":
        return cfg.lower_joints
    if sel == "upper":
        return cfg.upper_joints
    if isinstance(sel, str):
        raise ObsLayoutError(f"joints: expected all | policy | lower | upper or a list of names, got {sel!r}")
    bad = [j for j in sel if j not in cfg.joints]
    if bad:
        raise ObsLayoutError(f"joints {bad} are not joints of robot {cfg.name}")
    return list(sel)


def _bind(spec: TermSpec, cfg: RobotConfig, policy_joints: Sequence[str], q0: np.ndarray, n_action: int, scan_n: int) -> tuple[int, Callable[[ObsContext], np.ndarray]]:
    """Size and function of a term."""
    name = spec.name
    if name in ("joint_pos", "joint_vel"):
        names = select_joints(spec.joints, cfg, policy_joints)
        idx = cfg.joint_index(names)
        q0_sel = q0[idx]
        if name == "joint_pos":
            return len(idx), lambda c: c.state.q[idx] - q0_sel
        return len(idx), lambda c: c.state.qd[idx]
    if spec.joints is not None:
        raise ObsLayoutError(f"term {name!r}: 'joints' only applies to joint_pos / joint_vel")
    if name == "command":
        ch = channel_index(spec.channels) if spec.channels is not None else np.arange(len(CHANNELS))
        return len(ch), lambda c: c.command.command[ch]
    if spec.channels is not None:
        raise ObsLayoutError(f"term {name!r}: 'channels' only applies to command")
    if name in ("clock", "clock_legs"):
        if spec.period is None or spec.period <= 0:
            raise ObsLayoutError(f"term {name!r}: needs a positive 'period' (s)")
        w = 2 * np.pi / spec.period
        if name == "clock":
            return 2, lambda c: np.array([np.sin(w * c.t), np.cos(w * c.t)])
        return 4, lambda c: np.array([np.sin(w * c.t), np.cos(w * c.t), np.sin(w * c.t + np.pi), np.cos(w * c.t + np.pi)])
    fixed: dict[str, tuple[int, Callable[[ObsContext], np.ndarray]]] = {
        "base_ang_vel": (3, lambda c: c.state.imu_gyro),
        "projected_gravity": (3, lambda c: projected_gravity(c.state.imu_R)),
        "last_action": (n_action, lambda c: c.last_action),
        "phase_sin": (2, lambda c: np.sin(2 * np.pi * c.command.phase)),
        "phase_cos": (2, lambda c: np.cos(2 * np.pi * c.command.phase)),
        "base_lin_vel": (3, lambda c: c.state.base_R.T @ c.state.base_lin_vel),
        "foot_contact_force_z": (2, lambda c: c.state.foot_force[:, 2]),
        "com_xy": (2, lambda c: (_heading(c.state).T @ (c.state.com - c.state.base_pos))[:2]),
        "ext_force": (6 * 3, _ext_force),
        "foot_pose": (8, _foot_pose),
        "height_scan": (scan_n * scan_n, _height_scan),
        "hand_target": (18, _hand_target),
        "hand_pose": (18, lambda c: _hands_in_torso(c.state, c.state.hand_pos, c.state.hand_R)),
    }
    if name not in fixed:
        raise ObsLayoutError(f"unknown observation term {name!r}; known: {sorted(TERMS)}")
    return fixed[name]


def _ext_force(c: ObsContext) -> np.ndarray:
    s = c.state
    H = _heading(s)
    k = [EXT_FORCE_BODIES.index(b) for b in ("left_hand", "right_hand", "torso")]
    act = np.linalg.norm(s.ext_force[k], axis=1) > 0
    pts = np.where(act[:, None], (s.ext_point[k] - s.base_pos) @ H, 0.0)
    frc = s.ext_force[k] @ H
    return np.concatenate([pts, frc], axis=1).ravel()


def _foot_pose(c: ObsContext) -> np.ndarray:
    s = c.state
    H = _heading(s)
    p = (s.foot_pos - s.base_pos) @ H
    yaw = wrap_angle(s.foot_yaw - yaw_of_mat(s.base_R))
    return np.concatenate([p, yaw[:, None]], axis=1).ravel()


def _height_scan(c: ObsContext) -> np.ndarray:
    s = c.state
    g = c.hm.local_grid(float(s.base_pos[0]), float(s.base_pos[1]), s.base_yaw, n=c.scan_n, spacing=c.scan_spacing)
    g = np.where(np.isnan(g), c.hm.min_height, g)  # off the map: the lowest mapped height
    return (g - s.base_pos[2]).ravel()


def _hands_in_torso(s: SimState, pos: np.ndarray, R: np.ndarray) -> np.ndarray:
    Rt = s.torso_R
    p = (pos - s.torso_pos) @ Rt  # (2, 3): Rt^T (p - p_torso)
    r = rot6(np.swapaxes(Rt, -1, -2)[None] @ R)
    return np.concatenate([p, r], axis=1).ravel()


def _hand_target(c: ObsContext) -> np.ndarray:
    cmd = c.command
    if cmd.hand_pos is None or cmd.hand_R is None:
        return _hands_in_torso(c.state, c.state.hand_pos, c.state.hand_R)  # no target: hold where they are
    return _hands_in_torso(c.state, cmd.hand_pos, cmd.hand_R)


#: Names of every known term.
TERMS: tuple[str, ...] = (
    "base_ang_vel", "projected_gravity", "command", "joint_pos", "joint_vel", "last_action", "phase_sin", "phase_cos", "clock", "clock_legs",
    "base_lin_vel", "foot_contact_force_z", "com_xy", "ext_force", "foot_pose", "height_scan",
    "hand_target", "hand_pose",
)  # fmt: skip  # one row each: proprioception, command and clocks; privileged (critic) terms; hand terms

#: The paper's actor frame (§III-B.2): [ω_b, g_b, c(15), q − q0, q̇, a_{t−1}, sin 2πφ, cos 2πφ].
PAPER_ACTOR_TERMS: tuple[TermSpec, ...] = (
    TermSpec("base_ang_vel"),
    TermSpec("projected_gravity"),
    TermSpec("command"),
    TermSpec("joint_pos"),
    TermSpec("joint_vel"),
    TermSpec("last_action"),
    TermSpec("phase_sin"),
    TermSpec("phase_cos"),
)
#: The critic adds the privileged terms.
PAPER_CRITIC_TERMS: tuple[TermSpec, ...] = PAPER_ACTOR_TERMS + (
    TermSpec("base_lin_vel"),
    TermSpec("foot_contact_force_z"),
    TermSpec("com_xy"),
    TermSpec("ext_force"),
    TermSpec("foot_pose"),
    TermSpec("height_scan"),
)
#: The upper policy's frame: hand targets in the torso frame, arm q and q̇, previous action.
PAPER_UPPER_TERMS: tuple[TermSpec, ...] = (
    TermSpec("hand_target"),
    TermSpec("joint_pos", joints="upper"),
    TermSpec("joint_vel", joints="upper"),
    TermSpec("last_action"),
)


@dataclass
class ObservationBuilder:
    """Binds a layout to a robot and a policy and stacks its history.

    ``policy_joints``: the policy's action joints (for ``joints: policy`` and ``last_action``);
    ``q0``: the posture ``joint_pos`` is relative to (``cfg.joints`` order).
    """

    terms: Sequence[TermSpec]
    cfg: RobotConfig
    policy_joints: Sequence[str]
    q0: np.ndarray
    history: int = 1
    scan_n: int = 11
    _bound: list[_Resolved] = field(init=False, repr=False)
    _frames: deque = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if self.history < 1:
            raise ObsLayoutError(f"history must be >= 1, got {self.history}")
        self._bound = []
        for t in self.terms:
            size, fn = _bind(t, self.cfg, self.policy_joints, np.asarray(self.q0, float), len(self.policy_joints), self.scan_n)
            if t.size is not None and t.size != size:
                raise ObsLayoutError(f"observation term {t.name!r}: the card says size {t.size}, robot {self.cfg.name} and this policy give {size}")
            scale = np.broadcast_to(np.asarray(t.scale, float), (size,)) if np.ndim(t.scale) == 0 else np.asarray(t.scale, float)
            if scale.shape != (size,):
                raise ObsLayoutError(f"observation term {t.name!r}: scale has {scale.size} entries, the term has size {size}")
            self._bound.append(_Resolved(t, size, fn, scale))
        self._frames = deque(maxlen=self.history)

    @property
    def frame_size(self) -> int:
        return sum(b.size for b in self._bound)

    @property
    def size(self) -> int:
        return self.frame_size * self.history

    def layout(self) -> list[tuple[str, int, int]]:
        """(name, start, size) of each term within one frame."""
        out, k = [], 0
        for b in self._bound:
            out.append((b.spec.name, k, b.size))
            k += b.size
        return out

    def frame(self, ctx: ObsContext) -> np.ndarray:
        """One frame (scaled terms concatenated), no history."""
        return np.concatenate([b.scale * np.asarray(b.fn(ctx), float).ravel() for b in self._bound])

    def reset(self) -> None:
        self._frames.clear()

    def observe(self, ctx: ObsContext) -> np.ndarray:
        """Push the current frame and return the stacked history (oldest first). Right after
        :meth:`reset` the history is filled with copies of the first frame."""
        f = self.frame(ctx)
        if not self._frames:
            self._frames.extend([f] * self.history)
        else:
            self._frames.append(f)
        return np.concatenate(self._frames)
