"""The command generator: channels per mode (docs/command.md), stance-relative targets by
FK, phases, clamping, swing reference, carry/place events, kinematic playback residuals."""

from __future__ import annotations

import numpy as np
import pytest

from strider_plan.commands.footsteps import clamp_step
from strider_plan.commands.generator import CommandGenerator
from strider_plan.commands.playback import KinematicPlayback
from strider_plan.commands.state import MeasuredState, RobotKinematics
from strider_plan.frames import relative_yaw, world_to_frame_xy
from strider_plan.planning.swing import LIFT_OFF, TOUCH_DOWN, swing_height, swing_progress
from strider_plan.scenario import load_scenario, parse_scenario

from .conftest import SCENARIOS

TOUCHDOWN_TOL = 0.01  # m, the bound on any task residual at touchdown


def _flat(tasks, objects=(), features=(), start=(0.0, 0.0, 0.0)):
    return parse_scenario(
        {
            "name": "cmd",
            "terrain": {"resolution": 0.02, "size": [5.0, 3.0], "origin": [-1.0, -1.5], "features": list(features)},
            "objects": list(objects),
            "start": list(start),
            "tasks": list(tasks),
        }
    )


@pytest.fixture(scope="module")
def mixed(cfg):
    """stand → walk → explicit steps (one onto a 6 cm block, one turned) → stand, played back by IK."""
    scen = _flat(
        [
            {"type": "stand", "duration": 0.3},
            {"type": "walk", "to": [0.3, 0.0, 0.0], "speed": 0.3},
            {
                "type": "footsteps",
                "steps": [
                    {"side": "left", "xy": [0.60, 0.12], "yaw": 0.0},
                    {"side": "right", "xy": [0.62, -0.12], "yaw": -0.2},
                    {"side": "left", "xy": [0.75, 0.10], "yaw": 0.0},
                ],
            },
            {"type": "stand", "duration": 0.3},
        ],
        # The box is wide enough for the yaw-inflated envelope (eq. 1) of the last step; it starts at x 0.47 and y -0.04
        # so the first and last steps stand wholly on it (the planner's 5x5 filter patch rejects a heel or an edge off the block).
        features=[{"type": "box", "center": [0.75, 0.13], "size": [0.56, 0.34], "height": 0.06}],
    )
    pb = KinematicPlayback(scen, cfg)
    ticks, recs, meas = [], [], []
    while True:
        m = MeasuredState.from_pin_q(cfg, pb.ik.model, pb.ik.q)
        tick, rec = pb.step()
        ticks.append(tick)
        recs.append(rec)
        meas.append(m)
        if tick.done:
            break
    return pb, ticks, recs, meas


def test_channels_per_mode(mixed):
    _, ticks, _, _ = mixed
    modes = {t.mode for t in ticks}
    assert modes == {"stand", "walk", "step"}
    for t in ticks:
        c = t.command
        assert c.shape == (15,)
        assert c[3] > 0.3  # a posture height is always commanded
        if t.mode == "walk":
            assert np.all(c[7:15] == 0.0)
            assert (t.phase[1] - t.phase[0]) % 1.0 == pytest.approx(0.5)
        elif t.mode == "stand":
            assert np.all(c[0:3] == 0.0) and np.all(c[7:15] == 0.0)
            assert np.all(t.phase == 0.0)
        else:
            assert np.all(c[0:3] == 0.0)
            k = 0 if t.swing.side == "left" else 1
            own, other = c[7 + 4 * k : 11 + 4 * k], c[11 - 4 * k : 15 - 4 * k]
            assert np.any(own != 0.0) and np.all(other == 0.0)
            assert t.phase[k] == t.swing.phase and t.phase[1 - k] == 0.0
    walk = [t for t in ticks if t.mode == "walk"]
    assert max(t.command[0] for t in walk) > 0.1  # it did drive a velocity


def test_stance_relative_targets_equal_the_plan(mixed, cfg):
    pb, ticks, _, meas = mixed
    plan = pb.gen.plans[0]
    kin = RobotKinematics(cfg)
    firsts = {}
    for t, m in zip(ticks, meas):
        if t.mode == "step" and t.step_index not in firsts:
            firsts[t.step_index] = (t, m)
    assert len(firsts) == len(plan.steps)
    for i, step in enumerate(plan.steps):
        t, m = firsts[i]
        sr = step.stance_relative
        k = 0 if step.side == "left" else 1
        got = t.command[7 + 4 * k : 11 + 4 * k]
        assert got == pytest.approx([sr.x, sr.y, sr.z, sr.yaw], abs=2e-3)
        # independently: FK of the measured state → the stance-foot frame → the world target in it
        fr = kin.frames(m)
        S = fr.foot("right" if step.side == "left" else "left")
        syaw = np.arctan2(S[1, 0], S[0, 0])
        xy = world_to_frame_xy(np.array([step.x, step.y]), S[:2, 3], syaw)
        assert got == pytest.approx([xy[0], xy[1], step.z - S[2, 3], float(relative_yaw(step.yaw, syaw))], abs=1e-9)


def test_phase_clock_and_swing_reference(mixed, cfg):
    pb, ticks, _, _ = mixed
    steps = [t for t in ticks if t.mode == "step" and t.step_index == 1]
    phis = np.array([t.swing.phase for t in steps])
    assert phis[0] == 0.0 and np.all(np.diff(phis) > 0) and phis[-1] < 1.0
    dur = pb.gen.plans[0].steps[1].duration
    assert len(steps) == round(dur * pb.gen.p.rate)
    for t in steps:
        sw = t.swing
        s = float(swing_progress(sw.phase))
        assert sw.s == pytest.approx(s)
        assert sw.position[2] == pytest.approx(float(swing_height(s, sw.start.z, sw.target.z, sw.clearance)))
        assert t.support == ("left" if LIFT_OFF <= sw.phase <= TOUCH_DOWN else "both")
    td = [t for t in steps if t.touchdown]
    assert len(td) == 1 and td[0].swing.phase > TOUCH_DOWN
    sw = td[0].swing
    assert sw.position == pytest.approx([sw.target.x, sw.target.y, sw.target.z])
    # the frozen start: identical over the swing window
    starts = {(t.swing.start.x, t.swing.start.y) for t in steps if t.swing.phase >= LIFT_OFF}
    assert len(starts) == 1


def test_touchdown_residuals_of_the_playback(mixed):
    pb, _ticks, recs, _ = mixed
    td = [r for r in recs if r.touchdown]
    assert len(td) == 3
    assert max(max(r.foot_position, r.hand_position) for r in td) < TOUCHDOWN_TOL
    assert all(f.ok for f in pb.gen.reports), [f.message for f in pb.gen.reports]
    # the step onto the block landed on it
    f = pb.ik.frame("left_foot")
    assert f[2, 3] == pytest.approx(0.06, abs=2e-3)


def test_clamp_against_crossing_and_yaw(cfg):
    m = cfg.step_model
    out = clamp_step(cfg, "left", np.array([0.9, -0.05, 0.5, 1.2]))
    assert out == pytest.approx([m.forward_at_max_rise, m.lateral_min, m.step_up, m.max_yaw])  # forward reach falls with the rise
    out = clamp_step(cfg, "right", np.array([-0.9, 0.02, -0.6, -1.0]))
    assert out == pytest.approx([-m.max_backward, -m.lateral_min, -m.step_down, -m.max_yaw])
    inside = np.array([0.2, -0.25, 0.05, 0.1])
    assert clamp_step(cfg, "right", inside) == pytest.approx(inside)


def test_explicit_crossing_step_goes_through_the_planner(cfg):
    # a right-foot target left of the left foot: the step checker refuses it as one step (reach),
    # so the planner places it as a waypoint, moving the left foot out of the way first
    from strider_plan.planning.planner import verify_plan

    scen = _flat([{"type": "footsteps", "steps": [{"side": "right", "xy": [0.1, 0.2], "yaw": 0.6}]}])
    res = KinematicPlayback(scen, cfg).run()
    assert res.done and res.tasks[0].ok
    gen = res.generator
    plan = gen.reports[0].plan
    assert plan.planner != "explicit" and len(plan.steps) >= 2
    last = plan.steps[-1]
    assert (last.side, last.x, last.y, last.yaw) == ("right", 0.1, 0.2, 0.6)
    assert verify_plan(plan, gen.checker()) == []


def test_explicit_step_onto_an_edge_is_refused(cfg):
    # the left sole half over the edge of a 0.10 m block: C1 and C2 fail, and the error says so
    from strider_plan.commands.params import GeneratorError

    scen = _flat([{"type": "footsteps", "steps": [{"side": "left", "xy": [0.25, 0.12], "yaw": 0.0}]}], features=[{"type": "box", "center": [0.45, 0.12], "size": [0.4, 0.4], "height": 0.10}])
    with pytest.raises(GeneratorError, match=r"tasks\.0: explicit footstep rejected by the footstep planner's step checker .*c1, c2") as e:
        KinematicPlayback(scen, cfg).run()
    assert "left to (0.250, 0.120)" in str(e.value)
    # the same step fully on the block is accepted, and its swing is raised to clear the block's edge
    ok = _flat([{"type": "footsteps", "steps": [{"side": "left", "xy": [0.35, 0.12], "yaw": 0.0}]}], features=[{"type": "box", "center": [0.45, 0.12], "size": [0.4, 0.4], "height": 0.10}])
    res = KinematicPlayback(ok, cfg).run()
    plan = res.generator.reports[0].plan
    assert plan is not None and plan.steps[0].z == pytest.approx(0.10, abs=1e-6)
    assert plan.steps[0].swing_height > cfg.step_model.swing_clearance


def test_generator_clamps_a_crossing_step(cfg):
    # a plan (from the injected planner) whose target crosses the legs: the command keeps them uncrossed
    from strider_plan.commands.footsteps import explicit_plan
    from strider_plan.planning.plan import FootPose

    def crossing(scen, start, goal, planner):
        return explicit_plan(cfg, start, [("right", FootPose(0.1, 0.2, 0.0, 0.6))], 1.0)

    scen = _flat([{"type": "footsteps", "goal": [0.1, 0.1, 0.0]}])
    pb = KinematicPlayback(scen, cfg, planner=crossing)
    seen = []
    for _ in range(80):
        tick, _ = pb.step()
        if tick.mode == "step":
            seen.append(tick.command[11:15].copy())
    c = np.array(seen)
    assert np.all(c[:, 1] <= -cfg.step_model.lateral_min + 1e-9)
    assert np.all(np.abs(c[:, 3]) <= cfg.step_model.max_yaw + 1e-9)


def test_trash_pedal_reach_carry_place_events(cfg):
    scen = load_scenario(SCENARIOS / "trash_pedal.yaml")
    pb = KinematicPlayback(scen, cfg)
    events, ticks = [], []
    while True:
        tick, rec = pb.step()
        ticks.append((tick, rec))
        events += [(tick.task_type, e) for e in tick.events]
        if tick.done:
            break
    kinds = [(tt, e.kind, e.object, e.hands) for tt, e in events]
    assert kinds == [("carry", "attach", "trash", ("right",)), ("place", "release", "trash", ("right",))]
    held = [t.attached for t, _ in ticks if t.task_type in ("walk",) and t.task_index == 3]
    assert held and all(h == {"trash": ["right"]} for h in held)
    reps = pb.gen.reports
    assert all(r.ok for r in reps), [(r.index, r.message) for r in reps]
    reach = reps[1]
    assert reach.stance is not None and reach.plan is not None and len(reach.plan.steps) >= 1
    # every step the generator emitted passes the planner's own check (one checker for all)
    from strider_plan.planning.planner import verify_plan

    checker = pb.gen.checker()
    for i in (1, 4):
        assert verify_plan(reps[i].plan, checker) == [], (i, verify_plan(reps[i].plan, checker))
    assert reach.plan.steps[-1].pose == reach.stance.foot(reach.plan.steps[-1].side)
    td = [r for _, r in ticks if r.touchdown]
    assert td and max(max(r.foot_position, r.hand_position) for r in td) < TOUCHDOWN_TOL
    # the pedal step landed on the pedal top
    assert pb.ik.frame("right_foot")[2, 3] == pytest.approx(0.04, abs=3e-3)
    # the trash was carried to the place pose and released above the bin's opening (0.36 m square)
    x, y, z = pb.objects["trash"][:3, 3]
    assert np.hypot(x - 3.05, y + 0.35) < 0.06 and z == pytest.approx(0.62, abs=0.03)
    assert abs(x - 3.05) < 0.18 - 0.04 and abs(y + 0.35) < 0.18 - 0.04 and z > 0.50 + 0.04


def test_unreachable_reach_is_reported(cfg):
    scen = _flat(
        [{"type": "reach", "object": "jar", "grasp": "right"}, {"type": "carry", "object": "jar"}],
        objects=[{"name": "jar", "size": [0.08, 0.08, 0.1], "mass": 0.2, "pose": [1.0, 0.0, 1.8, 0.0]}],
    )
    gen = CommandGenerator(scen, cfg)
    pb = KinematicPlayback(scen, cfg)
    pb.gen = gen
    while not pb.step()[0].done:
        pass
    assert not gen.reports[0].ok and gen.reports[0].message.startswith("unreachable")
    assert "nearest miss" in gen.reports[0].message
    assert not gen.reports[1].ok and "no grasp" in gen.reports[1].message


def test_carry_residual_at_touchdown(cfg):
    """A box on a table beside the path (stairs_box's), approached along its own y axis, is
    carried over two steps back from the table: at every touchdown the hands hold the carry pose
    (torso frame) within 1 cm."""
    scen = _flat(
        [
            {"type": "reach", "object": "box", "grasp": "both", "posture": {"height": 0.72, "pitch": 0.35}},
            {"type": "carry", "object": "box"},
            {
                "type": "footsteps",
                "steps": [
                    {"side": "left", "xy": [0.64, 0.33], "yaw": 1.29},
                    {"side": "right", "xy": [0.87, 0.265], "yaw": 1.29},
                ],
            },
        ],
        objects=[{"name": "box", "size": [0.30, 0.30, 0.25], "mass": 1.5, "pose": [0.9, 0.81, 0.675, 0.0]}],
        features=[{"type": "box", "center": [0.9, 0.85], "size": [0.4, 0.4], "height": 0.55}],
        start=(0.5, 0.2, 1.0),  # where stairs_box's walk ends: the bearing to the box is closest to its y axis
    )
    res = KinematicPlayback(scen, cfg).run()
    assert res.done and all(f.ok for f in res.tasks), [(f.index, f.message) for f in res.tasks]
    carry, steps = res.tasks[1], res.tasks[2]
    assert carry.evaluated_ticks == 1 and carry.max_position_residual_m < TOUCHDOWN_TOL
    # the reach's stance transfer and the explicit carry steps all pass the planner's own check
    from strider_plan.planning.planner import verify_plan

    for i in (0, 2):
        plan = res.generator.reports[i].plan
        assert plan is not None and verify_plan(plan, res.generator.checker()) == [], i
    td = [r for r in res.ticks if r.touchdown and r.task_index == 2]
    assert len(td) == 2 and steps.evaluated_ticks == 2
    assert max(r.hand_position for r in td) < TOUCHDOWN_TOL and max(r.hand_orientation for r in td) < np.deg2rad(5.0)
    assert steps.max_position_residual_m < TOUCHDOWN_TOL
    # the carry pose keeps the hands' layout in the torso: left on the left, right on the right
    carried = res.generator.carry_pose
    assert carried is not None
    for s, sgn in (("left", 1.0), ("right", -1.0)):
        assert sgn * carried[s][1, 3] > 0.1


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(p.stem for p in SCENARIOS.glob("*.yaml")))
def test_playback_of_bundled_scenarios(cfg, name):
    """Every bundled scenario plays back with no task residual above 1 cm at touchdown (needs the planner)."""
    scen = load_scenario(SCENARIOS / f"{name}.yaml")
    res = KinematicPlayback(scen, cfg).run()
    assert res.done
    assert all(f.ok for f in res.tasks), [(f.index, f.message) for f in res.tasks]
    for f in res.tasks:  # touchdowns of every task, and the world grasp error at the end of a reach
        assert f.max_position_residual_m < TOUCHDOWN_TOL, (f.index, f.type, f.max_position_residual_m)
        assert f.max_orientation_residual_deg < 5.0
        if f.place_error_m is not None:
            assert f.place_error_m < 0.03


def test_step_postures_are_clamped_to_ik_reach(cfg):
    from strider_plan.commands.footsteps import explicit_plan
    from strider_plan.planning.plan import FootPose, Stance

    scen = _flat([{"type": "stand", "duration": 0.1}])
    gen = CommandGenerator(scen, cfg)
    w = 0.1185
    start = Stance(FootPose(0.0, w, 0.0, 0.0), FootPose(0.0, -w, 0.0, 0.0))
    plan = explicit_plan(cfg, start, [("left", FootPose(0.40, w, 0.0, 0.0)), ("right", FootPose(0.40, -w, 0.0, 0.0))], 1.0)
    nominal = np.array([cfg.pelvis_height, 0.0, 0.0, 0.0])
    post = gen.plan_postures(plan, nominal)
    # a 0.40 m stride cannot keep the standing height: the command drops to what the IK reaches
    assert post[0][0] < cfg.pelvis_height - 0.005
    # feet together again: the standing height is reachable and kept
    assert post[1][0] == pytest.approx(cfg.pelvis_height, abs=0.005)
    # an unreachable request (too tall, too much roll) comes back within reach and the command range
    tall = gen.plan_postures(plan, np.array([0.95, 0.6, 0.0, 0.0]))
    lim = gen.ik().params.posture_limits
    for p_ in tall:
        assert p_[0] <= lim.height[1] + lim.tol and p_[1] <= lim.roll[1] + lim.tol


def test_commanded_height_stays_in_the_accepted_range(cfg):
    """A posture request below the range (h = 0.35 m) is commanded at the range's edge, which is
    where the lower-body experts clamp (their min_height)."""
    from strider_plan.experts.config import TaskParams
    from strider_plan.wbik.solver import IKParams

    lo = IKParams().posture_limits.height[0]
    assert lo == pytest.approx(TaskParams().min_height)
    scen = _flat(
        [{"type": "reach", "object": "bottle", "grasp": "right", "posture": {"height": 0.35, "pitch": 0.5}}],
        objects=[{"name": "bottle", "size": [0.08, 0.08, 0.26], "mass": 0.3, "pose": [1.1, 0.35, 0.13, 0.0]}],
        start=(0.7, 0.2, 0.0),
    )
    res = KinematicPlayback(scen, cfg).run()
    assert res.tasks[0].ok, res.tasks[0].message
    h = np.array([r.command[3] for r in res.ticks])
    assert h.min() >= lo - 1e-9
    assert h.min() < lo + 0.05  # the request did pull the command down to the edge


def test_stance_transfer_falls_back_to_the_planner(cfg):
    """The direct transfer to a stance 0.7 m ahead splits each foot's move halfway, onto the edge
    of a low bar: the checker refuses that step, and the planner's plan through the goal stance's
    footholds (every step valid) takes its place; a clear course keeps the direct transfer."""
    from strider_plan.commands.expansion import stance_transfer
    from strider_plan.planning.plan import FootPose, Stance
    from strider_plan.planning.planner import verify_plan

    w = 0.1185
    start = Stance(FootPose(0.0, w, 0.0, 0.0), FootPose(0.0, -w, 0.0, 0.0))
    goal = Stance(FootPose(0.7, w, 0.0, 0.0), FootPose(0.7, -w, 0.0, 0.0))
    for bar, planner in ((False, "explicit"), (True, "rrtconnect")):
        feats = [{"type": "box", "center": [0.40, 0.0], "size": [0.14, 1.0], "height": 0.05}] if bar else []
        gen = CommandGenerator(_flat([{"type": "stand", "duration": 0.1}], features=feats), cfg)
        plan, why = stance_transfer(gen, start, goal)
        assert plan is not None, why
        assert plan.planner == planner
        assert verify_plan(plan, gen.checker()) == []
        feet = {"left": start.left, "right": start.right}
        for st in plan.steps:
            feet[st.side] = st.pose
        for s in ("left", "right"):
            assert (feet[s].x, feet[s].y) == pytest.approx((goal.foot(s).x, goal.foot(s).y), abs=1e-9)
