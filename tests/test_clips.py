"""Hand-pose clips: the .npz format, the FK converter and the procedural clips."""

from __future__ import annotations

import numpy as np
import pytest

from strider_plan.commands.clips import (
    PROCEDURAL_CLIPS,
    ClipError,
    clip_from_joint_trajectory,
    load_clip,
    procedural_clip,
)
from strider_plan.frames import geodesic_angle
from strider_plan.wbik import HandTarget, IKTargets


def _arm_trajectory(cfg, n=20):
    rng = np.random.default_rng(1)
    t = np.linspace(0.0, 1.0, n)
    q0 = cfg.q0_vector[cfg.joint_index(cfg.upper_joints)]
    amp = rng.uniform(-0.3, 0.3, size=q0.size)
    return t, q0 + np.outer(np.sin(np.pi * t), amp)


def test_fk_converter_matches_placo(cfg, ik):
    t, arms = _arm_trajectory(cfg)
    clip = clip_from_joint_trajectory(cfg, t, arms, cfg.upper_joints)
    # independent FK: placo's robot at the same joints, hands in the trunk frame
    for k in (0, 7, 19):
        for name, v in zip(cfg.upper_joints, arms[k]):
            ik.robot.set_joint(name, float(v))
        ik.robot.update_kinematics()
        for s in ("left", "right"):
            rel = np.linalg.inv(ik.frame("trunk")) @ ik.frame(f"{s}_hand")
            smp = clip.sample(float(t[k]))
            assert np.allclose(smp.hands[s][:3, 3], rel[:3, 3], atol=1e-6)
            assert geodesic_angle(smp.hands[s][:3, :3], rel[:3, :3]) < 1e-6
    ik.reset()


def test_npz_roundtrip_and_interpolation(cfg, tmp_path):
    t, arms = _arm_trajectory(cfg)
    post = np.full((len(t), 4), np.nan)
    post[:, 2] = np.linspace(0.0, 0.3, len(t))
    clip = clip_from_joint_trajectory(cfg, t, arms, cfg.upper_joints, posture=post)
    path = tmp_path / "c.npz"
    clip.save(path)
    back = load_clip(path)
    with np.load(path) as z:
        assert str(z["format"]) == "strider_clip" and z["left_quat"].shape == (len(t), 4)
    for tt in (0.0, 0.33, 0.5, 1.0):
        a, b = clip.sample(tt), back.sample(tt)
        for s in ("left", "right"):
            assert np.allclose(a.hands[s], b.hands[s], atol=1e-9)
        assert np.isnan(b.posture[0]) and b.posture[2] == pytest.approx(0.3 * tt / 1.0, abs=1e-9)
    # between samples: position linear, orientation on the geodesic (angle splits proportionally)
    i = 5
    tm = 0.5 * (t[i] + t[i + 1])
    m = clip.sample(tm).hands["left"]
    assert np.allclose(m[:3, 3], 0.5 * (clip.pos["left"][i] + clip.pos["left"][i + 1]))
    R0, R1 = clip.rot["left"][i], clip.rot["left"][i + 1]
    assert geodesic_angle(R0, m[:3, :3]) == pytest.approx(geodesic_angle(m[:3, :3], R1), abs=1e-9)
    # it loops past the end
    assert np.allclose(clip.sample(1.0 + 0.33).hands["right"], clip.sample(0.33).hands["right"])


def test_bad_clip_file_names_file_and_key(cfg, tmp_path):
    bad = tmp_path / "bad.npz"
    np.savez(bad, format=np.array("strider_clip"), t=np.arange(3.0), left_pos=np.zeros((3, 3)))
    with pytest.raises(ClipError, match=r"bad\.npz.*missing keys.*right_pos"):
        load_clip(bad)
    wrong = tmp_path / "wrong.npz"
    np.savez(wrong, format=np.array("other"), t=np.arange(2.0), left_pos=np.zeros((2, 3)), left_quat=np.zeros((2, 4)), right_pos=np.zeros((2, 3)), right_quat=np.zeros((2, 4)))
    with pytest.raises(ClipError, match="'format'"):
        load_clip(wrong)


@pytest.mark.parametrize("name", PROCEDURAL_CLIPS)
def test_procedural_clips_are_reachable(cfg, ik, name):
    clip = procedural_clip(name, cfg)
    assert clip.duration >= 2.0 and np.allclose(np.diff(clip.t), 1.0 / 50.0)
    ik.reset()
    TL, TR = ik.frame("left_foot"), ik.frame("right_foot")
    moved = 0.0
    for tt in np.linspace(0.0, clip.duration, 9):
        smp = clip.sample(float(tt))
        r = ik.solve(IKTargets(TL, TR, hands={s: HandTarget(T, "torso") for s, T in smp.hands.items()}))
        for s in ("left", "right"):
            assert r.residuals[f"{s}_hand"].position < 0.01, (name, tt, s)
            assert r.residuals[f"{s}_hand"].orientation < np.deg2rad(5.0), (name, tt, s)
        moved = max(moved, float(np.linalg.norm(smp.hands["right"][:3, 3] - clip.pos["right"][0])))
    assert moved > 0.08  # the clip actually moves the hands
    if name == "bullet_dodge":
        p = np.array([clip.sample(float(tt)).posture for tt in np.linspace(0, clip.duration, 50)])
        assert np.all(np.isnan(p[:, 0])) and np.nanmax(np.abs(p[:, 3])) > 0.3
