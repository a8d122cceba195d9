"""Grasp frames of scenario objects: hand (wrist-flange) poses that hold an object.

Hand frame convention (measured on G1's ``*_rubber_hand`` flange frames at q0): x runs along the
forearm out through the fingers; the palm normal is ``-y`` for the left hand and ``+y`` for the
right hand (the palms face each other when the arms hang). The palm centre sits
``GraspParams.palm_offset`` along x from the flange.

Grasps (``grasp`` of a ``reach`` task):

* ``both`` — bimanual side grasp of a box: fingers along the approach heading, palms on the two
  faces of the box that are most lateral to the heading, at the faces' centres (raised by
  ``side_height`` of the half height);
* ``left`` / ``right`` — one-hand pinch of a small object: fingers pointing down, palm facing the
  body midline, palm centre beside the object on the hand's outer side, raised by
  ``pinch_height`` of the half height.

A foot on a pedal is not a grasp: it is an explicit foothold (a ``footsteps`` task's step).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..frames import rot_z, wrap_angle
from ..scenario import ObjectSpec
from .solver import pose

__all__ = ["GraspParams", "Grasp", "grasp_frames", "object_pose"]


@dataclass(frozen=True)
class GraspParams:
    #: Palm centre along the hand frame's x from the flange (m), approximate for G1's rubber hand.
    palm_offset: float = 0.07
    #: Gap between the palm and the object's face (m): a contact, not a penetration.
    standoff: float = 0.01
    #: Side grasp height above the face centre, as a fraction of the half height (0 = centre).
    side_height: float = 0.7
    #: One-hand pinch height above the object's centre, as a fraction of the half height: a
    #: standing bottle is held near its top, which keeps a floor pick out of a deep squat.
    pinch_height: float = 0.7


@dataclass(frozen=True)
class Grasp:
    """World hand targets of one grasp and each hand's object pose in its frame (for carrying).

    ``approach`` is the grasp frame (world 4x4) at the object's centre: x along the approach
    heading the hands were laid out for, z up. A carry pose places *this* frame in the torso, so
    the hands keep their layout (left hand left, fingers forward) whatever the object's own yaw.
    """

    object: str
    hands: dict[str, np.ndarray]
    T_hand_object: dict[str, np.ndarray]
    style: str
    approach: np.ndarray

    def hands_in_approach(self) -> dict[str, np.ndarray]:
        """Each hand's pose in the grasp frame ``approach``."""
        inv = np.linalg.inv(self.approach)
        return {s: inv @ T for s, T in self.hands.items()}


def object_pose(obj: ObjectSpec) -> np.ndarray:
    """World 4x4 pose of an object's centre from its ``pose`` [x, y, z, yaw]."""
    x, y, z, yaw = obj.pose
    return pose(rot_z(yaw), np.array([x, y, z]))


def _hand_rot(x_axis: np.ndarray, y_axis: np.ndarray) -> np.ndarray:
    x = x_axis / np.linalg.norm(x_axis)
    y = y_axis - x * (x @ y_axis)
    y /= np.linalg.norm(y)
    return np.stack([x, y, np.cross(x, y)], axis=1)


def grasp_frames(obj: ObjectSpec, grasp: str, heading: float, params: GraspParams = GraspParams(), T_obj: np.ndarray | None = None) -> Grasp:
    """Hand targets for ``grasp`` ("both", "left", "right") of ``obj`` approached along ``heading``.

    ``T_obj`` overrides the object's scenario pose (a carried object, a place target).
    """
    T_o = object_pose(obj) if T_obj is None else T_obj
    size = np.asarray(obj.size, dtype=float)
    c = T_o[:3, 3]
    obj_yaw = float(np.arctan2(T_o[1, 0], T_o[0, 0]))
    hands: dict[str, np.ndarray] = {}
    if grasp == "both":
        # The box axis closest to the heading becomes the grasp x; the faces across it are held.
        k = int(np.round(wrap_angle(heading - obj_yaw) / (np.pi / 2)))
        gyaw = obj_yaw + k * np.pi / 2
        half_lat = 0.5 * (size[1] if k % 2 == 0 else size[0])
        Rg = rot_z(gyaw)
        fwd, lat, up = Rg[:, 0], Rg[:, 1], np.array([0.0, 0.0, 1.0])
        R = _hand_rot(fwd, lat)  # fingers forward, y lateral (left palm -y, right palm +y face the box)
        z = c + up * params.side_height * 0.5 * size[2]
        for side, sgn in (("left", 1.0), ("right", -1.0)):
            palm = z + sgn * lat * (half_lat + params.standoff)
            hands[side] = pose(R, palm - R[:, 0] * params.palm_offset)
        style = "bimanual_side"
        approach = pose(Rg, c)
    elif grasp in ("left", "right"):
        H = rot_z(heading)
        lat = H[:, 1]
        R = _hand_rot(np.array([0.0, 0.0, -1.0]), lat)  # fingers down, palm toward the midline
        sgn = 1.0 if grasp == "left" else -1.0
        half = 0.5 * float(np.max(size[:2]))
        palm = c + sgn * lat * (half + params.standoff) + np.array([0.0, 0.0, params.pinch_height * 0.5 * size[2]])
        hands[grasp] = pose(R, palm - R[:, 0] * params.palm_offset)
        style = "pinch"
        approach = pose(H, c)
    else:
        raise ValueError(f"grasp must be 'both', 'left' or 'right', got {grasp!r}")
    T_ho = {s: np.linalg.inv(T) @ T_o for s, T in hands.items()}
    return Grasp(obj.name, hands, T_ho, style, approach)
