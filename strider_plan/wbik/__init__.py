"""Whole-body IK (placo): posture and hand targets, grasp frames, reach-aware stance selection.

Modules: ``solver`` (:class:`WholeBodyIK`, targets, residuals, verdict), ``grasp`` (grasp frames
of scenario objects), ``reach`` (reach-aware stance selection, judged by the footstep planner's
step checker), ``clearance`` (thigh/shin clearance of a pose against the height map), ``cli`` (``strider-plan bench ik``),
``recording`` (meshcat / PNG playback of a scenario).
"""

from .clearance import LegClearance, LegClearanceParams, leg_clearance
from .grasp import Grasp, GraspParams, grasp_frames, object_pose
from .reach import ReachParams, ReachResult, StanceCandidate, foot_T, select_stance
from .solver import (
    HandTarget,
    IKParams,
    IKResult,
    IKTargets,
    IKWeights,
    Posture,
    PostureLimits,
    Residual,
    WholeBodyIK,
    measure_posture,
    pose,
    support_polygon,
)

__all__ = [
    "LegClearance",
    "LegClearanceParams",
    "leg_clearance",
    "Grasp",
    "GraspParams",
    "grasp_frames",
    "object_pose",
    "ReachParams",
    "ReachResult",
    "StanceCandidate",
    "foot_T",
    "select_stance",
    "HandTarget",
    "IKParams",
    "IKResult",
    "IKTargets",
    "IKWeights",
    "Posture",
    "PostureLimits",
    "Residual",
    "WholeBodyIK",
    "measure_posture",
    "pose",
    "support_polygon",
]
