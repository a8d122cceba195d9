"""Walking velocity tracking of the lower expert (Session 10): the lateral step law, the shaped
single-support ZMP and the walking integral term."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from strider_plan.experts.config import WALK_TRACKING, ExpertParams
from strider_plan.experts.dcm import DcmParams, DcmPlanner
from strider_plan.experts.geometry import FootState
from strider_plan.experts.swing import SwingParams, SwingPlanner
from strider_plan.robots import load_robot_config

CFG = load_robot_config("g1")


def test_walk_tracking_is_off_by_default():
    """The defaults are the expert before Session 10; ``WALK_TRACKING`` differs only in the walking fields."""
    d = ExpertParams()
    assert d.dcm.walk_zmp_inward == d.dcm.walk_zmp_roll == d.dcm.walk_dcm_integral == 0.0 and not d.swing.walk_lateral_carry
    assert replace(WALK_TRACKING.dcm, walk_zmp_inward=0.0, walk_zmp_roll=0.0, walk_dcm_integral=0.0) == d.dcm
    assert replace(WALK_TRACKING.swing, walk_lateral_carry=False) == d.swing


@pytest.mark.parametrize("vy", [0.05, 0.27, -0.27])
def test_lateral_walk_moves_vy_times_period_per_cycle(vy):
    """Two walking steps (outer, then inner) move the feet v_y × period sideways even where the
    inner step is held at ``lateral_min`` (the outer step makes up the rest)."""
    period = 0.8
    sp = SwingPlanner(WALK_TRACKING.swing, CFG.step_model, 0.02, 0.18)
    v = np.array([0.0, vy, 0.0])
    lead, trail = ("left", "right") if vy > 0 else ("right", "left")
    f_trail = FootState(np.zeros(3), 0.0)
    f_lead = sp.walk_target(lead, f_trail, v, 0.5 * period)
    f_trail2 = sp.walk_target(trail, f_lead, v, 0.5 * period)
    assert f_trail2.pos[1] - f_trail.pos[1] == pytest.approx(vy * period)
    gap = abs(f_lead.pos[1] - f_trail2.pos[1])
    assert CFG.step_model.lateral_min - 1e-9 <= gap <= CFG.step_model.lateral_max + 1e-9
    # without the carry the inner step's clip loses part of a fast lateral walk
    old = SwingPlanner(SwingParams(), CFG.step_model, 0.02, 0.18)  # the default: no carry
    lost = old.walk_target(trail, old.walk_target(lead, f_trail, v, 0.5 * period), v, 0.5 * period).pos[1]
    if abs(vy) * 0.5 * period > SwingParams().stance_width - CFG.step_model.lateral_min:
        assert abs(lost) < abs(vy) * period - 0.01


def test_single_support_zmp_shape():
    """Walking: the single-support ZMP lies ``walk_zmp_inward`` inside the sole centre and travels
    heel to toe by roll × v_x × swing time (at most ``walk_zmp_roll_max``); step mode: the centre."""
    p = WALK_TRACKING.dcm
    dcm = DcmPlanner(p, None, None, CFG.feet.sole, CFG.step_model)
    f = FootState(np.array([1.0, 0.1, 0.0]), 0.0)
    c = dcm.foot_centre(f)
    a, b = dcm.ss_points("left", f, None, 0.32)
    assert np.allclose(a, c) and np.allclose(b, c)
    a, b = dcm.ss_points("left", f, np.array([0.2, 0.0, 0.0]), 0.32)
    assert a[1] == pytest.approx(c[1] - p.walk_zmp_inward) and b[1] == pytest.approx(a[1])
    assert b[0] - a[0] == pytest.approx(p.walk_zmp_roll * 0.2 * 0.32)
    assert 0.5 * (a[0] + b[0]) == pytest.approx(c[0])
    a, b = dcm.ss_points("right", FootState(np.array([1.0, -0.1, 0.0]), 0.0), np.array([0.6, 0.0, 0.0]), 0.32)
    assert a[1] == pytest.approx(-0.1 + p.walk_zmp_inward)  # inward is +y for the right foot
    assert b[0] - a[0] == pytest.approx(p.walk_zmp_roll_max)
    # the shaped ZMP stays on the sole, inside the ankle's CoP margin
    sole = CFG.feet.sole
    assert p.zmp_forward + 0.5 * p.walk_zmp_roll_max <= sole.l_f - p.cop_margin
    assert p.zmp_forward - 0.5 * p.walk_zmp_roll_max >= -sole.l_r + p.cop_margin


def test_prediction_with_a_moving_zmp_reference():
    """Without ankle clipping the DCM error's dynamics do not depend on the ZMP reference's motion
    (p_cmd − p_ref = (1 + k/ω) e): a moving reference predicts the touch-down error of a still one,
    up to the sub-steps' held CoP (< 0.1 mm); a zero rate is the still prediction exactly."""
    p = DcmParams()
    dcm = DcmPlanner(p, None, None, CFG.feet.sole, CFG.step_model)
    st = FootState(np.array([0.0, 0.0, 0.0]), 0.0)
    omega, t_rem = 3.7, 0.2
    xi_ref = np.array([0.06, 0.02])
    p_ref = np.array([0.02, 0.0])
    e0 = np.array([0.004, -0.003])
    still = dcm.predict_dcm_error(xi_ref + e0, xi_ref, p_ref, st, omega, t_rem)
    moving = dcm.predict_dcm_error(xi_ref + e0, xi_ref, p_ref, st, omega, t_rem, np.array([0.3, 0.0]))
    assert np.allclose(moving, still, atol=1e-4)
    assert np.array_equal(still, dcm.predict_dcm_error(xi_ref + e0, xi_ref, p_ref, st, omega, t_rem, np.zeros(2), np.zeros(2)))
    # the integral term's CoP offset is part of the ankle law: a CoP further ahead holds ξ back
    biased = dcm.predict_dcm_error(xi_ref + e0, xi_ref, p_ref, st, omega, t_rem, None, np.array([0.01, 0.0]))
    assert biased[0] < still[0] and biased[1] == pytest.approx(still[1])


def test_walking_integral_term():
    """k_i ∫(ξ − ξ_ref)·u dt · u while walking (u the heading: the lateral error is not integrated),
    clipped to its largest size, reset in any other mode."""
    p = WALK_TRACKING.dcm
    dcm = DcmPlanner(p, None, None, CFG.feet.sole, CFG.step_model)
    e = np.array([0.01, 0.02])
    heading = np.pi / 2  # facing +y: only e_y is forward
    out = dcm.integral_term("walk", e, 0.02, heading)
    assert out == pytest.approx(np.array([0.0, p.walk_dcm_integral * e[1] * 0.02]), abs=1e-12)
    for _ in range(2000):
        out = dcm.integral_term("walk", e, 0.02, heading)
    assert np.linalg.norm(out) == pytest.approx(p.walk_dcm_integral_max)
    assert np.allclose(dcm.integral_term("step", e, 0.02, heading), 0.0)
    assert np.allclose(dcm.integral_term("walk", e, 0.02, 0.0), [p.walk_dcm_integral * e[0] * 0.02, 0.0])
