"""Robot models: the YAML config and its Pinocchio, placo and MuJoCo builds (one URDF)."""

from strider_plan.robots.config import (
    SIDES,
    RobotConfig,
    RobotConfigError,
    load_robot_config,
    packaged_robot_names,
)
from strider_plan.robots.pin_model import (
    build_pinocchio,
    pin_joint_q_idx,
    pin_joint_v_idx,
    pin_joint_vector,
    pin_q,
    pin_q0,
    pin_q_from_joint_dict,
    standing_pelvis_height,
)

__all__ = [
    "SIDES",
    "RobotConfig",
    "RobotConfigError",
    "load_robot_config",
    "packaged_robot_names",
    "build_pinocchio",
    "pin_joint_q_idx",
    "pin_joint_v_idx",
    "pin_joint_vector",
    "pin_q",
    "pin_q0",
    "pin_q_from_joint_dict",
    "standing_pelvis_height",
]
