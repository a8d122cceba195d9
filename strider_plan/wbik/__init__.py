"""Whole-body IK (placo): posture and hand targets, grasp frames, reach-aware stance selection.

Modules: ``solver`` (:class:`WholeBodyIK`, targets, residuals, verdict), ``grasp`` (grasp frames
of scenario objects), ``reach`` (reach-aware stance selection), ``cli`` (``strider-plan ik``),
``recording`` (meshcat / PNG playback of a scenario).
"""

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
    "Grasp", "GraspParams", "grasp_frames", "object_pose",
    "ReachParams", "ReachResult", "StanceCandidate", "foot_T", "select_stance",
    "HandTarget", "IKParams", "IKResult", "IKTargets", "IKWeights", "Posture", "PostureLimits",
    "Residual", "WholeBodyIK", "measure_posture", "pose", "support_polygon",
]
