"""The training configuration: one typed, validated YAML file per run (``configs/train/*.yaml``).

Every field has one line saying what it means; defaults are the shipped recipe. A bad file fails
before anything runs, naming the file, the field and what was expected (:class:`TrainConfigError`).
The history of what was tried lives in ``docs/training.md``, not here.
"""

from __future__ import annotations

from pathlib import Path
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from strider_plan.validation import load_yaml_model

__all__ = [
    "TrainConfigError",
    "NetworkConfig",
    "PPOConfig",
    "LDConfig",
    "DAggerConfig",
    "CurriculumConfig",
    "RewardConfig",
    "EvalConfig",
    "TrainConfig",
    "Variant",
    "load_train_config",
]

#: The Table I ablations, selected by one value.
Variant = Literal["ldppo", "no_latent", "no_encdec", "no_dagger", "no_ppo"]


class TrainConfigError(ValueError):
    """A training config that cannot be read or validated; names the file and the field."""


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class NetworkConfig(_Strict):
    encoder: tuple[int, ...] = Field((256, 128), description="hidden sizes of E_S and E_T (three-layer MLPs with the output layer)")
    decoder: tuple[int, ...] = Field((256, 128), description="hidden sizes of D_S and D_T (and of the MLP actor of no_encdec)")
    critic: tuple[int, ...] = Field((256, 128), description="hidden sizes of the critic on the privileged layout")
    latent: int = Field(16, ge=1, description="size of the skill latent z (student and teacher)")
    init_log_std: float = Field(-2.0, description="initial log std of the Gaussian action noise (action units)")
    max_log_std: float = Field(0.0, description="the log std is clamped to at most this after every update (keeps exploration below what the teachers absorb)")
    max_offset: float = Field(4.0, gt=0, description="the decoder output is bounded to +- this (action units) by a scaled tanh: 1 rad at action scale 0.25")
    residual: bool = Field(True, description="the action is (q - q0)/scale of the current frame plus the decoder output")


class PPOConfig(_Strict):
    reward_scale: float = Field(0.05, gt=0, description="rewards are multiplied by this before GAE (keeps returns of order 1)")
    gamma: float = Field(0.99, gt=0, le=1, description="discount per policy step")
    lam: float = Field(0.95, ge=0, le=1, description="GAE lambda")
    clip: float = Field(0.2, gt=0, description="clipped-surrogate ratio range 1 +- clip")
    value_clip: float = Field(0.2, gt=0, description="value-function clipping range around the old value")
    value_coef: float = Field(1.0, ge=0, description="weight of the value loss")
    entropy_coef: float = Field(0.0, ge=0, description="weight of the entropy bonus")
    desired_kl: float = Field(0.01, gt=0, description="target KL of the adaptive learning rate")
    lr: float = Field(3e-4, gt=0, description="initial learning rate (adapted by the KL rule)")
    lr_bounds: tuple[float, float] = Field((1e-5, 1e-3), description="range the adaptive learning rate stays in")
    epochs: int = Field(4, ge=1, description="passes over each iteration's data")
    minibatch: int = Field(2048, ge=8, description="samples per gradient step")
    max_grad_norm: float = Field(1.0, gt=0, description="gradient-norm clip")


class LDConfig(_Strict):
    alpha: float = Field(0.9, ge=0, le=1, description="L = (1 - alpha) L_PPO + alpha (L_rec + beta L_align)")
    beta: float = Field(0.05, ge=0, description="weight of the latent alignment KL(q_S || q_T)")
    teacher_prior: float = Field(1e-3, ge=0, description="weight of KL(q_T || N(0, I)) keeping the teacher latent at unit scale")
    warmup_iterations: int = Field(2, ge=0, description="iterations that train the teacher autoencoder alone (no student update)")
    bc_epochs: int = Field(4, ge=1, description="passes over the aggregated DAgger buffer per iteration (capped by bc_steps)")
    bc_steps: int = Field(400, ge=1, description="most gradient steps on the aggregated buffer per iteration")
    bc_lr: float = Field(1e-3, gt=0, description="learning rate of the distillation steps")
    final_steps: int = Field(0, ge=0, description="after the last iteration: this many distillation steps on the whole aggregated buffer, learning rate cosine-decayed from bc_lr to 0 (0: none)")
    final_batch: int = Field(1024, ge=8, description="minibatch of the final distillation")


class DAggerConfig(_Strict):
    buffer: int = Field(400_000, ge=1, description="capacity of the aggregated labelled dataset (oldest dropped first)")
    expert_prob: tuple[float, float] = Field((0.8, 0.0), description="probability that the expert acts in a segment, at the first and the decay_iterations-th iteration (linear)")
    decay_iterations: int = Field(20, ge=1, description="iterations over which expert_prob goes from its first to its last value")
    segment: tuple[float, float] = Field((0.4, 1.6), description="length range (s) of the segments in which one controller (expert or student) acts")
    drop_before_fall: float = Field(0.3, ge=0, description="labels of the last this-many seconds before a fall are not kept (states the expert cannot recover from)")
    action_noise: float = Field(0.0, ge=0, description="std (action units) of noise added to the expert's executed action (DART)")
    label_every: int = Field(1, ge=1, description="student's ticks: the expert labels (solves) every this-many-th, between it only advances its state; its own ticks all labelled")


class CurriculumConfig(_Strict):
    kinds: dict[Literal["stand", "walk", "step", "carry", "upper"], float] = Field(
        default_factory=lambda: {"stand": 0.15, "walk": 0.45, "step": 0.4}, description="episode kinds and their sampling weights"
    )
    upper_while: dict[Literal["stand", "walk", "step"], float] = Field(
        default_factory=lambda: {"stand": 1.0, "walk": 1.0, "step": 1.0}, description="upper kind: what the legs do while a clip plays, and the weights"
    )
    episode_time: float = Field(12.0, gt=0, description="longest episode (s of sim); episodes also end on a fall or when the tasks are done")
    widen_iterations: int = Field(20, ge=1, description="iterations over which the command ranges widen from their start to their full size")
    speed: tuple[float, float] = Field((0.15, 0.6), description="walking speed range (m/s) at full width")
    step_forward: float = Field(0.3, gt=0.1, le=0.45, description="longest forward step (m, stance-foot frame) of the flat step episodes' sampler at full width")
    height: tuple[float, float] = Field((0.68, 0.78), description="commanded pelvis height range (m) at full width")
    pitch: float = Field(0.3, ge=0, description="commanded torso pitch range +- (rad) at full width")
    roll: float = Field(0.1, ge=0, description="commanded torso roll range +- (rad) at full width")
    yaw: float = Field(0.5, ge=0, description="commanded torso yaw range +- (rad) at full width")
    hand_offset: float = Field(0.08, ge=0, description="random smooth offsets (m) added to clip hand targets (upper kind)")
    reset_noise: float = Field(1.0, ge=0, description="reset-noise scale (the runner's ResetNoise times this)")
    friction: tuple[float, float] = Field((1.0, 1.0), description="domain randomisation: range of the friction scale drawn per episode ((1, 1): off)")
    link_mass: tuple[float, float] = Field((1.0, 1.0), description="domain randomisation: range of each link's mass scale ((1, 1): off)")
    gains: tuple[float, float] = Field((1.0, 1.0), description="domain randomisation: range of each joint's kp and kd scale ((1, 1): off)")
    push_prob: float = Field(0.2, ge=0, le=1, description="probability that an episode gets one random push")
    push_force: float = Field(60.0, ge=0, description="largest push (N, 0.1 s) on the torso")


class RewardConfig(_Strict):
    weights: dict[str, float] = Field(
        default_factory=lambda: {
            "alive": 1.0,
            "velocity": 1.0,
            "posture": 0.5,
            "foothold": 2.0,
            "hand_pose": 1.0,
            "imitation": 1.0,
            "action_rate": 0.05,
            "torque": 1e-5,
            "foot_slip": 0.1,
            "fall": 20.0,
        },
        description="reward term name -> weight (terms in strider_plan.learning.rewards.TERMS)",
    )


class EvalConfig(_Strict):
    every: int = Field(5, ge=1, description="evaluate the student alone every this many iterations")
    episodes: int = Field(2, ge=0, description="student-only evaluation episodes per evaluation")


class TrainConfig(_Strict):
    role: Literal["student", "upper"] = Field(description="student: the lower body (legs + waist) from the 15-D command; upper: the arms from hand targets")
    variant: Variant = Field("ldppo", description="algorithm: LD-PPO or one of its Table I ablations")
    seed: int = Field(0, description="seeds the networks, the curriculum and the episodes")
    iterations: int = Field(40, ge=1, description="training iterations")
    workers: int = Field(2, ge=1, description="rollout worker processes")
    episodes_per_worker: int = Field(2, ge=1, description="episodes each worker runs per iteration")
    threads: int = Field(1, ge=1, description="torch threads of the learner")
    checkpoint_every: int = Field(1, ge=1, description="write a checkpoint every this many iterations")
    init: str | None = Field(
        None,
        description="a new run: its actor starts from this exported policy (a name under policies/ or a folder: same role, layout, network); teacher and critic start fresh",
    )
    arms: str | list[str] = Field(
        "expert",
        description="role student: the arms policy, or a list (one drawn per episode): a policy name or folder (upper_g1, the arms it is deployed beside) or expert",
    )
    network: NetworkConfig = NetworkConfig()
    ppo: PPOConfig = PPOConfig()
    ld: LDConfig = LDConfig()
    dagger: DAggerConfig = DAggerConfig()
    curriculum: CurriculumConfig = CurriculumConfig()
    rewards: RewardConfig = RewardConfig()
    eval: EvalConfig = EvalConfig()


def load_train_config(path: str | Path) -> TrainConfig:
    """Read and validate a training config; errors name the file and each bad field."""
    return load_yaml_model(path, TrainConfig, "training config", TrainConfigError)
