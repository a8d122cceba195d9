"""The ghost robot's posture: whole-body IK (`strider_plan.wbik`, placo) standing on a stance."""

from __future__ import annotations

import numpy as np

from ..planning.plan import Stance
from ..robots import RobotConfig
from ..wbik import IKParams, IKResult, IKTargets, WholeBodyIK, foot_T

#: Soft feet (weight `IKWeights.foot`): the warm start, q0 over the stance's midpoint, is up to half
#: a step from either foot, which hard foot equalities under the per-iteration velocity trust
#: region cannot reach (the first QP is infeasible). The verdict still checks the foot residuals.
GHOST_IK = IKParams(hard_feet=False)


class StancePosture:
    """IK with both feet on a stance, no posture command: the height and torso that q0's
    regularisation settles to, the CoM kept inside the support polygon. Each solve starts from
    q0 standing over the stance, so an answer does not depend on the click before it."""

    def __init__(self, cfg: RobotConfig, params: IKParams = GHOST_IK) -> None:
        self.cfg = cfg
        self.ik = WholeBodyIK(cfg, params)

    def solve(self, stance: Stance) -> IKResult:
        lf, rf = stance.left, stance.right
        heading = float(rf.yaw + 0.5 * np.angle(np.exp(1j * (lf.yaw - rf.yaw))))
        self.ik.reset_standing(np.array([0.5 * (lf.x + rf.x), 0.5 * (lf.y + rf.y)]), heading, z=min(lf.z, rf.z))
        return self.ik.solve(IKTargets(left_foot=foot_T(lf), right_foot=foot_T(rf), support="both", heading=heading))
