"""The step model's rounded (elliptical) reach limit: a long step cannot also be a wide one."""

import numpy as np
import pytest

from strider_plan.footholds.filter import FilterParams
from strider_plan.planning.step_model import StepChecker, StepModel, reason_names, side_sign
from strider_plan.robots import load_robot_config

from .conftest import make_terrain

CFG = load_robot_config("g1")
MODEL = StepModel.from_robot(CFG)


@pytest.fixture(scope="module")
def checker():
    hm = make_terrain([], size=(4.0, 3.0), origin=(-1.0, -1.5), resolution=0.02).heightmap()
    return StepChecker(hm, FilterParams.from_robot(CFG), MODEL)


def _check(checker, dx, dy, side="left", yaw=0.0):
    """A swing of `side` to (dx, ±dy) in the frame of a stance foot at the origin, on flat ground."""
    sgn = side_sign(side)
    stance = np.array([0.0, -sgn * 0.12, 0.0, 0.0])
    frm = np.array([0.0, sgn * 0.12, 0.0, 0.0])
    return checker.check(stance, frm, sgn, np.array([dx]), np.array([stance[1] + sgn * dy]), np.array([yaw]))


def test_g1_uses_the_ellipse_and_keeps_its_stride():
    assert CFG.step_model.reach_shape == "ellipse" and MODEL.reach_shape == "ellipse"
    assert MODEL.max_forward == 0.40 and MODEL.lateral_max == 0.40


@pytest.mark.parametrize("side", ["left", "right"])
def test_diagonal_step_is_out_of_reach(checker, side):
    chk = _check(checker, 0.40, 0.40, side)
    assert not chk.accepted[0] and reason_names(int(chk.reasons[0])) == ["reach"]
    # The same diagonal step passes the box: only the rounding rejects it.
    box = StepChecker(checker.hm, checker.filter.params, StepModel.from_robot(CFG, reach_shape="box"))
    assert bool(_check(box, 0.40, 0.40, side).accepted[0])


@pytest.mark.parametrize("dx, dy", [(0.40, None), (0.0, 0.40), (-0.15, None), (0.30, 0.30), (0.40, 0.16)])
def test_axes_of_the_ellipse_keep_full_reach(checker, dx, dy):
    chk = _check(checker, dx, MODEL.nominal_width if dy is None else dy)
    assert bool(chk.accepted[0]), reason_names(int(chk.reasons[0]))


@pytest.mark.parametrize("dx, dy", [(0.40, 0.30), (0.35, 0.36), (-0.15, 0.30)])
def test_corners_are_cut(checker, dx, dy):
    assert reason_names(int(_check(checker, dx, dy).reasons[0])) == ["reach"]


def test_clamp_lands_inside_and_on_the_boundary():
    rng = np.random.default_rng(0)
    for _ in range(200):
        rel = np.array([rng.uniform(-0.6, 0.8), rng.uniform(-0.6, 0.6), rng.uniform(-0.4, 0.4), rng.uniform(-1, 1)])
        for side in ("left", "right"):
            sgn = side_sign(side)
            c = MODEL.clamp(rel, sgn)
            assert MODEL.reach_ok(np.array(c[0]), np.array(sgn * c[1]), np.array(c[3]), np.array(c[2]))
            if MODEL.reach_ok(np.array(rel[0]), np.array(sgn * rel[1]), np.array(rel[3]), np.array(rel[2])):
                assert c == pytest.approx(rel)
    c = MODEL.clamp(np.array([0.40, 0.40, 0.0, 0.0]), 1.0)
    assert MODEL.ellipse_q(np.array(c[0]), np.array(c[1])) == pytest.approx(1.0)


def test_bad_reach_shape_is_refused():
    with pytest.raises(ValueError, match="reach_shape"):
        StepModel.from_robot(CFG, reach_shape="circle")
