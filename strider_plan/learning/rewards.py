"""Rewards as small terms: each a name and a function of one tick's :class:`RewardContext`.

The reward of a tick is ``Σ weight_k · term_k`` over the weights of ``RewardConfig`` (a term with
no weight is not computed). Tracking terms are kernels ``exp(−e²/σ²)`` in [0, 1]; regularisers
are penalties (negative). Every σ is set here, with its meaning.

=============  ===========================================================================
term           value
=============  ===========================================================================
alive          1 every tick the robot has not fallen
velocity       exp(−|v_xy,cmd − v_xy|²/0.25²) in walk mode (pelvis heading frame), 1 otherwise
posture        exp(−(e_h/0.05)² − (e_rp/0.15)²): commanded pelvis height and torso roll/pitch
foothold       at a commanded swing foot's touchdown: exp(−(e_3D/0.05)²) (3-D error to the target)
hand_pose      exp(−(e_wrist/0.05)²), mean over the hands, where the command has hand targets
imitation      exp(−|a − a_expert|²/(0.25² n)): the executed action against the expert's label;
               with subset labelling (``dagger.label_every`` k) k × that on a labelled tick and 0
               on the others (the same expectation)
action_rate    −|a_t − a_{t−1}|²
torque         −|kp (q_target − q) − kd q̇|² over the policy's joints (N·m)²
foot_slip      −|v_xy| of each foot in contact (m/s), summed
fall           −1 on the tick the robot falls
=============  ===========================================================================
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from strider_plan.frames import heading_frame, rpy_from_mat
from strider_plan.sim.command import CommandFrame
from strider_plan.sim.state import SimState

__all__ = ["RewardContext", "RewardTerm", "TERMS", "RewardFunction"]


@dataclass
class RewardContext:
    """Everything the terms read at one tick (after the step)."""

    state: SimState
    command: CommandFrame
    action: np.ndarray  # executed action of the trained role (action units)
    prev_action: np.ndarray
    label: np.ndarray | None  # the expert's action (None: this tick is not labelled)
    q_target: np.ndarray  # the role's joint targets
    joint_idx: np.ndarray  # the role's joints in cfg.joints
    kp: np.ndarray  # (nj,)
    kd: np.ndarray
    foot_vel: np.ndarray  # (2, 3) world velocity of each sole
    touchdown_error: float | None  # 3-D error of a commanded swing foot that touched down this tick
    label_weight: float = 1.0  # a labelled tick stands for this many ticks (subset labelling)


@dataclass(frozen=True)
class RewardTerm:
    name: str
    fn: Callable[[RewardContext], float]


def _velocity(c: RewardContext) -> float:
    if c.command.mode != "walk":
        return 1.0
    H = heading_frame(c.state.base_R)
    v = (H.T @ c.state.base_lin_vel)[:2]
    return float(np.exp(-np.sum((c.command.command[:2] - v) ** 2) / 0.25**2))


def _posture(c: RewardContext) -> float:
    s, cmd = c.state, c.command.command
    support = s.foot_pos[s.contact, 2] if np.any(s.contact) else s.foot_pos[:, 2].min(keepdims=True)
    e_h = (s.base_pos[2] - float(np.mean(support))) - cmd[3]
    H = heading_frame(s.base_R)
    rpy = rpy_from_mat(H.T @ s.torso_R)
    e_rp = np.hypot(rpy[0] - cmd[4], rpy[1] - cmd[5])
    return float(np.exp(-((e_h / 0.05) ** 2) - (e_rp / 0.15) ** 2))


def _foothold(c: RewardContext) -> float:
    return 0.0 if c.touchdown_error is None else float(np.exp(-((c.touchdown_error / 0.05) ** 2)))


def _hand_pose(c: RewardContext) -> float:
    if c.command.hand_pos is None:
        return 1.0
    e = np.linalg.norm(c.state.hand_pos - c.command.hand_pos, axis=1)
    return float(np.mean(np.exp(-((e / 0.05) ** 2))))


def _imitation(c: RewardContext) -> float:
    if c.label is None:
        return 0.0
    return c.label_weight * float(np.exp(-np.sum((c.action - c.label) ** 2) / (0.25**2 * c.action.size)))


def _torque(c: RewardContext) -> float:
    i = c.joint_idx
    tau = c.kp[i] * (c.q_target - c.state.q[i]) - c.kd[i] * c.state.qd[i]
    return -float(tau @ tau)


def _foot_slip(c: RewardContext) -> float:
    return -float(np.sum(np.linalg.norm(c.foot_vel[:, :2], axis=1) * c.state.contact))


TERMS: dict[str, RewardTerm] = {
    t.name: t
    for t in (
        RewardTerm("alive", lambda c: 0.0 if c.state.fallen else 1.0),
        RewardTerm("velocity", _velocity),
        RewardTerm("posture", _posture),
        RewardTerm("foothold", _foothold),
        RewardTerm("hand_pose", _hand_pose),
        RewardTerm("imitation", _imitation),
        RewardTerm("action_rate", lambda c: -float(np.sum((c.action - c.prev_action) ** 2))),
        RewardTerm("torque", _torque),
        RewardTerm("foot_slip", _foot_slip),
        RewardTerm("fall", lambda c: -1.0 if c.state.fallen else 0.0),
    )
}


class RewardFunction:
    """The weighted sum of the configured terms; unknown names are refused."""

    def __init__(self, weights: dict[str, float]) -> None:
        bad = sorted(set(weights) - set(TERMS))
        if bad:
            raise ValueError(f"rewards.weights: unknown terms {bad}; known: {sorted(TERMS)}")
        self.terms = [(TERMS[k], float(w)) for k, w in weights.items() if w != 0.0]

    def __call__(self, c: RewardContext) -> tuple[float, dict[str, float]]:
        parts = {t.name: t.fn(c) for t, _ in self.terms}
        return float(sum(w * parts[t.name] for t, w in self.terms)), parts
