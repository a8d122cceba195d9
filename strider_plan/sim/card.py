"""Model cards: the ``policy.yaml`` beside every checkpoint, and its binding to a robot.

A card says everything needed to run a policy without code::

    name: velocity_flat            # free text
    role: lower                    # lower | upper | whole (which joints it is meant to drive)
    format: torchscript            # torchscript | onnx | builtin
    file: policy.pt                # weights, relative to the card
    robot: g1
    joints: lower                  # lower | upper | all | [joint names]: the action order;
                                   # joints of the role it does not list are held at q0
    q0: {left_knee_joint: 0.6}     # its default posture (overrides the robot's q0 per joint)
    action_scale: 0.25             # scalar or {joint: scale}; q_target = q0 + scale * a
    action_clip: 100.0             # optional |a| clip before scaling
    pd:                            # its own PD gains, robot-config key rules (group | joint | glob)
      legs: {kp: 100, kd: 2}
    sim: {timestep: 0.005, decimation: 4}   # its simulator step and decimation (policy rate)
    observation:
      history: 6                   # frames stacked, oldest first
      size: 588                    # optional total, checked
      terms:                       # strider_plan.sim.observations term list, in the policy's order
        - {name: base_ang_vel, scale: 0.25}
        - {name: command, channels: [vx, vy, vyaw], scale: [2.0, 2.0, 0.25]}
        - {name: clock, period: 0.8}
    privileged: {history: 1, terms: [...]}  # optional critic layout (training only)
    recurrent: false               # TorchScript module with hidden state inside
    reset_method: reset            # method called on reset() (else initial buffers restored)
    mode: dynamic                  # dynamic (PD) | kinematic (writes qpos; replay only)
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
import yaml
from pydantic import BaseModel, ConfigDict, Field

from strider_plan.robots import RobotConfig
from strider_plan.robots.config import Gains
from strider_plan.sim.observations import ObservationBuilder, ObsLayoutError, TermSpec
from strider_plan.validation import load_yaml_model

__all__ = ["CardError", "ObsSection", "SimRates", "ModelCard", "BoundCard", "load_card", "bind_card", "CARD_FILE"]

CARD_FILE = "policy.yaml"


class CardError(ValueError):
    """A card that is malformed or does not fit the robot or its weights; names file and term."""


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid")


class ObsSection(_Strict):
    history: int = Field(1, ge=1)
    size: int | None = Field(None, ge=1, description="total observation size (frame size x history), checked")
    terms: list[dict[str, Any] | str] = Field(min_length=1)

    def specs(self) -> list[TermSpec]:
        return [TermSpec.from_dict(t) for t in self.terms]

    @staticmethod
    def from_specs(specs: list[TermSpec] | tuple[TermSpec, ...], history: int) -> ObsSection:
        return ObsSection(history=history, terms=[s.to_dict() for s in specs])


class SimRates(_Strict):
    timestep: float = Field(gt=0.0, description="simulator step (s)")
    decimation: int = Field(ge=1, description="simulator steps per policy step")


class ModelCard(_Strict):
    name: str
    role: Literal["lower", "upper", "whole"]
    format: Literal["torchscript", "onnx", "builtin"]
    file: str | None = None
    robot: str = "g1"
    joints: Literal["lower", "upper", "all"] | list[str]
    q0: dict[str, float] = Field(default_factory=dict)
    action_scale: float | dict[str, float] | None = None
    action_clip: float | None = Field(None, gt=0)
    pd: dict[str, Gains] = Field(default_factory=dict)
    sim: SimRates | None = None
    observation: ObsSection
    privileged: ObsSection | None = None
    recurrent: bool = False
    reset_method: str = "reset"
    mode: Literal["dynamic", "kinematic"] = "dynamic"
    notes: str = ""

    def to_yaml(self) -> str:
        return yaml.safe_dump(self.model_dump(mode="json", exclude_none=True), sort_keys=False, default_flow_style=None)

    def write(self, path: str | Path) -> Path:
        path = Path(path)
        path.write_text(self.to_yaml())
        return path


def load_card(path: str | Path) -> ModelCard:
    """Read and validate a ``policy.yaml``."""
    return load_yaml_model(path, ModelCard, "model card", CardError)


@dataclass
class BoundCard:
    """A card resolved against a robot config: vectors in the card's joint order or ``cfg.joints``."""

    card: ModelCard
    cfg: RobotConfig
    joints: list[str]  # action order
    idx: np.ndarray  # their indices in cfg.joints
    q0: np.ndarray  # (cfg.nj,) the policy's default posture
    scale: np.ndarray  # (len(joints),)
    kp: np.ndarray  # (cfg.nj,) gains with the card's overrides
    kd: np.ndarray
    obs: ObservationBuilder
    privileged: ObservationBuilder | None

    @property
    def n_action(self) -> int:
        return len(self.joints)

    def targets(self, action: np.ndarray) -> np.ndarray:
        """q_target of the card's joints from an action (clip, scale, add q0)."""
        a = np.asarray(action, float).reshape(-1)
        if a.shape != (self.n_action,):
            raise CardError(f"policy {self.card.name!r}: action has size {a.size}, the card's joints give {self.n_action}")
        if self.card.action_clip is not None:
            a = np.clip(a, -self.card.action_clip, self.card.action_clip)
        return self.q0[self.idx] + self.scale * a

    def action_for(self, q_target: np.ndarray) -> np.ndarray:
        """Inverse of :meth:`targets` (no clip) for joint targets of the card's joints."""
        return (np.asarray(q_target, float) - self.q0[self.idx]) / self.scale


def bind_card(card: ModelCard, cfg: RobotConfig, where: str = "<card>") -> BoundCard:
    """Resolve a card against ``cfg``; a mismatch fails naming the field or term."""
    if card.robot != cfg.name:
        raise CardError(f"{where}: card is for robot {card.robot!r}, the scene's robot is {cfg.name!r}")
    groups = {"lower": cfg.lower_joints, "upper": cfg.upper_joints, "all": cfg.joints}
    joints = groups[card.joints] if isinstance(card.joints, str) else list(card.joints)
    bad = [j for j in joints if j not in cfg.joints]
    if bad:
        raise CardError(f"{where}: joints {bad} are not joints of robot {cfg.name}")
    if len(set(joints)) != len(joints):
        raise CardError(f"{where}: joints listed twice")
    role_joints = groups["all" if card.role == "whole" else card.role]
    outside = [j for j in joints if j not in role_joints]
    if outside:
        raise CardError(f"{where}: role {card.role!r} drives {role_joints[0]}..; joints {outside} are outside it")
    bad = [j for j in card.q0 if j not in cfg.joints]
    if bad:
        raise CardError(f"{where}: q0 names unknown joints {bad}")
    q0 = np.array([card.q0.get(j, cfg.q0[j]) for j in cfg.joints])
    if card.action_scale is None:
        scale = np.full(len(joints), cfg.action_scale)
    elif isinstance(card.action_scale, dict):
        missing = [j for j in joints if j not in card.action_scale]
        if missing:
            raise CardError(f"{where}: action_scale lacks joints {missing}")
        scale = np.array([card.action_scale[j] for j in joints])
    else:
        scale = np.full(len(joints), float(card.action_scale))
    try:
        gcfg = cfg.with_gains(card.pd) if card.pd else cfg
    except ValueError as e:
        raise CardError(f"{where}: pd: {e}") from None
    idx = cfg.joint_index(joints)
    try:
        obs = ObservationBuilder(card.observation.specs(), cfg, joints, q0, history=card.observation.history)
        priv = ObservationBuilder(card.privileged.specs(), cfg, joints, q0, history=card.privileged.history) if card.privileged is not None else None
    except (ObsLayoutError, KeyError) as e:
        raise CardError(f"{where}: observation: {e}") from None
    if card.observation.size is not None and card.observation.size != obs.size:
        raise CardError(
            f"{where}: observation.size is {card.observation.size}, the terms give {obs.frame_size} x {card.observation.history} = {obs.size} ({', '.join(f'{n}:{s}' for n, _, s in obs.layout())})"
        )
    return BoundCard(card, cfg, joints, idx, q0, scale, gcfg.kp, gcfg.kd, obs, priv)
