"""The command generator's parameters, its error and its per-task report."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..planning.plan import FootstepPlan, Stance

__all__ = ["GeneratorError", "GeneratorParams", "TaskReport"]


class GeneratorError(ValueError):
    """A task the generator cannot execute; names the task."""


@dataclass(frozen=True)
class GeneratorParams:
    #: Policy rate (Hz).
    rate: float = 50.0
    #: Duration (s) of an explicit or stance-adjustment step (prepare + swing + land).
    step_duration: float = 1.0
    #: Walking gait cycle (s): two steps.
    gait_period: float = 0.8
    #: Walk law: v = clip(gain · error) with |v| ≤ task speed, |vyaw| ≤ max_yaw_rate.
    walk_gain: float = 1.5
    walk_yaw_gain: float = 1.5
    max_yaw_rate: float = 0.6
    #: Velocity command slew limits (m/s², rad/s²).
    walk_accel: float = 0.8
    walk_yaw_accel: float = 1.5
    #: Walk target reached within these (m, rad).
    walk_pos_tol: float = 0.03
    walk_yaw_tol: float = 0.05
    #: Gait cycles walked in place at zero velocity after the target is reached.
    settle_cycles: int = 1
    #: A walk longer than timeout_factor × (distance / speed) + timeout_extra (s) is reported failed.
    walk_timeout_factor: float = 3.0
    walk_timeout_extra: float = 5.0
    #: Standing pause (s) after a walk or a step sequence, before the next task.
    settle_time: float = 0.4
    #: Posture blend rates: height (m/s) and angles (rad/s).
    posture_rate: tuple[float, float] = (0.25, 0.8)
    #: Hand blend: linear (m/s) and angular (rad/s) speeds.
    hand_speed: float = 0.35
    hand_turn_rate: float = 1.5
    #: Hold (s) once posture and hands have reached a reach/place pose.
    grasp_hold: float = 0.5
    #: Hold (s) once a carry has lifted the object to the carry pose, before the next task: the lower
    #: policy's load estimate settles on the new weight before a step shifts it onto one foot.
    carry_hold: float = 1.0
    #: A carry first lifts the grasped object straight up by this much (m, world z), then brings it
    #: to the carry pose: it leaves the surface it stood on before it moves across it.
    carry_lift: float = 0.10
    #: The bimanual carry pose is raised (torso z, standing posture) until the object's bottom is
    #: this far (m) above the highest terrain under its footprint at pick-up: a box taken from a
    #: table is not carried along the table's edge. In MuJoCo (stairs_box) 5 cm was used up by the
    #: arms' tracking sag under the load (~2 cm), the weld's sag (~1.7 cm) and the box's tilt (~1 cm).
    carry_clearance: float = 0.10
    #: Bimanual carry: the object's centre in the torso frame (m); the grasp frame (x along the approach) along the torso's axes.
    carry_offset: tuple[float, float, float] = (0.32, 0.0, -0.12)
    #: One-hand carry: the hand at its q0 torso-frame position plus this offset (m; y toward the
    #: midline), keeping the grasp's torso-frame orientation.
    carry_hand_offset: tuple[float, float, float] = (0.10, 0.03, 0.06)
    #: Blend targets count as reached within these (m, rad).
    reach_tol: tuple[float, float] = (1e-3, 1e-3)
    #: Upper bound of a Pose action (s) before it is reported not converged.
    pose_timeout: float = 8.0
    #: A place (put down / drop at ``at``) counts as reached within these hand errors (m, rad).
    place_tol: tuple[float, float] = (0.03, np.deg2rad(10.0))
    #: Clamp each step's posture command to what the IK reaches at the stance after the step.
    clamp_step_postures: bool = True

    @property
    def dt(self) -> float:
        return 1.0 / self.rate


@dataclass
class TaskReport:
    """What happened to one scenario task (filled while executing)."""

    index: int
    type: str
    ok: bool = True
    message: str = ""
    t_start: float = math.nan
    t_end: float = math.nan
    #: reach: the chosen stance and the IK result behind the pose; place: the IK result.
    stance: Stance | None = None
    ik: object | None = None
    reach: object | None = None
    plan: FootstepPlan | None = None
