"""Parameters of the model-based experts: one typed group per stage of the 50 Hz tick, each field
documented where it is defined (``phase``, ``swing``, ``dcm``, ``load``, ``tasks``, ``wbc``). The
history of what was tried lives in ``experts/README.md``."""

from __future__ import annotations

from dataclasses import dataclass, field

from .dcm import DcmParams
from .load import LoadParams
from .phase import PhaseParams
from .swing import SwingParams
from .tasks import PD, TaskParams, TaskWeights
from .wbc import QpParams

__all__ = ["ExpertParams", "PhaseParams", "SwingParams", "DcmParams", "LoadParams", "TaskParams", "TaskWeights", "PD", "QpParams"]


@dataclass(frozen=True)
class ExpertParams:
    """Every parameter of the lower expert, by stage."""

    phase: PhaseParams = field(default_factory=PhaseParams)  #: contact and phase state machine
    swing: SwingParams = field(default_factory=SwingParams)  #: footholds and swing paths
    dcm: DcmParams = field(default_factory=DcmParams)  #: ZMP plan, DCM feedback, step adaptation
    load: LoadParams = field(default_factory=LoadParams)  #: external-load observer
    tasks: TaskParams = field(default_factory=TaskParams)  #: the QP's tasks and the pelvis height
    wbc: QpParams = field(default_factory=QpParams)  #: the QP's contact model and limits
    policy_dt: float = 0.02  #: 50 Hz action period Δ of the predictive PD target (s)
