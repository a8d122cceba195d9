"""The model cards of the two learned modules, and the in-training policy that runs a network.

Both cards follow the paper's layouts (``sim.observations``): the student reads the actor frame
``[ω_b, g_b, c(15), q − q0, q̇, a_{t−1}, sin 2πφ, cos 2πφ]`` × 6 and drives the 15 lower joints;
the upper policy reads ``[hand targets (torso frame), arm q − q0, arm q̇, a_{t−1}]`` × 6 and drives
the 14 arm joints. The critic layouts (``privileged``) add the paper's privileged terms. The same
card is written beside the exported weights, so the trainer's rollouts and ``strider-plan run``
build identical observations.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
import torch

from strider_plan.robots import RobotConfig
from strider_plan.sim.card import BoundCard, ModelCard, ObsSection, SimRates, bind_card
from strider_plan.sim.config import SimConfig
from strider_plan.sim.observations import PAPER_ACTOR_TERMS, PAPER_CRITIC_TERMS, PAPER_HISTORY, PAPER_UPPER_TERMS, TermSpec, select_joints
from strider_plan.sim.policy import Privileged

from .config import TrainConfig
from .ld_ppo import variant_weights
from .networks import MLPActor, ResidualMap, StudentActor

__all__ = ["Role", "training_card", "role_card", "build_actor", "residual_map", "NetworkPolicy", "UPPER_CRITIC_TERMS"]

Role = Literal["student", "upper"]

#: The upper critic adds the measured hand poses, base motion and the external forces.
UPPER_CRITIC_TERMS: tuple[TermSpec, ...] = PAPER_UPPER_TERMS + (
    TermSpec("hand_pose"),
    TermSpec("base_ang_vel"),
    TermSpec("projected_gravity"),
    TermSpec("base_lin_vel"),
    TermSpec("ext_force"),
)


def training_card(role: Role, name: str, sim: SimConfig = SimConfig(), notes: str = "") -> ModelCard:
    """The card of a learned module (TorchScript weights in ``policy.pt``)."""
    actor, critic = (PAPER_ACTOR_TERMS, PAPER_CRITIC_TERMS) if role == "student" else (PAPER_UPPER_TERMS, UPPER_CRITIC_TERMS)
    return ModelCard(
        name=name,
        role="lower" if role == "student" else "upper",
        format="torchscript",
        file="policy.pt",
        joints="lower" if role == "student" else "upper",
        sim=SimRates(timestep=sim.timestep, decimation=sim.decimation),
        observation=ObsSection.from_specs(actor, PAPER_HISTORY),
        privileged=ObsSection.from_specs(critic, 1),
        notes=notes,
    )


def residual_map(bound: BoundCard) -> ResidualMap:
    """Where the action joints' q − q0 sit in the newest frame of ``bound``'s observation."""
    start = bound.obs.frame_size * (bound.card.observation.history - 1)
    spec = next((b for b in bound.obs.terms if b.name == "joint_pos"), None)
    if spec is None:
        raise ValueError(f"card {bound.card.name!r}: residual actions need a joint_pos term")
    offset = dict((n, k) for n, k, _ in bound.obs.layout())["joint_pos"]
    names = select_joints(spec.joints, bound.cfg, bound.joints)
    term_scale = np.broadcast_to(np.asarray(spec.scale, float), (len(names),))
    pick = [names.index(j) for j in bound.joints]
    return ResidualMap([start + offset + k for k in pick], list(term_scale[pick] * bound.scale))


class NetworkPolicy:
    """A torch actor behind the sim layer's ``Policy`` protocol (rollouts, tests, evaluation).

    ``act`` returns the action mean; the rollout adds exploration noise itself.
    """

    def __init__(self, card: ModelCard, cfg: RobotConfig, actor: torch.nn.Module) -> None:
        self.bound = bind_card(card, cfg)
        self.actor = actor.eval()

    @property
    def card(self) -> ModelCard:
        return self.bound.card

    def reset(self) -> None:
        pass

    def act(self, obs: np.ndarray, privileged: Privileged) -> np.ndarray:
        with torch.no_grad():
            a = self.actor(torch.as_tensor(obs, dtype=torch.float32).reshape(1, -1))
        a = a[0] if isinstance(a, tuple) else a
        return a.numpy().reshape(-1).astype(float)


def role_card(tc: TrainConfig) -> ModelCard:
    """The card a run of ``tc`` trains and exports."""
    return training_card(tc.role, "student_g1" if tc.role == "student" else "upper_g1", notes=f"LD-PPO variant {tc.variant}")


def build_actor(tc: TrainConfig, card: ModelCard, cfg: RobotConfig) -> StudentActor | MLPActor:
    """The actor of ``tc``'s variant for ``card`` (encoder–decoder, or the MLP of no_encdec)."""
    b = bind_card(card, cfg)
    res = residual_map(b) if tc.network.residual else None
    cls = StudentActor if variant_weights(tc.variant, tc.ld).encdec else MLPActor
    return cls(b.obs.size, b.n_action, tc.network, res)
