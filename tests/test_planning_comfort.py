"""Steps a humanoid walks comfortably: forward reach shrinking with the rise, a comfort cost on
long steps, yaw only where needed, and the 0.14 m gaps still crossed in one straight step."""

from pathlib import Path

import numpy as np
import pytest

from strider_plan.commands.footsteps import clamp_step
from strider_plan.footholds.filter import FilterParams
from strider_plan.planning import FootstepPlanner, PlannerParams
from strider_plan.planning.plan import StanceRelative
from strider_plan.planning.search import SearchParams
from strider_plan.planning.step_model import StepChecker, StepModel, reason_names, side_sign
from strider_plan.robots import load_robot_config
from strider_plan.viz.session import reach_details

from .conftest import make_terrain
from .test_planning import recheck

CFG = load_robot_config("g1")
MODEL = StepModel.from_robot(CFG)
FPARAMS = FilterParams.from_robot(CFG)
TL = 20.0  # generous: tests never depend on timing


def _planner(features, planner="rrtconnect", **search):
    hm = make_terrain(features, size=(5.0, 3.0), origin=(-1.0, -1.5), resolution=0.02).heightmap()
    return FootstepPlanner(hm, FPARAMS, MODEL, PlannerParams(planner=planner, time_limit=TL, search=SearchParams(**search)))


def test_g1_rise_and_comfort_are_configured():
    s = CFG.step_model
    assert MODEL.forward_at_max_rise == s.forward_at_max_rise == 0.28 and MODEL.comfort_forward == s.comfort_forward == 0.30
    assert MODEL.forward_limit(0.0) == pytest.approx(MODEL.max_forward)
    assert MODEL.forward_limit(MODEL.step_up) == pytest.approx(0.28) and MODEL.forward_limit(-MODEL.step_down) == pytest.approx(0.28)
    assert MODEL.forward_limit(0.12) == pytest.approx(0.40 - 0.12 * 0.12 / 0.25)  # linear in |dz|


def test_bad_rise_limit_is_refused():
    with pytest.raises(ValueError, match="forward_at_max_rise"):
        StepModel.from_robot(CFG, forward_at_max_rise=0.5)


@pytest.fixture(scope="module")
def box_checker():
    """A 0.12 m box whose front face is at x = 0.20: targets beyond it stand 0.12 m up."""
    hm = make_terrain([{"type": "box", "center": [1.2, 0.0], "size": [2.0, 3.0], "height": 0.12}], size=(4.0, 3.0), origin=(-1.0, -1.5), resolution=0.02).heightmap()
    return StepChecker(hm, FPARAMS, MODEL)


@pytest.mark.parametrize("side", ["left", "right"])
def test_long_and_high_step_up_is_reach(box_checker, side):
    sgn = side_sign(side)
    stance = np.array([0.0, -sgn * 0.12, 0.0, 0.0])
    frm = np.array([-0.30, sgn * 0.12, 0.0, 0.0])
    y = stance[1] + sgn * MODEL.nominal_width
    # 0.365 m up 0.12 m (what the box-reach planner chained on stairs_box): out of reach ...
    chk = box_checker.check(stance, frm, sgn, np.array([0.365]), np.array([y]), np.array([0.0]))
    assert chk.dz[0] == pytest.approx(0.12) and reason_names(int(chk.reasons[0])) == ["reach"]
    # ... while a shorter step up from beside the stance foot is fine (from 0.30 m behind it, the
    # 0.63 m high swing is out of reach by max_high_stride: test_high_swing_travel_is_reach) ...
    beside = np.array([0.0, sgn * 0.12, 0.0, 0.0])
    assert bool(box_checker.check(stance, beside, sgn, np.array([0.33]), np.array([y]), np.array([0.0])).accepted[0])
    # ... and so is the same length on the level.
    flat = np.array([0.0, -sgn * 0.12, 0.12, 0.0])  # a stance foot on the box: 0.365 ahead is level
    assert bool(box_checker.check(flat + [0.3, 0, 0, 0], flat + [0.0, 2 * sgn * 0.12, 0, 0], sgn, np.array([0.665]), np.array([y]), np.array([0.0])).accepted[0])


def test_clamp_step_is_the_planners_clamp():
    """The command generator's clamp lands where the planner's reach accepts (never `reach`)."""
    rng = np.random.default_rng(1)
    for _ in range(100):
        rel = np.array([rng.uniform(-0.5, 0.8), rng.uniform(-0.6, 0.6), rng.uniform(-0.4, 0.4), rng.uniform(-1, 1)])
        for side in ("left", "right"):
            sgn = side_sign(side)
            c = clamp_step(CFG, side, rel)
            assert c == pytest.approx(MODEL.clamp(rel, sgn))
            assert MODEL.reach_ok(np.array(c[0]), np.array(sgn * c[1]), np.array(c[3]), np.array(c[2]))
    c = clamp_step(CFG, "left", np.array([0.40, 0.237, 0.12, 0.0]))
    assert c[0] == pytest.approx(float(MODEL.forward_limit(0.12)))


def test_reach_details_words():
    up = reach_details(MODEL, StanceRelative(0.365, 0.237, 0.12, 0.0), "left")
    assert len(up) == 1 and "forward 0.365 >" in up[0] and "rise" in up[0]
    diag = reach_details(MODEL, StanceRelative(0.40, 0.40, 0.0, 0.0), "left")
    assert len(diag) == 1 and "rounded reach" in diag[0]
    assert reach_details(MODEL, StanceRelative(0.30, 0.237, 0.0, 0.0), "left") == []


@pytest.mark.parametrize("planner", ["rrtconnect", "astar"])
def test_flat_course_prefers_comfortable_steps(planner):
    pl = _planner([], planner)
    plan = pl.plan((0.0, 0.0, 0.0), (3.0, 0.0, 0.0))
    assert plan.status == "solved", plan.message
    recheck(pl, plan)
    dx = np.array([s.stance_relative.x for s in plan.steps])
    assert dx.max() <= MODEL.comfort_forward + 1e-9, dx
    assert all(abs(s.yaw) < 1e-9 for s in plan.steps)  # straight ahead: no yawed foothold
    # Without the comfort cost the same course is walked in maximal strides.
    greedy = _planner([], planner, w_long=0.0).plan((0.0, 0.0, 0.0), (3.0, 0.0, 0.0))
    assert greedy.status == "solved" and max(s.stance_relative.x for s in greedy.steps) > MODEL.comfort_forward + 0.05


@pytest.mark.parametrize("planner", ["rrtconnect", "astar"])
def test_gap_is_one_straight_long_step(planner):
    """scenarios/gap.yaml's 0.14 m gap: crossed by one step longer than comfortable, feet nearly straight."""
    pl = _planner([{"type": "gap", "center": [1.2, 0.0], "length": 0.14, "width": 3.2, "floor": -1.0}], planner)
    plan = pl.plan((0.0, 0.0, 0.0), (2.2, 0.0, 0.0))
    assert plan.status == "solved", plan.message
    recheck(pl, plan)
    assert all(s.z > -0.5 for s in plan.steps)  # nobody stepped into the gap
    first = next(s for s in plan.steps if s.x > 1.27)  # the first foot beyond the gap
    assert first.stance_relative.x > MODEL.comfort_forward  # the gap needs a long step ...
    long_steps = [s for s in plan.steps if s.stance_relative.x > MODEL.comfort_forward + 1e-9]
    assert len(long_steps) == 1, [round(s.stance_relative.x, 3) for s in plan.steps]  # ... one only
    # The feet may turn a little (a yawed stance foot reaches farther along x: see
    # SearchParams.w_yaw), never by max_yaw (stairs_box's landing once took 0.40 rad).
    assert all(abs(s.yaw) <= 0.5 * MODEL.max_yaw + 1e-9 for s in plan.steps), [round(s.yaw, 2) for s in plan.steps]


def test_stair_over_stair_swing_is_reach_and_stairs_are_step_to():
    """A swing from the floor over a stance foot on the first 0.12 m tread onto the second rises
    0.24 m > max_swing_rise: rejected with "reach"; the same target from the first tread is fine,
    and a planned flight of 0.12 m stairs puts each foot on every tread (high steps take
    `high_step_duration` when it is set)."""
    assert MODEL.max_swing_rise == CFG.step_model.max_swing_rise == 0.16
    stairs = [
        {"type": "stairs", "start": [0.5, 0.0], "yaw": 0.0, "width": 3.0, "steps": 3, "tread": 0.30, "riser": 0.12},
        {"type": "box", "center": [2.2, 0.0], "size": [1.6, 3.0], "height": 0.36, "yaw": 0.0},
    ]
    hm = make_terrain(stairs, size=(5.0, 3.0), origin=(-1.0, -1.5), resolution=0.02).heightmap()
    chk = StepChecker(hm, FPARAMS, MODEL)
    stance = np.array([0.65, -0.12, 0.12, 0.0])  # right foot on tread 1
    y = np.array([0.13])
    over = chk.check(stance, np.array([0.35, 0.12, 0.0, 0.0]), 1.0, np.array([0.95]), y, np.array([0.0]))
    assert reason_names(int(over.reasons[0])) == ["reach"] and over.dz[0] == pytest.approx(0.12)
    fine = chk.check(stance, np.array([0.65, 0.12, 0.12, 0.0]), 1.0, np.array([0.95]), y, np.array([0.0]))
    assert fine.accepted[0]
    model = StepModel.from_robot(CFG, high_step_duration=1.4)  # off in g1.yaml: see its comment
    planner = FootstepPlanner(hm, FPARAMS, model, PlannerParams(time_limit=TL))
    plan = planner.plan((0.0, 0.0, 0.0), (2.2, 0.0, 0.0))
    assert plan.status == "solved"
    recheck(planner, plan)
    z = {"left": 0.0, "right": 0.0}
    for s in plan.steps:
        rise = s.z - z[s.side]
        assert abs(rise) <= model.max_swing_rise + 1e-9
        assert s.duration == pytest.approx(1.4 if abs(rise) >= model.high_step_rise else model.step_duration)
        z[s.side] = s.z
    for side in ("left", "right"):  # step-to: each foot on every tread
        assert {0.12, 0.24, 0.36} <= {round(s.z, 2) for s in plan.steps if s.side == side}


@pytest.mark.parametrize("side", ["left", "right"])
def test_high_swing_travel_is_reach(box_checker, side):
    """A swing rising high_step_rise or more travels at most max_high_stride (stairs go step-to);
    the same travel on the level is fine."""
    assert MODEL.max_high_stride is not None and MODEL.high_step_rise <= 0.12
    sgn = side_sign(side)
    stance = np.array([0.45, -sgn * 0.12, 0.12, 0.0])  # stance foot on the 0.12 m box (face at x = 0.20)
    frm = np.array([0.05, sgn * 0.12, 0.0, 0.0])  # swing foot on the floor, toe short of the face
    y = stance[1] + sgn * MODEL.nominal_width
    chk = box_checker.check(stance, frm, sgn, np.array([0.75]), np.array([y]), np.array([0.0]))
    assert chk.dz[0] == pytest.approx(0.0) and reason_names(int(chk.reasons[0])) == ["reach"]  # 0.70 m, +0.12 m
    assert bool(box_checker.check(stance, frm, sgn, np.array([0.45]), np.array([y]), np.array([0.0])).accepted[0])  # step-to: 0.40 m
    level, frm_level = np.array([-0.40, -sgn * 0.12, 0.0, 0.0]), np.array([-0.80, sgn * 0.12, 0.0, 0.0])
    assert bool(box_checker.check(level, frm_level, sgn, np.array([-0.10]), np.array([y]), np.array([0.0])).accepted[0])  # 0.70 m level


@pytest.mark.parametrize("planner", ["rrtconnect", "astar"])
def test_long_step_down_is_reach_and_stairs_down_start_at_the_edge(planner):
    """A swing dropping high_step_rise or more travels at most max_down_stride (the heel of a long
    step down passes the edge low): from 0.20 m behind a 0.12 m edge onto the tread below is "reach",
    the same swing from the edge is fine, and a flight of stairs down is descended step-to with
    every step down starting at its edge (stairs_up_down's first step down caught the nosing)."""
    assert MODEL.max_down_stride == CFG.step_model.max_down_stride == 0.35 and MODEL.max_high_stride == 0.45
    down = [
        {"type": "box", "center": [-0.5, 0.0], "size": [1.0, 3.0], "height": 0.36, "yaw": 0.0},  # platform, edge x = 0.0
        {"type": "stairs", "start": [0.9, 0.0], "yaw": np.pi, "width": 3.0, "steps": 3, "tread": 0.30, "riser": 0.12},  # tops 0.36 / 0.24 / 0.12
    ]
    hm = make_terrain(down, size=(5.0, 3.0), origin=(-1.0, -1.5), resolution=0.02).heightmap()
    chk = StepChecker(hm, FPARAMS, MODEL)
    stance = np.array([0.15, -0.12, 0.36, 0.0])  # right foot on the top tread (x 0.0-0.3), toe 5 cm from its edge (x = 0.3)
    y = np.array([0.13])
    far = chk.check(stance, np.array([0.0, 0.12, 0.36, 0.0]), 1.0, np.array([0.42]), y, np.array([0.0]))  # 0.42 m, -0.12 m
    assert far.dz[0] == pytest.approx(-0.12) and reason_names(int(far.reasons[0])) == ["reach"]
    near = chk.check(stance, np.array([0.15, 0.12, 0.36, 0.0]), 1.0, np.array([0.42]), y, np.array([0.0]))  # 0.27 m
    assert near.accepted[0]
    up = StepChecker(hm, FPARAMS, StepModel.from_robot(CFG, max_down_stride=0.45))  # the stride limit alone rejected it
    assert up.check(stance, np.array([0.0, 0.12, 0.36, 0.0]), 1.0, np.array([0.42]), y, np.array([0.0])).accepted[0]
    from strider_plan.scenario import load_scenario

    scen = load_scenario(Path(__file__).resolve().parents[1] / "scenarios" / "stairs_up_down.yaml")
    pl = FootstepPlanner.from_scenario(scen, PlannerParams(planner=planner, time_limit=TL))
    plan = pl.plan(scen.start, (3.8, 0.0, 0.0))
    assert plan.status == "solved", plan.message
    recheck(pl, plan)
    feet = {"left": plan.start.left, "right": plan.start.right}
    drops = 0
    for s in plan.steps:
        prev = feet[s.side]
        if prev.z - s.z >= MODEL.high_step_rise - 1e-9:
            drops += 1
            assert np.hypot(s.x - prev.x, s.y - prev.y) <= MODEL.max_down_stride + 1e-9
        feet[s.side] = s
    assert drops >= 3


def test_a_sole_inside_a_riser_is_a_sole_collision():
    """The conservative lookup's edge minimum reads a riser's foot cell as the lower tread, so the
    filter accepts a foot whose heel is 5 mm inside the riser; the step check rejects it with
    "sole_collision" (the exact map rises 0.12 m under the heel), and accepts it 2 cm further on,
    on a plain slope and on the upper tread."""
    hm = make_terrain([{"type": "box", "center": [-0.5, 0.0], "size": [1.0, 3.0], "height": 0.12, "yaw": 0.0}], size=(3.0, 3.0), origin=(-1.0, -1.5), resolution=0.02).heightmap()
    chk = StepChecker(hm, FPARAMS, MODEL)
    sole = CFG.feet.sole
    stance = np.array([0.10, -0.12, 0.0, 0.0])
    frm = np.array([0.10, 0.12, 0.0, 0.0])
    x = np.array([sole.l_r - 0.005, sole.l_r + 0.015])  # heel 5 mm inside the riser (x < 0), then 15 mm clear of it
    assert chk.filter.evaluate(x, np.full(2, 0.13)).accepted.all()  # the filter alone takes both
    res = chk.check(stance, frm, 1.0, x, np.full(2, 0.13), np.zeros(2))
    assert reason_names(int(res.reasons[0])) == ["sole_collision"] and res.accepted[1]
    top = np.array([-0.3, -0.12, 0.12, 0.0])
    assert chk.check(top, np.array([-0.3, 0.12, 0.12, 0.0]), 1.0, np.array([-0.2]), np.array([0.13]), np.zeros(1)).accepted[0]  # on top of the box
    slope = make_terrain([{"type": "slope", "start": [-0.5, 0.0], "length": 2.0, "width": 3.0, "angle_deg": 15, "yaw": 0.0}], size=(3.0, 3.0), origin=(-1.0, -1.5), resolution=0.02).heightmap()
    assert StepChecker(slope, FPARAMS, MODEL).sole_clear(np.array([0.5]), np.array([0.13]), np.zeros(1)).all()
