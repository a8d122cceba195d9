"""The quaternion of one rotation matrix (the experts' base pose) is bit-identical to the stacked
conversion (a round-off change of it alone moved a deterministic scenario's fall by seconds)."""

import numpy as np

from strider_plan.frames import mat_from_rpy, mat_to_quat_wxyz


def test_single_matrix_quaternion_bit_identical_to_stacked() -> None:
    rng = np.random.default_rng(7)
    angles = np.vstack([rng.uniform(-np.pi, np.pi, (500, 3)), rng.normal(0.0, 0.05, (500, 3)), np.zeros((1, 3)), [[np.pi, 0.0, 0.0], [0.0, np.pi, 0.0], [0.0, 0.0, np.pi]]])
    R = mat_from_rpy(angles)
    stacked = mat_to_quat_wxyz(R)
    for k, r in enumerate(R):
        assert np.array_equal(mat_to_quat_wxyz(r), stacked[k]), angles[k]
