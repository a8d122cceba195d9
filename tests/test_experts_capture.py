"""The standing capture step (experts/capture.py): when it triggers, which leg steps, where to, and
that G1 survives the 120 N standing pushes from the front and the back with it."""

import numpy as np
import pytest

from strider_plan.commands.layout import COMMAND_DIM, FOOT, H
from strider_plan.experts.bench_runner import BenchRunner
from strider_plan.experts.capture import CaptureParams, CaptureStep
from strider_plan.experts.command import ExpertInput, infer_mode
from strider_plan.experts.config import ExpertParams
from strider_plan.experts.geometry import FootState
from strider_plan.experts.rollout import build_world
from strider_plan.planning.swing import LIFT_OFF
from strider_plan.robots import load_robot_config

CFG = load_robot_config("g1")
FEET = {"left": FootState(np.array([0.0, 0.12, 0.0]), 0.0), "right": FootState(np.array([0.0, -0.12, 0.0]), 0.0)}
OMEGA = 3.6


def _stand_input() -> ExpertInput:
    c = np.zeros(COMMAND_DIM)
    c[H] = 0.75
    return ExpertInput(c, np.zeros(2))


def _capture() -> CaptureStep:
    return CaptureStep(CaptureParams(), CFG.feet.sole, CFG.step_model, 0.02)


def test_outside_is_signed_and_names_the_edge():
    cap, sole = _capture(), CFG.feet.sole
    d, lateral, _ = cap.outside(np.array([0.03, 0.0]), FEET)
    assert d < -0.05  # well inside
    d, lateral, lat = cap.outside(np.array([sole.l_f + 0.02, 0.0]), FEET)
    assert d == pytest.approx(0.02) and not lateral
    d, lateral, lat = cap.outside(np.array([0.0, -0.12 - sole.w - 0.03]), FEET)
    assert d == pytest.approx(0.03) and lateral and lat == -1.0


def test_stepping_side_lateral_leg_or_trailing_foot():
    staggered = {"left": FootState(np.array([0.0, 0.12, 0.0]), 0.0), "right": FootState(np.array([0.3, -0.12, 0.0]), 0.0)}
    assert CaptureStep.stepping_side(np.array([0.0, 0.3]), FEET, True, 1.0) == "left"
    assert CaptureStep.stepping_side(np.array([0.0, -0.3]), FEET, True, -1.0) == "right"
    assert CaptureStep.stepping_side(np.array([0.5, 0.0]), staggered, False, 1.0) == "left"  # the trailing foot


def test_foothold_is_the_predicted_dcm_inside_the_reach():
    cap, sole, sm = _capture(), CFG.feet.sole, CFG.step_model
    stance = FEET["left"]
    centre = 0.5 * (sole.l_f - sole.l_r)
    xi = np.array([0.12, 0.0])
    f = cap.foothold("right", stance, xi, OMEGA, 0.2)
    grow = np.exp(OMEGA * 0.2)
    assert f[0] == pytest.approx(centre + (xi[0] - centre) * grow - centre)
    assert -sm.lateral_max <= f[1] <= -max(sm.lateral_min, cap.p.width)
    far = cap.foothold("right", stance, np.array([0.6, -0.6]), OMEGA, 0.3)
    assert far[0] == pytest.approx(sm.max_forward) and far[1] == pytest.approx(-sm.lateral_max)
    assert far[2] == 0.0 and far[3] == 0.0


def test_input_rewrites_a_stand_into_a_step_then_gives_it_back():
    cap, inp = _capture(), _stand_input()
    inside = cap.input(inp, "stand", np.array([0.03, 0.0]), OMEGA, FEET, False)
    assert inside is inp and cap.active is None
    out = cap.input(inp, "stand", np.array([0.15, 0.01]), OMEGA, FEET, False)
    assert infer_mode(out) == "step" and cap.count == 1
    side = cap.active.side
    assert out.swing_side() == side
    assert np.array_equal(out.command[FOOT[side]], cap.active.foothold)
    assert out.phase.max() < LIFT_OFF  # the next tick crosses lift-off
    assert out.command[H] == inp.command[H]
    ticks = 0
    while cap.active is not None:
        out = cap.input(inp, "stand", np.array([0.15, 0.01]), OMEGA, FEET, False)
        ticks += 1
    assert out is inp and ticks == int(np.ceil((1.0 - LIFT_OFF) / (cap.rate * 0.02)))


def test_disabled_capture_never_steps():
    cap = CaptureStep(CaptureParams(enabled=False), CFG.feet.sole, CFG.step_model, 0.02)
    inp = _stand_input()
    assert cap.input(inp, "stand", np.array([0.5, 0.0]), OMEGA, FEET, False) is inp


@pytest.mark.parametrize("deg", [0, 180])
def test_standing_push_front_and_back_is_caught_by_a_step(deg):
    """120 N × 0.1 s from the front or the back: without the capture step G1 fell from both."""
    u = np.array([np.cos(np.radians(deg)), np.sin(np.radians(deg)), 0.0])
    b = BenchRunner(CFG, build_world(CFG, timestep=0.005), ExpertParams())
    b.stand(25)
    b.r.push(120.0 * u, 0.1)
    b.stand(100)
    assert not b.r.fallen
    assert b.r.expert.capture.count >= 1
