"""LD-PPO (paper §III-D, eq. 12–16): L = (1 − α) L_PPO + α (L_rec + β L_align).

* L_rec = ½ (‖â_T − a_T‖² + ‖â_S − a_T‖²): the teacher autoencoder's and the student's
  reconstructions of the expert action (DAgger labels of the states the student visited);
* L_align = KL(q_S(z | o) ‖ q_T(z | o, a_T)): the student's latent posterior pulled to the
  teacher's (the teacher side is the target: no gradient flows into it through this term);
* a small KL(q_T ‖ N(0, I)) (``LDConfig.teacher_prior``) keeps the teacher latent at unit scale so
  that the alignment term stays finite;
* during the warm-up only the teacher autoencoder learns (its reconstruction), fixing the target
  latent before the student is aligned to it.

The Table I ablations are one switch each (:func:`variant_weights`): ``no_latent`` β = 0,
``no_encdec`` an MLP actor and L_act = ‖μ_S(o) − a_T‖², ``no_dagger`` no student reconstruction
(the student learns from PPO and the alignment alone), ``no_ppo`` α = 1. Squared norms are means
over the action's components, so the weights do not depend on the number of joints.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

from .config import LDConfig, Variant
from .networks import MLPActor, StudentActor, TeacherAutoencoder

__all__ = ["VariantWeights", "variant_weights", "ld_loss"]


@dataclass(frozen=True)
class VariantWeights:
    """Which terms a variant keeps, and their weights."""

    alpha: float  # weight of the distillation side; 1 - alpha goes to PPO
    beta: float  # latent alignment
    student_rec: bool  # the student's action reconstruction (DAgger supervision)
    teacher: bool  # the teacher autoencoder is trained (and aligned to)
    encdec: bool  # the encoder-decoder actor (else an MLP actor)


def variant_weights(variant: Variant, ld: LDConfig) -> VariantWeights:
    if variant == "ldppo":
        return VariantWeights(ld.alpha, ld.beta, True, True, True)
    if variant == "no_latent":
        return VariantWeights(ld.alpha, 0.0, True, False, True)
    if variant == "no_encdec":
        return VariantWeights(ld.alpha, 0.0, True, False, False)
    if variant == "no_dagger":
        return VariantWeights(ld.alpha, ld.beta, False, True, True)
    if variant == "no_ppo":
        return VariantWeights(1.0, ld.beta, True, True, True)
    raise ValueError(f"variant: expected ldppo | no_latent | no_encdec | no_dagger | no_ppo, got {variant!r}")


def _mse(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    return ((a - b) ** 2).mean()


def ld_loss(
    actor: StudentActor | MLPActor, teacher: TeacherAutoencoder | None, obs: torch.Tensor, label: torch.Tensor, w: VariantWeights, ld: LDConfig, warmup: bool
) -> tuple[torch.Tensor, dict[str, float]]:
    """L_rec + β L_align (+ the teacher prior) on a minibatch of labelled observations."""
    terms: dict[str, torch.Tensor] = {}
    q_t = None
    if w.teacher and teacher is not None:
        a_t, q_t = teacher(obs, label)
        terms["rec_teacher"] = _mse(a_t, label)
        terms["teacher_prior"] = q_t.kl_standard().mean()
    if not warmup:
        if isinstance(actor, StudentActor):
            q_s = actor.posterior(obs)
            if w.student_rec:
                terms["rec_student"] = _mse(actor.decode(obs, q_s.sample()), label)
            if w.beta > 0 and q_t is not None:
                from .networks import Gaussian

                terms["align"] = q_s.kl(Gaussian(q_t.mu.detach(), q_t.logvar.detach())).mean()
        elif w.student_rec:
            terms["rec_student"] = _mse(actor(obs)[0], label)
    loss = torch.zeros(())
    loss = loss + 0.5 * terms.get("rec_teacher", 0.0) + 0.5 * terms.get("rec_student", 0.0)
    loss = loss + w.beta * terms.get("align", 0.0) + ld.teacher_prior * terms.get("teacher_prior", 0.0)
    return loss, {k: float(v.detach()) for k, v in terms.items()}
