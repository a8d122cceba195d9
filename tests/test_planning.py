"""Footstep planner: terrain cases, replanning, explicit footholds, result contract, CLI.

Every plan is re-checked step by step here with the foothold filter and the step model directly
(not only through the planner's own checker).
"""

import json

import numpy as np
import pytest

from strider_plan.cli import main as cli_main
from strider_plan.footholds.filter import FilterParams, FootholdFilter
from strider_plan.frames import relative_yaw, world_to_frame_xy
from strider_plan.planning import FootstepPlanner, PlannerParams, Waypoint, final_stance, verify_plan
from strider_plan.planning.plan import FootPose, FootstepPlan, Stance
from strider_plan.planning.step_model import REASON_SWING, StepModel, side_sign
from strider_plan.planning.swing import SWING_SAMPLES, swing_min_clearance
from strider_plan.robots import load_robot_config

from .conftest import G1_SOLE, SCENARIOS, make_terrain

CFG = load_robot_config("g1")
MODEL = StepModel.from_robot(CFG)
FPARAMS = FilterParams.from_robot(CFG)
TL = 20.0  # generous: tests never depend on timing


def planner_for(features, size=(5.0, 3.0), origin=(-1.0, -1.5), planner="rrtconnect"):
    hm = make_terrain(features, size=size, origin=origin, resolution=0.02).heightmap()
    return FootstepPlanner(hm, FPARAMS, MODEL, PlannerParams(planner=planner, time_limit=TL))


def recheck(pl: FootstepPlanner, plan: FootstepPlan) -> None:
    """Every step: accepted by the filter against its stance foot, inside the step model, swing clear."""
    assert verify_plan(plan, pl.checker) == []
    filt = FootholdFilter(pl.hm, FPARAMS)
    feet = {"left": plan.start.left, "right": plan.start.right}
    for st in plan.steps:
        stance = feet["right" if st.side == "left" else "left"]
        prev = feet[st.side]
        res = filt.evaluate(st.x, st.y, relative_yaw(st.yaw, stance.yaw), stance.yaw, stance.z)
        assert bool(res.accepted), (st, res.reason_names())
        rel = world_to_frame_xy(np.array([st.x, st.y]), np.array([stance.x, stance.y]), stance.yaw)
        assert np.allclose(rel, [st.stance_relative.x, st.stance_relative.y], atol=1e-9)
        assert st.stance_relative.z == pytest.approx(st.z - stance.z)
        assert MODEL.reach_ok(np.array(rel[0]), np.array(side_sign(st.side) * rel[1]), np.array(relative_yaw(st.yaw, stance.yaw)), np.array(st.z - stance.z))
        assert st.swing_height >= MODEL.swing_clearance and st.swing_height <= MODEL.max_swing_height
        a, b = np.array([prev.x, prev.y, prev.z, prev.yaw]), np.array([st.x, st.y, st.z, st.yaw])
        # At the planner's swing samples the sole clears every obstacle by the margin; on a 4x
        # denser re-sampling it still never touches the map.
        assert swing_min_clearance(pl.hm, a, b, G1_SOLE, st.swing_height, MODEL.swing_margin, samples=SWING_SAMPLES)[0] >= -1e-9
        assert swing_min_clearance(pl.hm, a, b, G1_SOLE, st.swing_height, 0.0)[0] >= -1e-9, st
        feet[st.side] = st.pose


def ends_at(pl: FootstepPlanner, plan: FootstepPlan, goal) -> None:
    want = pl.stance_at(goal)
    got = final_stance(plan)
    for side in ("left", "right"):
        a, b = got.foot(side), want.foot(side)
        assert (a.x, a.y, a.yaw) == pytest.approx((b.x, b.y, b.yaw), abs=1e-9)


STAIRS_UP = [
    {"type": "stairs", "start": [1.0, 0.0], "width": 1.6, "steps": 3, "tread": 0.32, "riser": 0.10},
    {"type": "box", "center": [1.96 + 0.8, 0.0], "size": [1.6, 1.6], "height": 0.30},
]  # landing


@pytest.mark.parametrize("planner", ["rrtconnect", "astar"])
def test_stairs_up(planner):
    pl = planner_for(STAIRS_UP, planner=planner)
    plan = pl.plan((0.0, 0.0, 0.0), (3.0, 0.0, 0.0))
    assert plan.status == "solved", plan.message
    recheck(pl, plan)
    ends_at(pl, plan, (3.0, 0.0, 0.0))
    assert plan.steps[-1].z == pytest.approx(0.30, abs=1e-6)
    assert any(0.05 < s.z < 0.25 for s in plan.steps)  # it used the stairs


def test_stairs_down():
    feats = [
        {"type": "box", "center": [0.0, 0.0], "size": [2.0, 3.2], "height": 0.36},
        {"type": "stairs", "start": [1.0 + 3 * 0.32, 0.0], "yaw": float(np.pi), "width": 3.2, "steps": 3, "tread": 0.32, "riser": 0.12},
    ]
    pl = planner_for(feats)
    plan = pl.plan((0.0, 0.0, 0.0), (3.0, 0.0, 0.0))
    assert plan.status == "solved", plan.message
    recheck(pl, plan)
    assert plan.start.left.z == pytest.approx(0.36) and plan.steps[-1].z == pytest.approx(0.0)
    assert all(s.stance_relative.z >= -MODEL.step_down for s in plan.steps)


def test_yawed_stairs():
    yaw = 0.35
    c, s = np.cos(yaw), np.sin(yaw)
    feats = [
        {"type": "stairs", "start": [1.0, 0.0], "yaw": yaw, "width": 1.6, "steps": 3, "tread": 0.32, "riser": 0.10},
        {"type": "box", "center": [1.0 + 1.56 * c, 1.56 * s], "size": [1.2, 1.6], "height": 0.30, "yaw": yaw},
    ]
    pl = planner_for(feats)
    goal = (1.0 + 1.6 * c, 1.6 * s, yaw)
    plan = pl.plan((0.0, 0.0, 0.0), goal)
    assert plan.status == "solved", plan.message
    recheck(pl, plan)
    ends_at(pl, plan, goal)
    assert plan.steps[-1].z == pytest.approx(0.30, abs=1e-6)


def test_gap_crossable_and_not():
    narrow = planner_for([{"type": "gap", "center": [1.5, 0.0], "length": 0.10, "width": 3.2, "floor": -1.0}])
    plan = narrow.plan((0.0, 0.0, 0.0), (3.0, 0.0, 0.0))
    assert plan.status == "solved", plan.message
    recheck(narrow, plan)
    assert all(s.z > -0.5 for s in plan.steps)  # nobody stepped into the gap
    wide = planner_for([{"type": "gap", "center": [1.5, 0.0], "length": 0.9, "width": 3.2, "floor": -1.0}])
    for name in ("rrtconnect", "astar"):
        p = wide.plan((0.0, 0.0, 0.0), (3.0, 0.0, 0.0), planner=name)
        assert p.status == "no_plan" and p.steps == []
        assert "C3" in p.message  # the gap's floor is flat: only C3 keeps the feet out of it


def test_cliff_is_c3():
    pl = planner_for([{"type": "box", "center": [2.6, 0.0], "size": [2.4, 3.2], "height": 0.40}])
    plan = pl.plan((0.0, 0.0, 0.0), (3.0, 0.0, 0.0))
    assert plan.status == "no_plan"
    assert "C3" in plan.message
    # The ledge top is steppable in shape: a foothold there fails only C3 from the ground.
    r = pl.checker.filter.evaluate(2.0, 0.0, 0.0, 0.0, 0.0)
    assert bool(r.c1) and not bool(r.c3)


def test_narrow_corridor():
    w = 0.5
    feats = [{"type": "gap", "center": [1.7, 0.0], "length": 2.2, "width": 3.2, "floor": -1.0}, {"type": "box", "center": [1.7, 0.0], "size": [2.3, w], "height": 0.0}]
    pl = planner_for(feats)
    plan = pl.plan((0.0, 0.0, 0.0), (3.3, 0.0, 0.0))
    assert plan.status == "solved", plan.message
    recheck(pl, plan)
    on_walkway = [s for s in plan.steps if 0.6 < s.x < 2.8]
    assert on_walkway and all(abs(s.y) < w / 2 for s in on_walkway)


def test_stepping_stones_scenario():
    from strider_plan.scenario import load_scenario

    scen = load_scenario(SCENARIOS / "stepping_stones.yaml")
    pl = FootstepPlanner.from_scenario(scen, PlannerParams(time_limit=TL))
    plan = pl.plan(scen.start, (3.6, 0.0, 0.0))
    assert plan.status == "solved", plan.message
    recheck(pl, plan)
    assert all(s.z >= 0.0 for s in plan.steps)  # stones or ground, never the pit floor
    assert sum(s.z > 0.0 for s in plan.steps) >= 6


def test_replan_from_mid_course():
    pl = planner_for(STAIRS_UP)
    plan = pl.plan((0.0, 0.0, 0.0), (3.0, 0.0, 0.0))
    assert plan.status == "solved"
    k = len(plan.steps) // 2
    mid = final_stance(FootstepPlan(plan.start, plan.steps[:k], "solved", 0.0))
    nxt = plan.steps[k].side
    again = pl.replan(mid, (3.0, 0.0, 0.0), next_side=nxt)
    assert again.status == "solved", again.message
    assert again.start == mid and again.steps[0].side == nxt
    recheck(pl, again)
    ends_at(pl, again, (3.0, 0.0, 0.0))
    # A measured stance off the plan (the robot landed 3 cm and 0.05 rad off, before the stairs) replans as well.
    early = final_stance(FootstepPlan(plan.start, plan.steps[:1], "solved", 0.0))
    f = early.foot(plan.steps[0].side)
    moved = f.__class__(f.x - 0.03, f.y + 0.02, f.z, f.yaw + 0.05)
    off = Stance(moved, early.right) if plan.steps[0].side == "left" else Stance(early.left, moved)
    p = pl.replan(off, (3.0, 0.0, 0.0))
    assert p.status == "solved", p.message
    recheck(pl, p)


def test_explicit_footholds_are_honoured():
    pl = planner_for([])
    wps = [Waypoint("left", 1.0, 0.25, 0.2), Waypoint("right", 1.6, -0.05, 0.0)]
    plan = pl.plan((0.0, 0.0, 0.0), (2.5, 0.0, 0.0), waypoints=wps)
    assert plan.status == "solved", plan.message
    recheck(pl, plan)
    hits = [i for w in wps for i, s in enumerate(plan.steps) if (s.side, s.x, s.y, s.yaw) == (w.side, w.x, w.y, w.yaw)]
    assert len(hits) == 2 and hits[0] < hits[1]
    ends_at(pl, plan, (2.5, 0.0, 0.0))


def test_swing_clears_step_edge():
    pl = planner_for([{"type": "box", "center": [1.5, 0.0], "size": [1.0, 3.2], "height": 0.12}])
    ck = pl.checker
    # A step from the ground up onto the box, toe 5 cm before the edge at x = 1.0.
    start, target = np.array([0.83, 0.12, 0.0, 0.0]), np.array([1.16, 0.12, 0.12, 0.0])
    h = ck.swing_heights(start, target[:1], target[1:2], target[2:3], target[3:])
    assert h[0] > MODEL.swing_clearance + 0.05  # raised well above the base clearance
    assert swing_min_clearance(pl.hm, start, target, G1_SOLE, h, MODEL.swing_margin, samples=SWING_SAMPLES)[0] >= -1e-9
    assert swing_min_clearance(pl.hm, start, target, G1_SOLE, h, 0.0)[0] >= -1e-9
    # The base clearance alone would drive the sole into the edge.
    assert swing_min_clearance(pl.hm, start, target, G1_SOLE, MODEL.swing_clearance, 0.0)[0] < 0
    plan = pl.plan((0.0, 0.0, 0.0), (1.8, 0.0, 0.0))
    assert plan.status == "solved"
    recheck(pl, plan)
    up = [s for s in plan.steps if s.stance_relative.z > 0.1 or (s.z > 0.1 and s.swing_height > MODEL.swing_clearance)]
    assert up and max(s.swing_height for s in plan.steps) > MODEL.swing_clearance


def test_swing_collision_is_its_own_reason():
    pl = planner_for([{"type": "box", "center": [1.0, 0.0], "size": [0.06, 3.2], "height": 0.45}])
    stance = np.array([0.85, -0.12, 0.0, 0.0])
    chk = pl.checker.check(stance, np.array([0.7, 0.12, 0.0, 0.0]), 1.0, np.array([1.15]), np.array([0.12]), np.array([0.0]))
    assert not chk.accepted[0] and chk.reasons[0] == REASON_SWING
    # No swing clears 0.45 m (the highest apex is 0.40 m): the wall across the map is certified.
    plan = pl.plan((0.0, 0.0, 0.0), (2.0, 0.0, 0.0), planner="astar", time_limit=3.0)
    assert plan.status == "no_plan" and "walls" in plan.message, plan.message


def test_bad_goal():
    pl = planner_for([{"type": "box", "center": [2.55, 0.0], "size": [1.2, 3.2], "height": 0.1}])
    p = pl.plan((0.0, 0.0, 0.0), (9.0, 0.0, 0.0))
    assert p.status == "no_plan" and "off the height map" in p.message
    p = pl.plan((0.0, 0.0, 0.0), (2.0, 0.0, 0.0))  # the soles would straddle the box edge at x = 1.95
    assert p.status == "no_plan" and "not steppable" in p.message


def test_plan_json_contract(tmp_path):
    pl = planner_for([])
    plan = pl.plan((0.0, 0.0, 0.0), (1.2, 0.0, 0.0))
    d = json.loads(json.dumps(plan.to_json()))
    assert {"status", "planning_time_s", "steps", "rejections", "start"} <= set(d)
    assert set(d["start"]) == {"left", "right"} and set(d["start"]["left"]) == {"x", "y", "z", "yaw"}
    assert set(d["steps"][0]) == {"side", "x", "y", "z", "yaw", "stance_relative", "swing_height", "duration"}
    assert set(d["rejections"]) >= {"c1", "c2", "c3", "reach", "swing_collision"}
    assert FootstepPlan.from_json(d) == plan


def test_cli_plan(tmp_path, capsys):
    out, png = tmp_path / "plan.json", tmp_path / "plan.png"
    # a generous wall-clock limit: the CLI's 2 s default times out on a loaded 2-core machine
    rc = cli_main(["plan", str(SCENARIOS / "stepping_stones.yaml"), "--json", str(out), "--png", str(png), "--time-limit", "30"])
    assert rc == 0
    d = json.loads(out.read_text())
    assert d["status"] == "solved" and d["steps"] and png.stat().st_size > 10_000
    rc = cli_main(["plan", str(SCENARIOS / "stepping_stones.yaml"), "--goal", "0.6", "0.0", "0.0"])  # soles across the pit's edge
    assert rc == 2 and "bad goal" in capsys.readouterr().err
    assert cli_main(["plan", str(SCENARIOS / "stepping_stones.yaml"), "--goal", "40", "0", "0"]) == 2


def test_scenario_explicit_steps():
    from strider_plan.planning.scenario_plan import plan_scenario
    from strider_plan.scenario import load_scenario, parse_scenario

    scen = parse_scenario(
        {
            "name": "t",
            "terrain": {"size": [4.0, 3.0], "origin": [-1.0, -1.5], "features": [{"type": "box", "center": [1.5, -0.3], "size": [0.4, 0.3], "height": 0.06}]},
            "tasks": [{"type": "walk", "to": [0.6, 0.0, 0.0]}, {"type": "footsteps", "steps": [{"side": "right", "xy": [1.45, -0.3], "yaw": 0.0}, {"side": "left", "xy": [1.6, 0.05], "yaw": 0.1}]}],
        }
    )
    pl = FootstepPlanner.from_scenario(scen, PlannerParams(time_limit=TL))
    plans, _ = plan_scenario(pl, scen)
    assert len(plans) == 1 and plans[0].status == "solved", plans[0].message
    recheck(pl, plans[0])
    assert plans[0].start == pl.stance_at((0.6, 0.0, 0.0))  # the walk task moved the stance
    assert [(s.side, s.x, s.y) for s in plans[0].steps[-2:]] == [("right", 1.45, -0.3), ("left", 1.6, 0.05)]
    assert plans[0].steps[-2].z == pytest.approx(0.06)
    # A pedal 0.20 m long is shorter than the inflated sole (0.216 m): the filter refuses it ...
    short = parse_scenario(
        {
            "name": "p",
            "terrain": {"size": [4.0, 3.0], "origin": [-1.0, -1.5], "features": [{"type": "box", "center": [1.0, -0.12], "size": [0.20, 0.16], "height": 0.04}]},
            "tasks": [{"type": "footsteps", "steps": [{"side": "right", "xy": [0.97, -0.12], "yaw": 0.0}]}],
        }
    )
    plans, _ = plan_scenario(FootstepPlanner.from_scenario(short, PlannerParams(time_limit=TL)), short)
    assert plans[0].status == "no_plan" and "not steppable" in plans[0].message
    # ... and trash_pedal's 0.30 m pedal takes the sole.
    tp = load_scenario(SCENARIOS / "trash_pedal.yaml")
    plans, _ = plan_scenario(FootstepPlanner.from_scenario(tp, PlannerParams(time_limit=TL)), tp)
    assert plans[0].status == "solved", plans[0].message
    recheck(FootstepPlanner.from_scenario(tp, PlannerParams(time_limit=TL)), plans[0])


def test_bench_job_and_summary():
    from strider_plan.bench.plan import run_problem, summarize
    from strider_plan.bench.plan_suite import generate_suite

    suite = generate_suite("default", 0)
    assert len(suite) >= 100 and sum(not p.solvable for p in suite) >= 10
    assert generate_suite("default", 0)[7] == suite[7]  # seeded
    picks = [p for p in generate_suite("smoke", 0) if p.category in ("gap_crossable", "gap_uncrossable")]
    results = [run_problem(p, ("rrtconnect", "astar"), 1, TL, 1) for p in picks]
    s = summarize(results, ("rrtconnect", "astar"))
    for m in s.values():
        assert m["success_rate"] == 1.0 and m["no_plan_correct_rate"] == 1.0 and m["valid_footholds_rate"] == 1.0
    assert all(r["cold_cpu_ms"] > 0 for r in results) and "cold_cpu_p50_ms" in s["rrtconnect"] and "cold_cpu_p50_ms" not in s["astar"]


def test_forgotten_queries_plan_the_same():
    """The bench times every plan as a new query (`TerrainModel.forget_queries`, OMPL seeded
    again): the same plan as the process's first."""
    from strider_plan.planning.ompl_body import seed_ompl

    pl = FootstepPlanner(
        make_terrain([{"type": "box", "center": [1.2, 0.6], "size": [0.3, 1.2], "height": 0.8}], size=(4.0, 3.0), origin=(-1.0, -1.5)).heightmap(),
        FPARAMS,
        MODEL,
        PlannerParams(time_limit=TL, clock="cpu"),
    )
    plans = []
    for _ in range(2):
        seed_ompl(5)
        plans.append(pl.plan((0.0, 0.0, 0.0), (2.5, 0.0, 0.0)))
        assert pl.terrain._fields
        pl.terrain.forget_queries()
        assert not pl.terrain._fields
    assert plans[0].status == "solved" and [s.pose for s in plans[0].steps] == [s.pose for s in plans[1].steps]


def test_bench_suites_are_valid_scenarios():
    """Every generated problem parses as a scenario on seeds the bench has not run (seed 2 once
    drew a short pit whose missing stones left an empty stones feature)."""
    from strider_plan.bench.plan_suite import generate_suite
    from strider_plan.scenario import parse_scenario

    for seed in range(12):
        for p in generate_suite("default", seed):
            parse_scenario(p.scenario)


def test_bench_suite_terrains_build_in_mujoco():
    """Every generated course can be simulated: its features stack into MuJoCo solids that give
    its height map (a wall's low stretch once lowered the wall, which no solid can carve)."""
    from strider_plan.bench.plan_suite import generate_suite
    from strider_plan.scenario import parse_scenario
    from strider_plan.terrain.mujoco_scene import check_union
    from strider_plan.terrain.terrain import Terrain

    for seed in range(3):
        for p in generate_suite("default", seed):
            terrain = Terrain.from_scenario(parse_scenario(p.scenario))
            check_union(terrain, terrain.heightmap())


@pytest.mark.slow
def test_bench_ray_matches_local():
    """The Ray backend runs the same seeded jobs as the local process pool: identical outcomes."""
    pytest.importorskip("ray")
    from strider_plan.bench.plan import run_suite
    from strider_plan.bench.plan_suite import generate_suite
    from strider_plan.jobs import PoolConfig

    probs = [p for p in generate_suite("smoke", 0) if p.category in ("gap_crossable", "stepping_stones", "cliff")]
    planners = ("rrtconnect", "astar")
    a = run_suite(probs, planners, 1, TL, 3, PoolConfig(workers=2))
    b = run_suite(probs, planners, 1, TL, 3, PoolConfig(workers=2, backend="ray"))
    strip = lambda rs: [(r["name"], n, x["status"], x["footholds"]) for r in rs for n in planners for x in r["results"][n]]  # noqa: E731
    assert strip(a) == strip(b)


def test_goal_off_the_start_lattice_is_reached():
    """The lattice is anchored at the start stance: from a stance 1.5 mm off it, the exact goal
    foothold lands in a grid cell that lattice feet also occupy and must not be pruned by them."""
    from strider_plan.scenario import load_scenario

    scen = load_scenario(SCENARIOS / "rough.yaml")
    pl = FootstepPlanner.from_scenario(scen, PlannerParams(time_limit=TL))
    x = -0.0015
    start = Stance(FootPose(x, 0.1185, 0.0, 0.0), FootPose(x, -0.1185, 0.0, 0.0))
    plan = pl.plan(start, (4.0, 0.0, 0.0))
    assert plan.status == "solved", plan.message
    recheck(pl, plan)
