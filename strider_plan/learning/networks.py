"""The networks of LD-PPO (paper §III-D): three-layer MLPs, the student encoder–decoder (E_S, D_S),
the teacher skill autoencoder (E_T, D_T) with the same latent size, and the critic.

Shapes: ``obs`` (B, n_obs) is the actor's stacked observation (oldest frame first), ``act``
(B, n_act) an action in action units (``q_target = q0 + scale * a``). Inputs are normalised by an
:class:`ObsNormalizer` whose statistics travel with the weights.

Residual actions (``NetworkConfig.residual``): the decoder's output is added to the current
frame's joint offsets divided by the action scale, ``a = (q - q0)/scale + D(...)``, so a zero
output holds the measured posture and the network learns the PD offset (torque over stiffness and
the motion ahead) rather than re-deriving the joint positions it is given.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch
from torch import nn

from .config import NetworkConfig

__all__ = ["mlp", "ObsNormalizer", "Gaussian", "StudentActor", "MLPActor", "TeacherAutoencoder", "Critic", "ResidualMap", "DeployedActor"]

#: Range of the latent log-variance (keeps KL terms finite).
LOGVAR_RANGE = (-10.0, 4.0)


def mlp(n_in: int, hidden: tuple[int, ...], n_out: int) -> nn.Sequential:
    """ELU MLP: ``len(hidden)`` hidden layers and a linear output layer."""
    layers: list[nn.Module] = []
    k = n_in
    for h in hidden:
        layers += [nn.Linear(k, h), nn.ELU()]
        k = h
    layers.append(nn.Linear(k, n_out))
    return nn.Sequential(*layers)


class ObsNormalizer(nn.Module):
    """Running mean and std of the inputs (Welford over every sample seen), applied as (x - m)/s."""

    def __init__(self, n: int, eps: float = 1e-2) -> None:
        super().__init__()
        self.register_buffer("mean", torch.zeros(n))
        self.register_buffer("var", torch.ones(n))
        self.register_buffer("count", torch.zeros(()))
        self.eps = eps

    @torch.no_grad()
    def update(self, x: torch.Tensor) -> None:
        n = x.shape[0]
        if n == 0:
            return
        m, v = x.mean(0), x.var(0, unbiased=False)
        tot = self.count + n
        delta = m - self.mean
        self.mean += delta * n / tot
        self.var.copy_((self.var * self.count + v * n + delta**2 * self.count * n / tot) / tot)
        self.count.copy_(tot)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return (x - self.mean) / torch.sqrt(self.var + self.eps)


@dataclass
class Gaussian:
    """A diagonal Gaussian by mean and log-variance."""

    mu: torch.Tensor
    logvar: torch.Tensor

    def sample(self) -> torch.Tensor:
        return self.mu + torch.exp(0.5 * self.logvar) * torch.randn_like(self.mu)

    def kl(self, other: Gaussian) -> torch.Tensor:
        """KL(self || other), summed over the last axis."""
        return 0.5 * (other.logvar - self.logvar + (torch.exp(self.logvar) + (self.mu - other.mu) ** 2) / torch.exp(other.logvar) - 1.0).sum(-1)

    def kl_standard(self) -> torch.Tensor:
        """KL(self || N(0, I))."""
        return 0.5 * (torch.exp(self.logvar) + self.mu**2 - 1.0 - self.logvar).sum(-1)


class ResidualMap(nn.Module):
    """(q - q0)/scale of the action joints, read from the newest frame of the observation."""

    def __init__(self, index: list[int], scale: list[float]) -> None:
        super().__init__()
        self.register_buffer("index", torch.as_tensor(index, dtype=torch.long))
        self.register_buffer("inv_scale", 1.0 / torch.as_tensor(scale, dtype=torch.float32))

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return obs.index_select(-1, self.index) * self.inv_scale


def _bound(x: torch.Tensor, m: float) -> torch.Tensor:
    """m · tanh(x / m): the identity near 0, never beyond ±m."""
    return m * torch.tanh(x / m)


def _split(h: torch.Tensor) -> Gaussian:
    mu, logvar = h.chunk(2, dim=-1)
    return Gaussian(mu, logvar.clamp(*LOGVAR_RANGE))


class StudentActor(nn.Module):
    """E_S(o) -> q_S(z | o); D_S([o, z]) -> action (plus the residual map)."""

    def __init__(self, n_obs: int, n_act: int, net: NetworkConfig, residual: ResidualMap | None) -> None:
        super().__init__()
        self.norm = ObsNormalizer(n_obs)
        self.encoder = mlp(n_obs, net.encoder, 2 * net.latent)
        self.decoder = mlp(n_obs + net.latent, net.decoder, n_act)
        self.residual = residual
        self.max_offset = net.max_offset
        self.log_std = nn.Parameter(torch.full((n_act,), net.init_log_std))

    def posterior(self, obs: torch.Tensor) -> Gaussian:
        return _split(self.encoder(self.norm(obs)))

    def decode(self, obs: torch.Tensor, z: torch.Tensor) -> torch.Tensor:
        a = _bound(self.decoder(torch.cat([self.norm(obs), z], dim=-1)), self.max_offset)
        return a + self.residual(obs) if self.residual is not None else a

    def forward(self, obs: torch.Tensor, sample: bool = False) -> tuple[torch.Tensor, Gaussian]:
        """(action mean, latent posterior); ``sample`` decodes a drawn z, else the posterior mean."""
        q = self.posterior(obs)
        return self.decode(obs, q.sample() if sample else q.mu), q


class MLPActor(nn.Module):
    """The plain actor of the ``no_encdec`` ablation (vanilla D-PPO): MLP(o) -> action."""

    def __init__(self, n_obs: int, n_act: int, net: NetworkConfig, residual: ResidualMap | None) -> None:
        super().__init__()
        self.norm = ObsNormalizer(n_obs)
        self.net = mlp(n_obs, net.encoder + net.decoder, n_act)
        self.residual = residual
        self.max_offset = net.max_offset
        self.log_std = nn.Parameter(torch.full((n_act,), net.init_log_std))

    def forward(self, obs: torch.Tensor, sample: bool = False) -> tuple[torch.Tensor, Gaussian | None]:
        a = _bound(self.net(self.norm(obs)), self.max_offset)
        return (a + self.residual(obs) if self.residual is not None else a), None


class TeacherAutoencoder(nn.Module):
    """E_T([o, a_T]) -> q_T(z | o, a_T); D_T([o, z]) -> reconstructed a_T (training only)."""

    def __init__(self, n_obs: int, n_act: int, net: NetworkConfig, residual: ResidualMap | None) -> None:
        super().__init__()
        self.norm = ObsNormalizer(n_obs)
        self.encoder = mlp(n_obs + n_act, net.encoder, 2 * net.latent)
        self.decoder = mlp(n_obs + net.latent, net.decoder, n_act)
        self.residual = residual

    def posterior(self, obs: torch.Tensor, act: torch.Tensor) -> Gaussian:
        on = self.norm(obs)
        a = act - self.residual(obs) if self.residual is not None else act
        return _split(self.encoder(torch.cat([on, a], dim=-1)))

    def forward(self, obs: torch.Tensor, act: torch.Tensor) -> tuple[torch.Tensor, Gaussian]:
        q = self.posterior(obs, act)
        a = self.decoder(torch.cat([self.norm(obs), q.sample()], dim=-1))
        return (a + self.residual(obs) if self.residual is not None else a), q


class Critic(nn.Module):
    """V(o_priv) on the privileged layout."""

    def __init__(self, n_obs: int, net: NetworkConfig) -> None:
        super().__init__()
        self.norm = ObsNormalizer(n_obs)
        self.net = mlp(n_obs, net.critic, 1)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return self.net(self.norm(obs)).squeeze(-1)


class DeployedActor(nn.Module):
    """What is exported: observation -> action mean, the latent at its posterior mean."""

    def __init__(self, actor: StudentActor | MLPActor) -> None:
        super().__init__()
        self.actor = actor

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return self.actor(obs, sample=False)[0]
