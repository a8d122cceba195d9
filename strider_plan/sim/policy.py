"""The one protocol for everything that drives joints, and the controller that runs it.

A policy has a bound model card (``.bound``, see ``sim.card``), ``reset()`` and
``act(obs, privileged) -> action``: ``obs`` is the flat observation its card's layout gives,
``privileged`` the simulator's full state and the command (a teacher, a critic or a trivial policy
may read it; a deployable student must not). The action is in the card's joint order and becomes
``q_target = q0 + action_scale · a``.

:class:`Controller` does the bookkeeping around a policy: builds the observation from the card,
keeps a_{t−1} and the time since reset, and turns the action into joint targets.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from strider_plan.sim.card import BoundCard, ModelCard
from strider_plan.sim.command import CommandFrame
from strider_plan.sim.observations import ObsContext
from strider_plan.sim.state import SimState
from strider_plan.terrain.heightmap import HeightMap

__all__ = ["Privileged", "Policy", "Controller"]


@dataclass
class Privileged:
    """What a policy may read beyond its observation: the full state and the command frame
    (and the critic's observation when the card has a privileged layout)."""

    state: SimState
    command: CommandFrame
    critic_obs: np.ndarray | None = None


@runtime_checkable
class Policy(Protocol):
    bound: BoundCard

    @property
    def card(self) -> ModelCard: ...

    def reset(self) -> None: ...

    def act(self, obs: np.ndarray, privileged: Privileged) -> np.ndarray: ...


class Controller:
    """Runs one policy against the simulator state at the policy rate."""

    def __init__(self, policy: Policy, hm: HeightMap, scan_n: int = 11, scan_spacing: float = 0.1) -> None:
        self.policy = policy
        self.bound = policy.bound
        self.hm = hm
        self.scan_n, self.scan_spacing = scan_n, scan_spacing
        self.reset()

    def reset(self, t0: float = 0.0) -> None:
        self.policy.reset()
        self.bound.obs.reset()
        if self.bound.privileged is not None:
            self.bound.privileged.reset()
        self.last_action = np.zeros(self.bound.n_action)
        self.t0 = t0

    def context(self, state: SimState, command: CommandFrame) -> ObsContext:
        return ObsContext(state, command, self.last_action, state.t - self.t0, self.hm, self.scan_n, self.scan_spacing)

    def act(self, state: SimState, command: CommandFrame) -> tuple[np.ndarray, np.ndarray]:
        """(joint indices in cfg.joints, their targets) for this policy step."""
        ctx = self.context(state, command)
        obs = self.bound.obs.observe(ctx)
        crit = self.bound.privileged.observe(ctx) if self.bound.privileged is not None else None
        a = np.asarray(self.policy.act(obs, Privileged(state, command, crit)), float).reshape(-1)
        q_target = self.bound.targets(a)
        self.last_action = a
        return self.bound.idx, q_target
