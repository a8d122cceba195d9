"""Model-based experts: whole-body inverse-dynamics QP teachers for stand / walk / step, and arm IK.

Modules, the 50 Hz tick's stages first: ``phase`` (contact and phase state machine, the lift-off
gate), ``swing`` (footholds and the eq. 11 swing plan), ``dcm`` (ZMP plan, DCM reference, step
adaptation), ``load`` (the load observer), ``tasks`` (the QP's tasks), ``wbc`` (the QP on MuJoCo's
dynamics, through qpsolvers), ``predictive_pd`` (QP → 50 Hz PD target); ``locomotion`` (the lower
expert: the stages in order), ``geometry`` (small shared helpers), ``config`` (the live
parameters), ``command`` (the 15-D command + phases an expert reads), ``policy`` (sim-layer Policy
wrappers, ``make_policy``), ``rollout`` (a bare 50 Hz loop for tests and benchmarks),
``bench_runner`` / ``bench`` / ``robustness`` (``bench experts``), ``sweep`` (``bench
robustness``), ``trace`` (``strider-plan trace``).

``expert`` is declared in ``pyproject.toml`` as an entry point of ``strider_plan.policies``
(``make_policy``), so ``strider-plan run --lower expert --upper expert`` resolves to these experts
without the sim layer importing this package.
"""

from __future__ import annotations

from .command import ExpertInput, infer_mode
from .config import DcmParams, ExpertParams, LoadParams, PhaseParams, QpParams, SwingParams, TaskParams
from .locomotion import LocomotionExpert
from .policy import LowerExpertPolicy, UpperExpertPolicy, make_policy

__all__ = [
    "ExpertInput",
    "infer_mode",
    "ExpertParams",
    "PhaseParams",
    "SwingParams",
    "DcmParams",
    "LoadParams",
    "TaskParams",
    "QpParams",
    "LocomotionExpert",
    "LowerExpertPolicy",
    "UpperExpertPolicy",
    "make_policy",
]
