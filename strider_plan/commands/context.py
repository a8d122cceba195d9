"""What actions and task expansion read and set on the generator: the contract between the tick and its parts.

:class:`~strider_plan.commands.generator.CommandGenerator` satisfies :class:`GeneratorContext`;
``actions`` and ``expansion`` are typed against this protocol, so they do not import the
generator that imports them.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Protocol

import numpy as np

from ..planning.plan import FootstepPlan, Stance
from ..robots import RobotConfig
from ..scenario import ClipRef, PostureSpec, Scenario
from .clips import Clip
from .params import GeneratorParams, TaskReport
from .state import BodyFrames, Event, Mode, StepRecord, SwingReference

__all__ = ["GeneratorContext"]


class GeneratorContext(Protocol):
    """The generator's state and helpers its actions and task expansion use (see CommandGenerator)."""

    # inputs and outputs
    scen: Scenario
    cfg: RobotConfig
    p: GeneratorParams
    planner: Callable[[Scenario, Stance, tuple[float, float, float], str | None], FootstepPlan]
    reports: list[TaskReport]
    commanded_steps: list[StepRecord]
    plans: list[FootstepPlan]
    attached: dict[str, list[str]]
    t: float
    # the command state an action sets each tick
    _task: int
    _mode: Mode
    _vel: np.ndarray
    _gait_t: float
    _nominal_posture: np.ndarray
    _posture_target: np.ndarray
    _hand_nominal: dict[str, np.ndarray]
    _hand_target: dict[str, np.ndarray]
    _carry: dict[str, np.ndarray] | None
    _com_target: np.ndarray | None
    _ref_joints: np.ndarray | None
    _ref_pelvis_R: np.ndarray | None
    _clip: Clip | None
    _clip_t: float
    _task_clip: Clip | None
    _events: list[Event]
    _swing: SwingReference | None
    _swing_side: str | None
    _phase_val: float
    _support: str
    _touchdown: bool
    _step_index: int | None
    _height_ref: str
    _grasp: Any
    _trunk_z0: float

    def _pelvis_pose(self, fr: BodyFrames) -> np.ndarray: ...
    def _report_failure(self, msg: str) -> None: ...
    def _targets_reached(self) -> bool: ...
    def _measured_q(self) -> np.ndarray: ...
    def _stance(self, fr: BodyFrames) -> Stance: ...
    def _posture_of(self, spec: PostureSpec | None) -> np.ndarray | None: ...
    def _clip_of(self, ref: ClipRef | None) -> Clip | None: ...
    def plan_postures(self, plan: FootstepPlan, want: np.ndarray) -> list[np.ndarray]: ...
    def ik(self) -> Any: ...
    def footstep_planner(self) -> Any: ...
    def checker(self) -> Any: ...
    def heightmap(self) -> Any: ...
