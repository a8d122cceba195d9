"""Robot models: the YAML config and its Pinocchio, placo and MuJoCo builds (one URDF).

Submodules: ``config`` (YAML schema, loading), ``urdf`` (URDF tree, derived copies),
``pin_model``, ``placo_robot``, ``mujoco_model``. Their public functions are re-exported here;
the builders are imported on first use, so ``load_robot_config`` stays cheap to import.
"""

from __future__ import annotations

import importlib
from typing import Any

from strider_plan.robots.config import (
    SIDES,
    RobotConfig,
    RobotConfigError,
    load_robot_config,
    packaged_robot_names,
)

_LAZY = {
    "pin_model": [
        "build_pinocchio",
        "pin_joint_q_idx",
        "pin_joint_v_idx",
        "pin_joint_vector",
        "pin_q",
        "pin_q0",
        "pin_q_from_joint_dict",
        "standing_pelvis_height",
        "static_stance_torques",
    ],
    "placo_robot": ["build_placo", "placo_urdf_path"],
    "mujoco_model": [
        "build_mjspec",
        "build_mjmodel",
        "mj_joint_qpos_adr",
        "mj_dof_adr",
        "mj_actuator_ids",
        "mj_base_qpos_adr",
        "mj_base_dof_adr",
        "mj_qpos",
        "mj_qpos_from_q0",
        "mj_joint_vector",
    ],
}
_WHERE = {name: mod for mod, names in _LAZY.items() for name in names}

__all__ = ["SIDES", "RobotConfig", "RobotConfigError", "load_robot_config", "packaged_robot_names", *_WHERE]


def __getattr__(name: str) -> Any:
    if name in _WHERE:
        value = getattr(importlib.import_module(f"strider_plan.robots.{_WHERE[name]}"), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'strider_plan.robots' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
