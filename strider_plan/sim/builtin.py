"""The two trivial policies, by name: ``hold`` and ``replay``.

``hold``: holds the posture the robot was reset to (``SimState.q_nominal``: q0 on flat ground,
q0 with the ankles matched to the ground on an incline) with standing PD (its own gains, ``HOLD_PD``), plus the model's
gravity-compensation torque divided by kp: ``q_target = q_n + τ_g(q_n) / kp``, where τ_g are the
static double-support torques (``robots.static_stance_torques``, Pinocchio). Pure PD on q0 would
sag by τ_g/kp; with the offset the joints settle on q_n at moderate gains.

``replay``: kinematic replay of the command stream's IK posture (``CommandFrame.posture``). As a
lower (or whole-body) policy its card has ``mode: kinematic``: the runner writes the posture into
``qpos`` (``MujocoEnv.step_kinematic``), so the body follows the IK exactly and the metrics show
what the plan → IK → command pipeline asks for, free of any controller error; objects and
contacts are still simulated. As an upper policy it is dynamic: it drives the arm joints to the
IK posture through PD. Chosen over PD tracking of the whole body because a dynamic sim cannot
follow a kinematic walk without a balance controller (that is the experts' job).
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from strider_plan.robots import RobotConfig
from strider_plan.robots.config import Gains
from strider_plan.sim.card import BoundCard, CardError, ModelCard, ObsSection, bind_card
from strider_plan.sim.observations import PAPER_ACTOR_TERMS, PAPER_HISTORY, PAPER_UPPER_TERMS
from strider_plan.sim.policy import Privileged

__all__ = ["HoldPolicy", "ReplayPolicy", "builtin_card", "BUILTIN"]

Role = Literal["lower", "upper", "whole"]


#: ``hold``'s own PD gains (robot-config key rules): stiff standing gains, since a pure PD hold
#: buckles at the robot config's softer leg and waist gains (torso tilt past 57° within 10 s).
HOLD_PD: dict[str, Gains] = {"legs": Gains(kp=300.0, kd=6.0), "*_ankle_*": Gains(kp=150.0, kd=3.0), "waist": Gains(kp=300.0, kd=6.0)}


def builtin_card(name: str, role: Role, mode: Literal["dynamic", "kinematic"] = "dynamic", pd: dict[str, Gains] | None = None) -> ModelCard:
    terms = PAPER_UPPER_TERMS if role == "upper" else PAPER_ACTOR_TERMS
    return ModelCard(
        name=name,
        role=role,
        format="builtin",
        joints="all" if role == "whole" else role,
        observation=ObsSection.from_specs(terms, PAPER_HISTORY),
        mode=mode,
        pd=pd or {},
    )


class HoldPolicy:
    def __init__(self, cfg: RobotConfig, role: Role) -> None:
        self.cfg = cfg
        self.bound: BoundCard = bind_card(builtin_card("hold", role, pd=HOLD_PD), cfg)
        self._pin = None
        self._action: np.ndarray | None = None

    @property
    def card(self) -> ModelCard:
        return self.bound.card

    def reset(self) -> None:
        self._action = None

    def gravity_offset(self, q: np.ndarray, base_pos: np.ndarray, base_R: np.ndarray) -> np.ndarray:
        """τ_g / kp per joint (cfg.joints order) for double support at (q, base pose)."""
        from strider_plan.robots import build_pinocchio, pin_q, static_stance_torques

        if self._pin is None:
            self._pin = build_pinocchio(self.cfg)
        tau = static_stance_torques(self.cfg, self._pin, pin_q(self.cfg, self._pin, q, base_pos, base_R))
        return tau / self.bound.kp

    def act(self, obs: np.ndarray, privileged: Privileged) -> np.ndarray:
        if self._action is None:  # latched at the first step after reset
            s = privileged.state
            target = s.q_nominal + self.gravity_offset(s.q_nominal, s.base_pos, s.base_R)
            self._action = self.bound.action_for(target[self.bound.idx])
        return self._action.copy()


class ReplayPolicy:
    def __init__(self, cfg: RobotConfig, role: Role) -> None:
        self.bound: BoundCard = bind_card(builtin_card("replay", role, "dynamic" if role == "upper" else "kinematic"), cfg)

    @property
    def card(self) -> ModelCard:
        return self.bound.card

    def reset(self) -> None:
        pass

    def act(self, obs: np.ndarray, privileged: Privileged) -> np.ndarray:
        p = privileged.command.posture
        if p is None:
            raise CardError("replay: the command stream carries no IK posture (CommandFrame.posture) to replay")
        return self.bound.action_for(np.asarray(p.q)[self.bound.idx])


BUILTIN = {"hold": HoldPolicy, "replay": ReplayPolicy}
