"""`edt.feature_transform` returns scipy's distance transform and feature indices, bit for bit,
both in its closed form (seeds on one grid row) and otherwise."""

import numpy as np
import pytest
from scipy import ndimage

from strider_plan.planning.edt import feature_transform


def _grids():
    rng = np.random.default_rng(3)
    for ny, nx in ((1, 7), (5, 1), (56, 240), (31, 17)):
        for _ in range(4):
            seed = np.zeros((ny, nx), bool)
            j = int(rng.integers(ny))
            a, b = sorted(int(v) for v in rng.integers(nx, size=2))
            seed[j, a : b + 1] = True  # one run on one row: the closed form
            yield seed
            gappy = seed.copy()
            gappy[j, a] = gappy[j, b] = True
            if b - a > 2:
                gappy[j, a + 1] = False  # a run with a hole: scipy
            yield gappy
            if ny > 1:
                two = seed.copy()
                two[(j + 1) % ny, a] = True  # two rows: scipy
                yield two


@pytest.mark.parametrize("seed", list(_grids()))
def test_feature_transform_matches_scipy(seed):
    dist, nj, ni = feature_transform(seed)
    ref, (rj, ri) = ndimage.distance_transform_edt(~seed, return_indices=True)
    assert dist.dtype == ref.dtype and np.array_equal(dist, ref)
    assert np.array_equal(nj, rj) and np.array_equal(ni, ri)
