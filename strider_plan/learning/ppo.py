"""PPO (Schulman et al. 2017), as the pieces LD-PPO combines: GAE, the clipped surrogate with value
clipping and advantage normalisation, and the adaptive-KL learning-rate rule.

Read top to bottom: :func:`gae` turns an episode's rewards and values into advantages and returns;
:func:`ppo_loss` is the loss of one minibatch; :func:`adapt_lr` is the KL rule applied after a step.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from .config import PPOConfig

__all__ = ["gae", "PPOBatch", "ppo_loss", "gaussian_log_prob", "gaussian_kl", "adapt_lr"]


def gae(reward: np.ndarray, value: np.ndarray, terminal: bool, gamma: float, lam: float) -> tuple[np.ndarray, np.ndarray]:
    """Advantages and returns of one episode. A terminal episode (a fall) bootstraps with 0, one cut
    by time or by the end of its tasks with its last value."""
    n = len(reward)
    adv = np.zeros(n, np.float32)
    last = 0.0
    nxt = 0.0 if terminal else float(value[-1]) if n else 0.0
    for t in range(n - 1, -1, -1):
        delta = reward[t] + gamma * nxt - value[t]
        last = delta + gamma * lam * last
        adv[t] = last
        nxt = value[t]
    return adv, adv + value.astype(np.float32)


def gaussian_log_prob(mu: torch.Tensor, log_std: torch.Tensor, a: torch.Tensor) -> torch.Tensor:
    return (-0.5 * ((a - mu) / torch.exp(log_std)) ** 2 - log_std - 0.5 * np.log(2 * np.pi)).sum(-1)


def gaussian_kl(mu0: torch.Tensor, log_std0: torch.Tensor, mu1: torch.Tensor, log_std1: torch.Tensor) -> torch.Tensor:
    """KL(N0 || N1) of diagonal Gaussians, summed over the action."""
    return (log_std1 - log_std0 + (torch.exp(2 * log_std0) + (mu0 - mu1) ** 2) / (2 * torch.exp(2 * log_std1)) - 0.5).sum(-1)


@dataclass
class PPOBatch:
    """A minibatch of on-policy samples (the ticks where the student acted)."""

    obs: torch.Tensor
    critic: torch.Tensor
    action: torch.Tensor
    old_logp: torch.Tensor
    old_mu: torch.Tensor
    old_value: torch.Tensor
    advantage: torch.Tensor
    ret: torch.Tensor


def ppo_loss(mu: torch.Tensor, log_std: torch.Tensor, value: torch.Tensor, b: PPOBatch, p: PPOConfig) -> tuple[torch.Tensor, dict[str, float]]:
    """Clipped surrogate + clipped value loss − entropy bonus, and the KL to the behaviour policy."""
    adv = (b.advantage - b.advantage.mean()) / (b.advantage.std() + 1e-8)
    logp = gaussian_log_prob(mu, log_std, b.action)
    ratio = torch.exp((logp - b.old_logp).clamp(max=20.0))  # bounded: a far-off sample cannot overflow the ratio
    surrogate = -torch.min(ratio * adv, torch.clamp(ratio, 1 - p.clip, 1 + p.clip) * adv).mean()
    v_clip = b.old_value + (value - b.old_value).clamp(-p.value_clip, p.value_clip)
    value_loss = torch.max((value - b.ret) ** 2, (v_clip - b.ret) ** 2).mean()
    entropy = (log_std + 0.5 * np.log(2 * np.pi * np.e)).sum()
    loss = surrogate + p.value_coef * value_loss - p.entropy_coef * entropy
    with torch.no_grad():
        kl = gaussian_kl(b.old_mu, log_std.detach(), mu.detach(), log_std.detach()).mean()
    return loss, {"surrogate": float(surrogate.detach()), "value": float(value_loss.detach()), "entropy": float(entropy.detach()), "kl": float(kl)}


def adapt_lr(lr: float, kl: float, p: PPOConfig) -> float:
    """rsl_rl's rule: shrink the step when the policy moved more than twice the target KL, grow it
    when it moved less than half of it."""
    if kl > 2.0 * p.desired_kl:
        lr /= 1.5
    elif kl < 0.5 * p.desired_kl:
        lr *= 1.5
    return float(np.clip(lr, *p.lr_bounds))
