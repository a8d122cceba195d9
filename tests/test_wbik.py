"""Whole-body IK: task residuals and verdicts, grasp frames, reach-aware stance selection."""

from __future__ import annotations

import numpy as np
import pytest

from strider_plan.footholds.filter import FilterParams, FootholdFilter
from strider_plan.frames import geodesic_angle, wrap_angle
from strider_plan.robots import pin_joint_q_idx
from strider_plan.scenario import load_scenario, parse_scenario
from strider_plan.terrain.terrain import Terrain
from strider_plan.wbik import (
    HandTarget,
    IKTargets,
    Posture,
    grasp_frames,
    object_pose,
    pose,
    select_stance,
)
from strider_plan.wbik.solver import polygon_margin, support_polygon

from .conftest import SCENARIOS

HAND_POS_TOL = 0.01
HAND_ORI_TOL = np.deg2rad(5.0)


def _standing_feet(ik):
    ik.reset()
    return ik.frame("left_foot"), ik.frame("right_foot")


def test_posture_tracking(ik):
    TL, TR = _standing_feet(ik)
    want = Posture(0.66, 0.08, 0.25, 0.2)
    r = ik.solve(IKTargets(TL, TR, posture=want))
    assert r.feasible, r.reasons
    assert abs(r.posture.height - want.height) < 0.01
    assert np.all(np.abs(r.posture.as_array()[1:] - want.as_array()[1:]) < np.deg2rad(2.0))
    for s in ("left", "right"):
        assert r.residuals[f"{s}_foot"].position < 1e-3
    # the residuals are FK facts: check one against placo's frame directly
    T = ik.frame("left_foot")
    assert np.linalg.norm(T[:3, 3] - TL[:3, 3]) == pytest.approx(r.residuals["left_foot"].position, abs=1e-9)


def test_hand_world_and_torso_targets(ik):
    TL, TR = _standing_feet(ik)
    H = ik.frame("left_hand").copy()
    H[:3, 3] += [0.12, -0.02, -0.08]
    r = ik.solve(IKTargets(TL, TR, posture=Posture(0.70, 0.0, 0.1), hands={"left": HandTarget(H)}))
    assert r.feasible, r.reasons
    assert r.residuals["left_hand"].position < HAND_POS_TOL
    # the same hand pose expressed in the torso frame reaches the same place
    rel = np.linalg.inv(ik.frame("trunk")) @ ik.frame("left_hand")
    ik.reset()
    r2 = ik.solve(IKTargets(TL, TR, posture=Posture(0.70, 0.0, 0.1), hands={"left": HandTarget(rel, "torso")}))
    assert r2.residuals["left_hand"].position < HAND_POS_TOL
    got = np.linalg.inv(ik.frame("trunk")) @ ik.frame("left_hand")
    assert np.linalg.norm(got[:3, 3] - rel[:3, 3]) < HAND_POS_TOL


def test_joint_limits_and_knee_bias(ik, cfg):
    TL, TR = _standing_feet(ik)
    r = ik.solve(IKTargets(TL, TR, posture=Posture(0.79, 0.0, 0.0)))  # nearly straight legs asked
    knees = [cfg.joints.index(j) for j in cfg.joints if "knee" in j]
    assert np.all(r.joints[knees] >= ik.params.knee_min - 1e-3)
    jq = pin_joint_q_idx(cfg, ik.model)
    lo, hi = ik.model.lowerPositionLimit[jq], ik.model.upperPositionLimit[jq]
    assert np.all(r.joints >= lo - 1e-3) and np.all(r.joints <= hi + 1e-3)


def test_unreachable_hand_is_infeasible(ik):
    TL, TR = _standing_feet(ik)
    H = pose(np.eye(3), np.array([1.2, 0.2, 0.9]))
    r = ik.solve(IKTargets(TL, TR, posture=Posture(0.7), hands={"left": HandTarget(H)}))
    assert not r.feasible
    assert any("left_hand residual" in m for m in r.reasons)
    assert r.residuals["left_hand"].position > 0.05


def test_com_over_single_support(ik, cfg):
    TL, TR = _standing_feet(ik)
    TRu = TR.copy()
    TRu[:3, 3] += [0.05, 0.0, 0.06]  # right foot lifted: the left sole alone supports
    r = ik.solve(IKTargets(TL, TRu, support="left", posture=Posture(0.72)))
    assert r.residuals["right_foot"].position < 1e-3
    poly = support_polygon(cfg, {"left": TL, "right": TRu}, "left")
    m = polygon_margin(poly, ik.robot.com_world()[:2])
    assert m >= ik.params.com_margin - 0.005
    assert r.com_margin == pytest.approx(m, abs=1e-9)


def test_bimanual_grasp_frames_face_the_box():
    scen = load_scenario(SCENARIOS / "stairs_box.yaml")
    box = scen.object("box")
    g = grasp_frames(box, "both", 0.0)
    c = object_pose(box)[:3, 3]
    for side, sgn in (("left", 1.0), ("right", -1.0)):
        T = g.hands[side]
        palm = T[:3, 3] + T[:3, 0] * 0.07
        normal = -T[:3, 1] if side == "left" else T[:3, 1]
        assert sgn * (palm[1] - c[1]) == pytest.approx(box.size[1] / 2 + 0.01, abs=1e-9)
        assert normal @ np.array([0.0, -sgn, 0.0]) == pytest.approx(1.0)  # palm faces the box
        assert T[:3, 0] @ np.array([1.0, 0.0, 0.0]) == pytest.approx(1.0)  # fingers along the heading
        # the hand holds the object: its pose in the hand frame maps back to the object pose
        assert np.allclose(T @ g.T_hand_object[side], object_pose(box))


def _check_reach(cfg, ik, scen, obj_name, grasp, robot_xy, posture):
    from strider_plan.planning.planner import FootstepPlanner
    from strider_plan.planning.step_model import reason_names, side_sign

    planner = FootstepPlanner.from_scenario(scen)  # the planner's own height map and checker
    hm = planner.hm
    obj = scen.object(obj_name)
    res = select_stance(ik, hm, obj, grasp, np.array(robot_xy), posture, checker=planner.checker)
    assert res.reachable, res.message
    st = res.stance
    filt = FootholdFilter(hm, FilterParams.from_robot(cfg))
    for side, other in (("left", "right"), ("right", "left")):
        f, o = st.foot(side), st.foot(other)
        fr = filt.evaluate(f.x, f.y, f.yaw - o.yaw, o.yaw, o.z)
        assert bool(fr.accepted), (side, fr.reason_names())
        # the planner's step checker accepts each stance foot as a step beside the other
        so = np.array([o.x, o.y, o.z, o.yaw])
        chk = planner.checker.check(so, so, side_sign(side), np.array([f.x]), np.array([f.y]), np.array([f.yaw]), with_swing=False)
        assert bool(chk.accepted[0]), (side, reason_names(int(chk.reasons[0])))
        assert float(chk.z[0]) == pytest.approx(f.z)
    # the legs of the reach pose and of the swings into the stance clear the terrain
    assert res.best.legs is not None and res.best.legs.ok, res.best.legs
    assert res.best.swing_legs is not None and res.best.swing_legs.ok, res.best.swing_legs
    # hands reach the grasp frames: check by FK of the chosen configuration
    ik.reset(res.best.ik.q)
    for side, T in res.grasp.hands.items():
        H = ik.frame(f"{side}_hand")
        assert np.linalg.norm(H[:3, 3] - T[:3, 3]) < HAND_POS_TOL
        assert geodesic_angle(H[:3, :3], T[:3, :3]) < HAND_ORI_TOL
    for side in ("left", "right"):
        F = ik.frame(f"{side}_foot")
        f = st.foot(side)
        assert np.linalg.norm(F[:3, 3] - [f.x, f.y, f.z]) < 0.005
    assert ik.params.posture_limits.violation(res.posture).max() <= ik.params.posture_limits.tol
    return res


def test_reach_stance_stairs_box(cfg, ik):
    scen = load_scenario(SCENARIOS / "stairs_box.yaml")
    res = _check_reach(cfg, ik, scen, "box", "both", (0.5, 0.2), Posture(0.72, 0.0, 0.35))
    # the box waits on a table beside the path: the stance keeps the soles off the table's footprint
    from strider_plan.wbik.reach import sole_clear
    from strider_plan.wbik.solver import pose

    table = next(f for f in scen.terrain.features if f.type == "box" and tuple(f.center) == (0.9, 0.85))
    T_table = pose(np.eye(3), np.array([*table.center, 0.0]))
    for side in ("left", "right"):
        assert sole_clear(cfg, res.stance.foot(side), T_table, np.asarray(table.size), 0.0), side


def test_grasp_frame_keeps_the_hand_layout_for_any_box_yaw():
    """The approach frame, not the object's axes, is what a carry places in the torso: a box
    approached along its own y axis still has the left hand on the left, fingers forward."""
    scen = load_scenario(SCENARIOS / "stairs_box.yaml")
    box = scen.object("box")
    for heading in (0.0, 1.32, -1.6, 3.0):
        g = grasp_frames(box, "both", heading)
        H = g.hands_in_approach()
        assert H["left"][1, 3] > 0.1 and H["right"][1, 3] < -0.1
        for s in ("left", "right"):
            assert H[s][:3, 0] @ np.array([1.0, 0.0, 0.0]) == pytest.approx(1.0)  # fingers along the approach x
        assert abs(wrap_angle(np.arctan2(g.approach[1, 0], g.approach[0, 0]) - heading)) <= np.pi / 4 + 1e-9


def test_reach_stance_trash_pedal(cfg, ik):
    scen = load_scenario(SCENARIOS / "trash_pedal.yaml")
    _check_reach(cfg, ik, scen, "trash", "right", (0.7, 0.2), Posture(0.58, 0.0, 0.45))


def test_unreachable_object_names_the_nearest_miss(cfg, ik):
    scen = parse_scenario(
        {
            "name": "shelf",
            "terrain": {"resolution": 0.02, "size": [4.0, 3.0], "origin": [-1.0, -1.5], "features": []},
            "objects": [{"name": "jar", "size": [0.08, 0.08, 0.12], "mass": 0.3, "pose": [1.0, 0.0, 1.70, 0.0]}],
        }
    )
    hm = Terrain.from_scenario(scen).heightmap()
    res = select_stance(ik, hm, scen.object("jar"), "right", np.array([0.0, 0.0]))
    assert not res.reachable
    assert res.message.startswith("unreachable")
    assert "nearest miss" in res.message and "right_hand residual" in res.message
    assert res.best is not None and res.best.hand_miss() > HAND_POS_TOL
    # the nearest miss really is the smallest hand residual among the tried stances
    tried = [c.hand_miss() for c in res.candidates if c.ik is not None]
    assert res.best.hand_miss() == min(tried)


def test_no_steppable_stance_is_unreachable(cfg, ik):
    # the object sits in a field of 0.25 m bumps: no foothold around it passes the filter
    scen = parse_scenario(
        {
            "name": "boulders",
            "terrain": {
                "resolution": 0.02,
                "size": [4.0, 3.0],
                "origin": [-1.0, -1.5],
                "features": [
                    {"type": "rough", "min": [0.1, -0.9], "max": [1.9, 0.9], "amplitude": 0.25, "cell": 0.08, "seed": 1},
                ],
            },
            "objects": [{"name": "cube", "size": [0.1, 0.1, 0.1], "mass": 0.3, "pose": [1.0, 0.0, 0.05, 0.0]}],
        }
    )
    hm = Terrain.from_scenario(scen).heightmap()
    res = select_stance(ik, hm, scen.object("cube"), "both", np.array([0.0, 0.0]))
    assert not res.reachable
    assert "foothold filter" in res.message
    assert all(not c.filter_ok or not c.clear_of_object for c in res.candidates)


def _short_playback():
    from strider_plan.commands.playback import KinematicPlayback

    scen = parse_scenario(
        {
            "name": "short",
            "terrain": {"resolution": 0.02, "size": [3.0, 2.0], "origin": [-1.0, -1.0], "features": []},
            "tasks": [{"type": "footsteps", "steps": [{"side": "left", "xy": [0.2, 0.12]}]}],
        }
    )
    pb = KinematicPlayback(scen)
    return pb, pb.run()


def test_png_strip_recording(tmp_path):
    from strider_plan.wbik.recording import write_recording

    pb, res = _short_playback()
    out = write_recording(pb, res, tmp_path / "strip.png")
    import imageio.v3 as iio

    img = iio.imread(out)
    assert img.ndim == 3 and img.shape[1] > 3 * img.shape[0]  # a strip of frames


@pytest.mark.slow
def test_meshcat_html_recording(tmp_path):
    from strider_plan.wbik.recording import write_recording

    pb, res = _short_playback()
    out = write_recording(pb, res, tmp_path / "rec.html", stride=10)
    text = out.read_text()
    assert text.lstrip().lower().startswith("<!doctype html") or "<html" in text[:2000].lower()
    assert "animation" in text and len(text) > 1_000_000  # meshes and the animation are embedded


def test_leg_clearance_sees_a_knee_at_a_wall(cfg, ik):
    """Standing with the toes 2 cm from a 0.5 m block, the knee (4 cm ahead of the toes at q0)
    is inside the margin; 20 cm back, nothing is near any leg point."""
    from strider_plan.wbik.clearance import LegClearanceParams, leg_clearance

    toe = cfg.feet.sole.l_f
    for gap, ok in ((0.02, False), (0.20, True)):
        scen = parse_scenario(
            {
                "name": "wall",
                "terrain": {"resolution": 0.02, "size": [3.0, 2.0], "origin": [-1.0, -1.0], "features": [{"type": "box", "center": [toe + gap + 0.2, 0.0], "size": [0.4, 1.0], "height": 0.5}]},
            }
        )
        hm = Terrain.from_scenario(scen).heightmap()
        ik.reset()  # q0 standing at the origin, facing +x
        lc = leg_clearance(cfg, ik.frame, hm, 0.0, LegClearanceParams())
        assert lc.ok is ok, (gap, lc)
        if not ok:
            assert "knee" in lc.link and lc.clearance < 0.0


def test_reach_rejects_a_stance_whose_knee_hits_the_table(cfg, ik):
    """The previous stairs_box table (0.40 m, box 5 cm from its edge, a crouching posture, stances
    at most 0.45 m back): every pose the IK finds bends a knee into the table's side, so the reach
    is unreachable and says so (it used to be chosen, and the knee pushed G1 over in MuJoCo)."""
    from strider_plan.wbik.reach import ReachParams

    scen = parse_scenario(
        {
            "name": "low_table",
            "terrain": {"resolution": 0.02, "size": [3.0, 3.0], "origin": [-1.0, -1.5], "features": [{"type": "box", "center": [0.9, 0.85], "size": [0.4, 0.4], "height": 0.40}]},
            "objects": [{"name": "box", "size": [0.30, 0.30, 0.25], "mass": 1.5, "pose": [0.9, 0.85, 0.525, 0.0]}],
        }
    )
    hm = Terrain.from_scenario(scen).heightmap()
    res = select_stance(ik, hm, scen.object("box"), "both", np.array([0.5, 0.2]), Posture(0.68, 0.0, 0.15), ReachParams(distances=(0.20, 0.25, 0.30, 0.35, 0.40, 0.45)))
    assert not res.reachable
    assert "legs:" in res.message and "knee_link" in res.message
    tried = [c for c in res.candidates if c.ik is not None]
    assert tried and all(not c.legs_clear for c in tried if c.ik.feasible)
