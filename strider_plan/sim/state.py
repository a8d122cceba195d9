"""The simulator's full (privileged) state at one instant, read from ``MjData`` in one place.

Everything a policy, an observation term, the metrics or a trainer may want is a field here, in
world coordinates unless the name says otherwise, joint vectors in ``cfg.joints`` order, per-side
arrays ordered (left, right) like ``strider_plan.robots.SIDES``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["SimState", "EXT_FORCE_BODIES"]

#: Bodies external-force pulses act on and the privileged observation reports, in this order.
EXT_FORCE_BODIES: tuple[str, ...] = ("left_hand", "right_hand", "torso", "pelvis")


@dataclass
class SimState:
    t: float
    base_pos: np.ndarray  # (3,) pelvis origin
    base_R: np.ndarray  # (3, 3) pelvis body-to-world
    base_lin_vel: np.ndarray  # (3,) pelvis origin velocity, world frame
    base_ang_vel: np.ndarray  # (3,) pelvis angular velocity, pelvis frame
    imu_R: np.ndarray  # (3, 3) IMU site orientation
    imu_gyro: np.ndarray  # (3,) gyro sensor, IMU frame
    q: np.ndarray  # (nj,)
    qd: np.ndarray  # (nj,)
    q_nominal: np.ndarray  # (nj,) posture the robot was reset to (before noise)
    ctrl: np.ndarray  # (nj,) PD targets applied now (the runner hands the lower policy the upper's new ones)
    foot_pos: np.ndarray  # (2, 3) foot (sole) frames
    foot_R: np.ndarray  # (2, 3, 3)
    foot_force: np.ndarray  # (2, 3) total contact force on each foot, world frame
    contact: np.ndarray  # (2,) bool: vertical force above ContactConfig.touch_force
    hand_pos: np.ndarray  # (2, 3) hand (wrist flange) frames
    hand_R: np.ndarray  # (2, 3, 3)
    torso_pos: np.ndarray  # (3,)
    torso_R: np.ndarray  # (3, 3)
    com: np.ndarray  # (3,) robot centre of mass
    ext_point: np.ndarray  # (len(EXT_FORCE_BODIES), 3) application points of external pulses (world)
    ext_force: np.ndarray  # (len(EXT_FORCE_BODIES), 3) their forces (world); zero when none acts
    terrain_under_base: float  # terrain height below the pelvis
    fallen: bool
    fall_reason: str

    @property
    def foot_yaw(self) -> np.ndarray:
        """(2,) heading of each foot frame."""
        return np.arctan2(self.foot_R[:, 1, 0], self.foot_R[:, 0, 0])

    @property
    def base_yaw(self) -> float:
        return float(np.arctan2(self.base_R[1, 0], self.base_R[0, 0]))
