"""The experts' state map: the base quaternion is bit-identical to frames.mat_to_quat_wxyz (a
round-off change of it alone moved a deterministic scenario's fall by seconds)."""

import numpy as np

from strider_plan.experts.policy import _quat_wxyz
from strider_plan.frames import mat_from_rpy, mat_to_quat_wxyz


def test_quaternion_bit_identical_to_frames() -> None:
    rng = np.random.default_rng(7)
    angles = np.vstack([rng.uniform(-np.pi, np.pi, (500, 3)), rng.normal(0.0, 0.05, (500, 3)), np.zeros((1, 3)), [[np.pi, 0.0, 0.0], [0.0, np.pi, 0.0], [0.0, 0.0, np.pi]]])
    for rpy in angles:
        R = mat_from_rpy(rpy)
        assert np.array_equal(np.array(_quat_wxyz(R)), mat_to_quat_wxyz(R)), rpy
