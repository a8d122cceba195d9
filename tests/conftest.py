from pathlib import Path

import numpy as np
import pytest

from strider_plan.footholds.filter import FilterParams, FootholdFilter, SoleExtents
from strider_plan.scenario import parse_scenario
from strider_plan.terrain.terrain import Terrain

G1_SOLE = SoleExtents(l_r=0.055, l_f=0.125, w=0.035)

#: The repository root and its bundled scenarios, resolved from this file (tests run from any directory).
ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = ROOT / "scenarios"


def make_terrain(features, size=(4.0, 3.0), origin=(-1.0, -1.5), resolution=0.01):
    scen = parse_scenario({"name": "t", "terrain": {"resolution": resolution, "size": list(size), "origin": list(origin), "features": features}})
    return Terrain.from_scenario(scen)


def make_filter(features, **params):
    terrain = make_terrain(features)
    return FootholdFilter(terrain.heightmap(), FilterParams(sole=G1_SOLE, **params)), terrain


@pytest.fixture(scope="module")
def cfg():
    """The packaged G1 robot config."""
    from strider_plan.robots import load_robot_config

    return load_robot_config("g1")


@pytest.fixture(scope="module")
def ik(cfg):
    """A placo whole-body IK on the G1 (one per test module, as each module had before)."""
    from strider_plan.wbik import WholeBodyIK

    return WholeBodyIK(cfg)


@pytest.fixture
def rng():
    return np.random.default_rng(0)
