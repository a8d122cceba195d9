"""Drops: a step down raises its eq. 11 apex so that the sole stays above its start height until the
heel has passed an edge ``SwingParams.drop_gap`` ahead of the start toe (drops.yaml's first 0.15 m
drop caught the platform's edge: the 0.08 m apex took the heel below the platform 1 cm before the
edge)."""

from pathlib import Path

import numpy as np
import pytest

from strider_plan.experts.command import FOOT, ExpertInput
from strider_plan.experts.geometry import FootState
from strider_plan.experts.swing import SwingParams, SwingPlanner, drop_clearance
from strider_plan.planning.swing import swing_horizontal
from strider_plan.robots import load_robot_config

CFG = load_robot_config("g1")
SOLE = CFG.feet.sole.l_r + CFG.feet.sole.l_f
SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"


def _plan(dz: float, dx: float = 0.30):
    planner = SwingPlanner(SwingParams(), CFG.step_model, 0.02, SOLE)
    stance = FootState(np.array([0.0, -0.12, 0.45]), 0.0)
    start = FootState(np.array([0.0, 0.12, 0.45]), 0.0)
    cmd = np.zeros(15)
    cmd[3] = CFG.pelvis_height
    cmd[FOOT["left"]] = [dx, 0.24, dz, 0.0]
    return planner.plan("left", ExpertInput(cmd, np.array([0.3, 0.0])), "step", stance, start, 1.0)


def test_drop_clearance_keeps_the_sole_above_its_start_until_the_heel_passes_the_edge():
    gap = SwingParams().drop_gap
    plan = _plan(-0.15)
    assert plan.clearance > CFG.step_model.swing_clearance
    s = np.linspace(0.0, 1.0, 2001)
    refs = [plan.ref(float(si), 2.5) for si in s]
    z = np.array([r.pos[2] for r in refs])
    heel = np.array([r.pos[0] for r in refs]) - CFG.feet.sole.l_r
    edge = CFG.feet.sole.l_f + gap  # start toe + gap (start foot frame at x = 0)
    assert np.all(z[heel < edge - 1e-3] >= 0.45 - 1e-4)
    np.testing.assert_allclose(refs[-1].pos, plan.target, atol=1e-12)


@pytest.mark.parametrize("dz", [-0.07, -0.10, -0.12])
def test_shallower_steps_down_keep_the_nominal_apex(dz):
    """Stepping stones (≤ 0.07 m), the bench's 0.10 / 0.12 m steps down and the 0.12 m stairs at 0.30 m
    strides already clear the edge at the nominal apex: their swings are unchanged."""
    assert _plan(dz).clearance == CFG.step_model.swing_clearance


def test_drop_clearance_formula():
    h = drop_clearance(-0.15, 0.30, 0.24, (0.0, 0.8))
    s = np.linspace(0.0, 1.0, 201)
    moved = swing_horizontal(np.clip(s / 0.8, 0.0, 1.0)) * 0.30
    w = swing_horizontal(s[np.argmax(moved >= 0.24)])
    assert w * (-0.15 + 4.0 * h * (1.0 - w)) == pytest.approx(0.0, abs=1e-12)  # back at the start height there
    assert drop_clearance(-0.15, 0.20, 0.24, (0.0, 0.8)) == 0.0  # a stride shorter than the heel's travel


@pytest.mark.slow
def test_drops_first_drop_lands_on_its_foothold():
    """drops.yaml: the first 0.15 m drop lands within 1 cm of its foothold (it landed on the platform's
    edge, 0.08 m short, with the nominal apex). The course itself is not passed yet: the expert falls
    in the double support after the drop (experts/README, Session 9)."""
    from strider_plan.sim.runner import RunOptions, run

    res = run(SCENARIOS / "drops.yaml", RunOptions(lower="expert", upper="expert", progress=False, duration=3.3))
    drop = next(s for s in res.report["steps"] if s["target"]["z"] < 0.35)
    assert drop["touched"]
    assert drop["e3d_mm"] < 10.0
