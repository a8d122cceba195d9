"""Footstep planning round walls and out of dead ends, from any start stance: the cost-to-go
field, the body path's clearance, the walled-off certificate, turning on the spot, the best
partial plan on a time-out, and the bench suite's new courses."""

import re

import numpy as np
import pytest

from strider_plan.footholds.filter import FilterParams
from strider_plan.planning import FootstepPlanner, PlannerParams, verify_plan
from strider_plan.planning.ompl_body import seed_ompl
from strider_plan.planning.plan import Stance
from strider_plan.planning.search import SearchParams, _Inflation
from strider_plan.planning.step_model import StepModel
from strider_plan.planning.terrain_model import TerrainModelParams
from strider_plan.robots import load_robot_config

from .conftest import make_terrain
from .test_planning import ends_at, recheck

CFG = load_robot_config("g1")
MODEL = StepModel.from_robot(CFG)
FPARAMS = FilterParams.from_robot(CFG)
TL = 20.0  # generous: tests never depend on timing

#: A 0.8 m wall across the map but a 0.6 m passage at y > 0.9 and a 0.10 m platform at y < -1.1.
WALL = [
    {"type": "box", "center": [1.5, -0.1], "size": [0.2, 2.0], "height": 0.8},
    {"type": "box", "center": [1.5, -1.3], "size": [0.2, 0.4], "height": 0.10},
]
#: A U of walls round the start, open behind it.
U_BACK = [
    {"type": "box", "center": [0.75, 0.0], "size": [0.16, 1.16], "height": 0.8},
    {"type": "box", "center": [-0.05, 0.5], "size": [1.76, 0.16], "height": 0.8},
    {"type": "box", "center": [-0.05, -0.5], "size": [1.76, 0.16], "height": 0.8},
]
#: The same U closed behind as well.
BOXED = U_BACK + [{"type": "box", "center": [-0.85, 0.0], "size": [0.16, 1.16], "height": 0.8}]


def planner_for(features, size=(5.5, 3.0), origin=(-2.0, -1.5), **params):
    hm = make_terrain(features, size=size, origin=origin, resolution=0.02).heightmap()
    return FootstepPlanner(hm, FPARAMS, MODEL, PlannerParams(time_limit=TL, clock="cpu", **params))


def inside_wall(pl, plan) -> bool:
    return any(st.z > 0.2 for st in plan.steps)


def test_cost_to_go_goes_round_the_wall_and_not_round_a_gap():
    pl = planner_for(WALL)
    goal = pl.stance_at((3.0, 0.0, 0.0))
    field = pl.terrain.goal_field([(f.x, f.y, f.z) for f in (goal.left, goal.right)])
    d, way = field.lookup(np.array([0.0]), np.array([0.0]))
    assert d[0] > 3.0 * 1.1  # round the wall's end (the straight line is 3 m)
    assert 0.2 < way[0] < 1.2  # and it starts toward the passage (+y)
    assert field.obstacle.any()
    gap = planner_for([{"type": "gap", "center": [1.5, 0.0], "length": 0.1, "width": 3.2, "floor": -1.0}])
    g2 = gap.stance_at((3.0, 0.0, 0.0))
    f2 = gap.terrain.goal_field([(f.x, f.y, f.z) for f in (g2.left, g2.right)])
    assert not f2.obstacle.any()  # a gap is stepped over, not walked round
    d2, _ = f2.lookup(np.array([0.0]), np.array([0.0]))
    assert d2[0] < 3.0 * 1.06


@pytest.mark.parametrize("planner", ["rrtconnect", "astar"])
def test_wall_is_walked_round(planner):
    pl = planner_for(WALL, planner=planner)
    plan = pl.plan((0.0, 0.0, 0.0), (3.0, 0.0, 0.0))
    assert plan.status == "solved", plan.message
    recheck(pl, plan)
    ends_at(pl, plan, (3.0, 0.0, 0.0))
    assert not inside_wall(pl, plan)


def test_body_path_keeps_its_clearance_from_the_wall():
    pl = planner_for(WALL)
    plan = pl.plan((0.0, 0.0, 0.0), (3.0, 0.0, 0.0))
    assert plan.status == "solved" and pl.body_paths, plan.message
    xy = pl.body_paths[0].xy
    goal = pl.stance_at((3.0, 0.0, 0.0))
    field = pl.terrain.goal_field([(f.x, f.y, f.z) for f in (goal.left, goal.right)])
    ox, oy = field.walk.cell_centres()
    pts = np.stack([ox[field.obstacle], oy[field.obstacle]], axis=1)
    gap = np.min(np.hypot(xy[:, None, 0] - pts[None, :, 0], xy[:, None, 1] - pts[None, :, 1]), axis=1)
    need = 0.5 * MODEL.nominal_width + pl.terrain.params.body_clearance
    assert gap.min() >= need - field.walk.res  # cell centres: within a cell of the clearance


@pytest.mark.parametrize("planner", ["rrtconnect", "astar"])
def test_dead_end_turns_round_and_walks_out(planner):
    pl = planner_for(U_BACK, planner=planner)
    plan = pl.plan((0.0, 0.0, 0.0), (2.2, 0.0, 0.0))
    assert plan.status == "solved", plan.message
    recheck(pl, plan)
    ends_at(pl, plan, (2.2, 0.0, 0.0))
    assert "turning on the spot" in plan.message
    assert min(st.x for st in plan.steps) < -0.9  # out of the U's open end
    assert not inside_wall(pl, plan)


@pytest.mark.parametrize("planner", ["rrtconnect", "astar"])
def test_walled_in_start_is_no_plan_at_once(planner):
    pl = planner_for(BOXED, planner=planner)
    plan = pl.plan((0.0, 0.0, 0.0), (2.2, 0.0, 0.0))
    assert plan.status == "no_plan" and "walls" in plan.message, plan.message
    assert not plan.steps


def _expansions(plan) -> int:
    return sum(int(n) for n in re.findall(r"\((\d+) expansions", plan.message))


@pytest.mark.parametrize("planner", ["rrtconnect", "astar"])
def test_plateaus_raise_the_weight_out_of_a_dead_end(planner):
    """Turning round out of the U floods a search of fixed weight node by node (the hairpin
    round the wall's end, tight with the body path 0.06 m off the wall's clearance); once a
    plateau has lasted `SearchParams.plateau` expansions the weight grows, and the same plan
    needs a fraction of the expansions, no more steps."""
    plans = {}
    for plateau in (0, SearchParams().plateau):
        seed_ompl(3)
        pl = planner_for(U_BACK, planner=planner, search=SearchParams(plateau=plateau), terrain=TerrainModelParams(body_clearance=0.06))
        plans[plateau] = pl.plan((0.0, 0.0, 0.0), (2.2, 0.0, 0.0))
        assert plans[plateau].status == "solved", plans[plateau].message
        recheck(pl, plans[plateau])
    fixed, grown = plans.values()
    assert "after plateaus" in grown.message and "after plateaus" not in fixed.message
    assert 3 * _expansions(grown) < _expansions(fixed)
    assert len(grown.steps) <= len(fixed.steps)


def test_inflation_leaves_the_heuristic_alone_until_a_plateau():
    calls = []

    def h(side, cand, other):
        calls.append(side)
        return np.array([1.0, 2.0]), np.zeros(2)

    inf = _Inflation(h, SearchParams(plateau=5, plateau_growth=2.0, plateau_max=4.0))
    assert inf("left", None, None)[0].tolist() == [1.0, 2.0]
    assert not inf.grow_if_stalled(4) and inf.factor == 1.0
    assert inf.grow_if_stalled(5) and inf.factor == 2.0
    assert inf("left", None, None)[0].tolist() == [2.0, 4.0]
    assert inf.grow_if_stalled(5) and inf.factor == 4.0
    assert not inf.grow_if_stalled(100) and inf.factor == 4.0  # capped at plateau_max
    assert not _Inflation(h, SearchParams(plateau=0)).grow_if_stalled(10**6)


def _jittered(pl, kind):
    st = pl.stance_at((0.0, 0.0, 0.0))
    moves = {
        "yawed": ((0.0, 0.0, 0.4), (0.0, 0.0, -0.35)),
        "close": ((0.0, -0.045, 0.0), (0.0, 0.045, 0.0)),
        "wide": ((0.03, 0.07, 0.1), (0.0, -0.07, 0.0)),
        "edge": ((0.08, 0.0, 0.0), (0.0, 0.0, 0.0)),
    }[kind]
    return Stance(*(pl.foot_at(f.x + dx, f.y + dy, f.yaw + dyaw) for f, (dx, dy, dyaw) in zip((st.left, st.right), moves, strict=True)))


@pytest.mark.parametrize("kind", ["yawed", "close", "wide", "edge"])
@pytest.mark.parametrize("planner", ["rrtconnect", "astar"])
def test_any_start_stance(kind, planner):
    """Feet yawed, too close, too wide or one toe over a gap's edge: the plan corrects them."""
    gap = [{"type": "gap", "center": [0.19, 0.0], "length": 0.1, "width": 3.2, "floor": -1.0}]
    pl = planner_for(gap, planner=planner)
    start = _jittered(pl, kind)
    plan = pl.plan(start, (2.5, 0.0, 0.0))
    assert plan.status == "solved", plan.message
    recheck(pl, plan)
    ends_at(pl, plan, (2.5, 0.0, 0.0))


def test_timeout_returns_the_best_plan_so_far():
    pl = planner_for(WALL, planner="astar", search=SearchParams(max_expansions=8))
    plan = pl.plan((0.0, 0.0, 0.0), (3.0, 0.0, 0.0))
    assert plan.status == "timeout", plan.message
    assert plan.steps and verify_plan(plan, pl.checker) == []
    assert "best partial plan" in plan.message


def test_anytime_improvement_keeps_a_valid_plan():
    pl = planner_for(WALL, planner="astar", improve=2.0)
    plan = pl.plan((0.0, 0.0, 0.0), (3.0, 0.0, 0.0))
    assert plan.status == "solved", plan.message
    recheck(pl, plan)
    base = planner_for(WALL, planner="astar").plan((0.0, 0.0, 0.0), (3.0, 0.0, 0.0))
    assert len(plan.steps) <= len(base.steps)


def test_suite_has_walls_dead_ends_mazes_and_noisy_twins():
    from strider_plan.bench.plan_suite import generate_suite, start_stance
    from strider_plan.scenario import parse_scenario

    suite = generate_suite("default", 0)
    cats = {p.category for p in suite}
    for c in ("wall", "wall_closed", "dead_end", "dead_end_closed", "walled_corridor", "walled_corridor_closed", "maze", "maze_closed", "edge_start", "noisy_start"):
        assert c in cats
    twins = [p for p in suite if p.twin_of]
    names = {p.name: p for p in suite}
    assert twins and all(names[t.twin_of].solvable == t.solvable and names[t.twin_of].scenario == t.scenario for t in twins)
    t = twins[0]
    pl = FootstepPlanner.from_scenario(parse_scenario(t.scenario))
    st, nominal = start_stance(pl, t), start_stance(pl, names[t.twin_of])
    assert (st.left.x, st.left.y, st.left.yaw) != (nominal.left.x, nominal.left.y, nominal.left.yaw) or (st.right.x, st.right.y, st.right.yaw) != (nominal.right.x, nominal.right.y, nominal.right.yaw)
