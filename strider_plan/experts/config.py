"""Parameters of the model-based experts: one typed group per stage of the 50 Hz tick, each field
documented where it is defined (``capture``, ``phase``, ``swing``, ``dcm``, ``load``, ``tasks``, ``wbc``). The
history of what was tried lives in ``experts/README.md``."""

from __future__ import annotations

from dataclasses import dataclass, field

from .capture import CaptureParams
from .dcm import DcmParams
from .load import LoadParams
from .phase import PhaseParams
from .swing import SwingParams
from .tasks import PD, TaskParams, TaskWeights
from .wbc import QpParams

__all__ = ["ExpertParams", "WALK_TRACKING", "CaptureParams", "PhaseParams", "SwingParams", "DcmParams", "LoadParams", "TaskParams", "TaskWeights", "PD", "QpParams"]


@dataclass(frozen=True)
class ExpertParams:
    """Every parameter of the lower expert, by stage."""

    capture: CaptureParams = field(default_factory=CaptureParams)  #: the standing capture step
    phase: PhaseParams = field(default_factory=PhaseParams)  #: contact and phase state machine
    swing: SwingParams = field(default_factory=SwingParams)  #: footholds and swing paths
    dcm: DcmParams = field(default_factory=DcmParams)  #: ZMP plan, DCM feedback, step adaptation
    load: LoadParams = field(default_factory=LoadParams)  #: external-load observer
    tasks: TaskParams = field(default_factory=TaskParams)  #: the QP's tasks and the pelvis height
    wbc: QpParams = field(default_factory=QpParams)  #: the QP's contact model and limits
    policy_dt: float = 0.02  #: 50 Hz action period Δ of the predictive PD target (s)


#: Session 10's walking velocity tracking (README): the shaped single-support ZMP, the forward DCM
#: integral and the lateral carry, all off by default: flat_walk vel_err 0.163 -> 0.149 m/s (seeds
#: 9700-9709, no added fall), but stairs_box's approach moves and a leading 0.12 m step-up then
#: catches its toe on the riser (its deterministic test's e3d 31 mm > 15 mm).
WALK_TRACKING = ExpertParams(
    swing=SwingParams(walk_lateral_carry=True),
    dcm=DcmParams(walk_zmp_inward=0.015, walk_zmp_roll=1.5, walk_zmp_roll_max=0.14, walk_dcm_integral=3.0, walk_dcm_integral_max=0.03),
)
