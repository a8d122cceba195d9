"""Metrics on constructed samples: first touchdown, e_2D / e_3D / yaw in the stance command frame."""

import numpy as np
import pytest

from strider_plan.frames import rot_z
from strider_plan.planning.plan import FootPose
from strider_plan.sim.command import CommandedStep, CommandFrame
from strider_plan.sim.metrics import SUMMARY_KEYS, MetricsRecorder, Sample, step_errors


def sample(t, contact, left, right=(0.0, -0.12, 0.0, 0.0), mode="step", cmd=None, hand=None, vel=(0.0, 0.0), height=0.75):
    c = np.zeros(15) if cmd is None else cmd
    hp, hR = (np.zeros((2, 3)), np.stack([np.eye(3)] * 2)) if hand is None else hand
    return Sample(
        t=t,
        contact=np.array(contact, bool),
        foot_pos=np.array([left[:3], right[:3]], float),
        foot_yaw=np.array([left[3], right[3]], float),
        height=height,
        rpy_torso=np.zeros(3),
        vel_xy=np.array(vel, float),
        hand_pos=hp,
        hand_R=hR,
        command=CommandFrame(t=t, command=c, phase=np.zeros(2), mode=mode),
    )


def test_step_errors_in_the_stance_frame():
    stance = FootPose(0.0, -0.12, 0.0, np.pi / 2)  # turned 90°: world x is the frame's -y
    target = FootPose(1.0, 0.2, 0.05, 0.3)
    meas = FootPose(1.03, 0.16, 0.062, 0.35)
    e = step_errors(target, stance, meas)
    assert e["e2d_mm"] == pytest.approx(50.0)  # √(30² + 40²)
    assert e["e3d_mm"] == pytest.approx(np.sqrt(50.0**2 + 12.0**2))
    assert e["ex_mm"] == pytest.approx(-40.0) and e["ey_mm"] == pytest.approx(-30.0)
    assert e["ez_mm"] == pytest.approx(12.0)
    assert e["yaw_err_deg"] == pytest.approx(np.degrees(0.05))


def test_first_touchdown_is_scored_and_later_contacts_ignored():
    target = FootPose(0.30, 0.12, 0.0, 0.1)
    stance = FootPose(0.0, -0.12, 0.0, 0.0)
    steps = [CommandedStep(0, "left", target, stance, 0.0, 1.0), CommandedStep(1, "right", FootPose(0.6, -0.12, 0.0, 0.0), FootPose(0.3, 0.12, 0.0, 0.1), 1.0, 2.0)]
    rec = MetricsRecorder()
    rec.add(sample(0.0, [1, 1], (0.0, 0.12, 0.0, 0.0)))
    rec.add(sample(0.3, [0, 1], (0.1, 0.12, 0.05, 0.0)))  # lift-off
    rec.add(sample(0.5, [0, 1], (0.2, 0.12, 0.08, 0.05)))
    rec.add(sample(0.7, [1, 1], (0.33, 0.08, 0.004, 0.15)))  # first touchdown
    rec.add(sample(0.9, [1, 1], (0.40, 0.20, 0.0, 0.5)))  # slid afterwards: ignored
    rec.add(sample(1.5, [1, 1], (0.40, 0.20, 0.0, 0.5)))  # right never lifts: not touched
    doc = rec.report(steps, fell=False, fall_time=None)
    s0, s1 = doc["steps"]
    assert s0["touched"] and s0["t_touchdown"] == 0.7
    assert s0["e2d_mm"] == pytest.approx(50.0)
    assert s0["e3d_mm"] == pytest.approx(np.sqrt(50.0**2 + 4.0**2))
    assert s0["yaw_err_deg"] == pytest.approx(np.degrees(0.05))
    assert not s1["touched"] and s1["measured"] is None
    summ = doc["summary"]
    assert tuple(summ) == SUMMARY_KEYS
    assert summ["steps_commanded"] == 2 and summ["steps_touched"] == 1
    assert summ["e2d_mm_mean"] == pytest.approx(50.0)
    assert summ["wrist_pos_mae_cm"] is None and summ["vel_err_mean"] is None  # not applicable: null
    assert doc["fell"] is False and doc["fall_time_s"] is None


def test_posture_wrist_and_velocity_errors():
    cmd = np.zeros(15)
    cmd[:2] = [0.4, 0.0]
    cmd[3] = 0.70
    hp = np.array([[0.3, 0.2, 1.0], [0.3, -0.2, 1.0]])
    hand_cmd = CommandFrame(t=0, command=cmd, phase=np.zeros(2), mode="walk", hand_pos=hp, hand_R=np.stack([np.eye(3)] * 2))
    rec = MetricsRecorder()
    for k, err in enumerate([0.01, 0.03]):
        s = sample(0.02 * k, [1, 1], (0, 0.12, 0, 0), mode="walk", cmd=cmd, vel=(0.3, 0.0), height=0.70 + err, hand=(hp + [err, 0, 0], np.stack([rot_z(0.1), np.eye(3)])))
        s.command = hand_cmd
        rec.add(s)
    summ = rec.summary([])
    assert summ["height_mae_cm"] == pytest.approx(2.0)
    assert summ["wrist_pos_mae_cm"] == pytest.approx(2.0)
    assert summ["wrist_pos_median_cm"] == pytest.approx(2.0)
    assert summ["wrist_ori_mae_deg"] == pytest.approx(np.degrees(0.1) / 2)
    assert summ["vel_err_mean"] == pytest.approx(0.1)
    assert summ["steps_commanded"] == 0 and summ["e2d_mm_mean"] is None


def test_stance_flicker_before_lift_off_is_not_a_touchdown():
    target = FootPose(0.30, 0.12, 0.0, 0.0)
    steps = [CommandedStep(0, "left", target, FootPose(0.0, -0.12, 0.0, 0.0), 1.0, 2.0)]
    rec = MetricsRecorder()
    rec.add(sample(1.00, [0, 1], (0.0, 0.12, 0.0, 0.0)))  # prepare phase flicker (edge contact)
    rec.add(sample(1.02, [1, 1], (0.0, 0.12, 0.0, 0.0)))
    rec.add(sample(1.30, [0, 1], (0.05, 0.12, 0.03, 0.0)))  # lift-off
    rec.add(sample(1.32, [1, 1], (0.05, 0.12, 0.03, 0.0)))  # one-step scuff: too short to count
    rec.add(sample(1.34, [0, 1], (0.06, 0.12, 0.04, 0.0)))
    rec.add(sample(1.50, [0, 1], (0.2, 0.12, 0.08, 0.0)))
    rec.add(sample(1.70, [1, 1], (0.31, 0.12, 0.0, 0.0)))  # the touchdown
    (r,) = rec.step_records(steps)
    assert r["t_touchdown"] == 1.70 and r["e2d_mm"] == pytest.approx(10.0)


def test_aborted_lift_in_place_is_not_a_touchdown():
    """The lift-off gate unloads the foot, holds and reloads it where it stood: the real landing counts."""
    target = FootPose(0.30, 0.12, 0.12, 0.0)
    steps = [CommandedStep(0, "left", target, FootPose(0.0, -0.12, 0.0, 0.0), 1.0, 2.6)]
    rec = MetricsRecorder()
    rec.add(sample(1.40, [1, 1], (0.0, 0.12, 0.0, 0.0)))
    rec.add(sample(1.48, [0, 1], (0.0, 0.12, 0.0, 0.0)))  # unloaded by the gate
    rec.add(sample(1.54, [0, 1], (0.001, 0.12, 0.0, 0.0)))
    rec.add(sample(1.60, [1, 1], (0.002, 0.12, 0.0, 0.0)))  # reloaded in place: aborted lift
    rec.add(sample(1.80, [0, 1], (0.05, 0.12, 0.05, 0.0)))  # the lift-off
    rec.add(sample(2.30, [1, 1], (0.305, 0.12, 0.12, 0.0)))  # the touchdown
    (r,) = rec.step_records(steps)
    assert r["t_touchdown"] == 2.30 and r["e2d_mm"] == pytest.approx(5.0)


def test_step_in_place_still_counts():
    target = FootPose(0.0, 0.12, 0.0, 0.3)  # a turn on the spot
    steps = [CommandedStep(0, "left", target, FootPose(0.0, -0.12, 0.0, 0.0), 1.0, 2.0)]
    rec = MetricsRecorder()
    rec.add(sample(1.30, [0, 1], (0.0, 0.12, 0.02, 0.1)))
    rec.add(sample(1.40, [0, 1], (0.0, 0.12, 0.03, 0.2)))
    rec.add(sample(1.70, [1, 1], (0.004, 0.12, 0.0, 0.3)))
    (r,) = rec.step_records(steps)
    assert r["t_touchdown"] == 1.70 and r["e2d_mm"] == pytest.approx(4.0)
