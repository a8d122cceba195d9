"""The command generator's interface: what it reads each tick and what it emits.

Input — :class:`MeasuredState`: the robot's base pose and joint positions (from the simulator's
state estimate or the real robot's localisation). The generator computes every frame it needs
(feet, torso, hands) by forward kinematics from it with :class:`RobotKinematics`: this is the
paper's "localisation feedback through forward kinematics".

Output — :class:`CommandTick`, one per policy step (50 Hz by default):

* ``command`` (15,): the 15-D command, docs/command.md (vx, vy, vyaw, h, r, p, ψ, left x y z ψ, right x y z ψ);
* ``phase`` (2,): per-leg phase (left, right) in [0, 1);
* ``mode``: ``stand`` | ``walk`` | ``step``;
* ``hands_torso``: each hand's target pose (4x4) in the torso frame — the upper policy's input;
  ``hands_world``: the same targets placed on the *measured* torso (for metrics and viewers);
* ``swing``: the swing reference of the step in progress (:class:`SwingReference`) or None;
* ``step_index``: index of the step being executed in ``CommandGenerator.commanded_steps``;
* ``touchdown``: True on the first tick after the swing window (φ > 0.7) of a step;
* ``attached``: object name → hands holding it, now; ``events``: the attach/release
  :class:`Event` s raised this tick (carry/place tasks). A simulator welds an attached object to
  the hands (``Event.T_hand_object`` gives the object's pose in each hand frame) and frees it on
  release;
* ``reference_com_xy``/``reference_joints``/``reference_pelvis_R``: during reach/place poses, the
  CoM, joints and pelvis orientation the IK
  planned the pose with (hints for kinematic playback and replay, not policy commands);
* ``task_index``/``task_type``: the scenario task being executed; ``done``: all tasks finished.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np
import pinocchio as pin

from ..frames import quat_to_mat, xyzw_to_wxyz, yaw_of_mat
from ..planning.plan import FootPose, Side, StanceRelative
from ..robots import SIDES, RobotConfig, build_pinocchio, pin_q
from .layout import POSTURE

Mode = Literal["stand", "walk", "step"]

__all__ = ["Mode", "MeasuredState", "BodyFrames", "RobotKinematics", "SwingReference", "CommandedStep", "StepRecord", "Event", "CommandTick", "foot_pose_of"]

#: Frames the generator reads by FK (the fields of BodyFrames).
FK_FRAMES = ("pelvis", "trunk", "left_foot", "right_foot", "left_hand", "right_hand")


@dataclass
class MeasuredState:
    """The robot as measured at one tick.

    ``base_pos`` (3,) pelvis origin in the world; ``base_quat`` (4,) pelvis orientation, **wxyz**
    (MuJoCo order; convert Pinocchio's with ``frames.xyzw_to_wxyz``); ``joints`` (nj,) joint
    positions in ``cfg.joints`` order; ``t`` the time (s), informational (the generator counts
    ticks itself).
    """

    base_pos: np.ndarray
    base_quat: np.ndarray
    joints: np.ndarray
    t: float = 0.0

    @classmethod
    def from_pin_q(cls, cfg: RobotConfig, model: pin.Model, q: np.ndarray, t: float = 0.0) -> MeasuredState:
        """From a Pinocchio/placo configuration (free flyer, xyzw)."""
        from ..robots import pin_joint_vector

        q = np.asarray(q, dtype=float)
        return cls(q[:3].copy(), xyzw_to_wxyz(q[3:7]), pin_joint_vector(cfg, model, q), t)


@dataclass(frozen=True)
class BodyFrames:
    """The measured frame the generator reads each tick: world 4x4 poses (FK of a MeasuredState)."""

    pelvis: np.ndarray
    trunk: np.ndarray
    left_foot: np.ndarray
    right_foot: np.ndarray
    left_hand: np.ndarray
    right_hand: np.ndarray

    def foot(self, side: str) -> np.ndarray:
        """The ``left`` or ``right`` foot (sole) frame."""
        return _by_side(side, self.left_foot, self.right_foot)

    def hand(self, side: str) -> np.ndarray:
        """The ``left`` or ``right`` hand frame."""
        return _by_side(side, self.left_hand, self.right_hand)


def _by_side(side: str, left: np.ndarray, right: np.ndarray) -> np.ndarray:
    if side == "left":
        return left
    if side == "right":
        return right
    raise ValueError(f"side must be 'left' or 'right', got {side!r}")


class RobotKinematics:
    """Pinocchio FK of the frames the generator needs, from a :class:`MeasuredState`."""

    def __init__(self, cfg: RobotConfig, model: pin.Model | None = None) -> None:
        self.cfg = cfg
        self.model = build_pinocchio(cfg) if model is None else model
        self.data = self.model.createData()
        self._fid = {f: self.model.getFrameId(f) for f in FK_FRAMES}

    def frames(self, m: MeasuredState) -> BodyFrames:
        """World 4x4 poses of ``FK_FRAMES`` at the measured state."""
        q = pin_q(self.cfg, self.model, m.joints, m.base_pos, quat_to_mat(m.base_quat))
        pin.framesForwardKinematics(self.model, self.data, q)
        return BodyFrames(**{f: self.data.oMf[i].homogeneous.copy() for f, i in self._fid.items()})


def foot_pose_of(T: np.ndarray) -> FootPose:
    """A foot frame flattened to position + yaw."""
    return FootPose(float(T[0, 3]), float(T[1, 3]), float(T[2, 3]), float(yaw_of_mat(T[:3, :3])))


@dataclass(frozen=True)
class SwingReference:
    """The swing foot's reference now (world), for metrics and kinematic playback.

    ``start`` is the measured swing foot, frozen at lift-off; ``target`` the step's world target;
    ``position``/``yaw`` the reference at swing progress ``s`` (eq. 11 height, smoothstep
    horizontal, ``planning.swing``); ``command`` the four channels sent (stance-foot frame).
    """

    side: Side
    step_index: int
    phase: float
    s: float
    start: FootPose
    target: FootPose
    stance: FootPose
    clearance: float
    position: np.ndarray
    yaw: float
    command: StanceRelative


@dataclass(frozen=True)
class CommandedStep:
    """One commanded discrete step, as the metrics read it: side, world target, the measured
    stance foot when it was commanded (its yaw-flattened frame is the command frame) and the
    time window of the step."""

    index: int
    side: Side
    target: FootPose
    stance: FootPose
    t_start: float
    t_end: float


@dataclass(frozen=True)
class StepRecord(CommandedStep):
    """A commanded step of ``CommandGenerator.commanded_steps``, with the scenario task it belongs to."""

    task_index: int


@dataclass(frozen=True)
class Event:
    """A simulator event: ``attach`` an object to hands, or ``release`` it."""

    kind: Literal["attach", "release"]
    object: str
    hands: tuple[str, ...]
    #: attach: the object's pose in each holding hand's frame (4x4).
    T_hand_object: dict[str, np.ndarray] = field(default_factory=dict)


@dataclass
class CommandTick:
    t: float
    command: np.ndarray
    phase: np.ndarray
    mode: Mode
    hands_torso: dict[str, np.ndarray]
    hands_world: dict[str, np.ndarray]
    swing: SwingReference | None
    step_index: int | None
    touchdown: bool
    support: Literal["left", "right", "both"]
    #: Foot whose sole the height channel is measured from.
    height_ref: Side
    task_index: int
    task_type: str
    attached: dict[str, list[str]] = field(default_factory=dict)
    #: During a reach/place pose: the CoM xy (world) the IK planned the pose with (blended in);
    #: None otherwise (a balanced stance: the support centroid). Not a policy command: a hint for
    #: kinematic playback and replay, like the IK posture behind the command.
    reference_com_xy: np.ndarray | None = None
    #: With it, the planned whole-body joints of that pose (cfg.joints order).
    reference_joints: np.ndarray | None = None
    reference_pelvis_R: np.ndarray | None = None
    events: list[Event] = field(default_factory=list)
    done: bool = False

    @property
    def posture(self) -> np.ndarray:
        """The posture channels (h, roll, pitch, yaw)."""
        return self.command[POSTURE]

    def hand_arrays(self) -> tuple[np.ndarray, np.ndarray]:
        """World hand targets as (2, 3) positions and (2, 3, 3) rotations, (left, right)."""
        return (np.stack([self.hands_world[s][:3, 3] for s in SIDES]), np.stack([self.hands_world[s][:3, :3] for s in SIDES]))
