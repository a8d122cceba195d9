"""Turn the QP's (q̈, τ) into the joint-position target a PD actuator holds for one policy period.

With q(t) = q + q̇ t + q̈ t²/2 over the hold [0, Δ], the PD torque kp (q_t − q(t)) − kd q̇(t)
averaged over the hold equals τ when
q_t = q + q̇Δ/2 + q̈Δ²/6 + (τ + kd (q̇ + q̈Δ/2)) / kp.
"""

from __future__ import annotations

import numpy as np

__all__ = ["predictive_pd_target"]


def predictive_pd_target(q: np.ndarray, qd: np.ndarray, qdd: np.ndarray, tau: np.ndarray, kp: np.ndarray, kd: np.ndarray, dt: float) -> np.ndarray:
    """Position target (same joint order as the inputs) for a hold of ``dt`` seconds."""
    return q + qd * dt / 2.0 + qdd * dt**2 / 6.0 + (tau + kd * (qd + qdd * dt / 2.0)) / kp
