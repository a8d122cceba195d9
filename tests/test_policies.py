"""The shipped policies under policies/: they load through their cards, their two formats agree, and
they run on the robot (seconds of wall time)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from strider_plan.robots import load_robot_config
from strider_plan.scenario import Scenario
from strider_plan.sim.card import load_card
from strider_plan.sim.loaders import OnnxPolicy, TorchScriptPolicy, load_policy
from strider_plan.sim.runner import RunOptions, run

ROOT = Path(__file__).resolve().parents[1]
POLICIES = ROOT / "policies"
SHIPPED = ("upper_g1", "student_g1")


def _flat(tasks: list[dict]) -> Scenario:
    return Scenario.model_validate(
        {"name": "flat", "robot": "g1", "terrain": {"resolution": 0.02, "size": [6.0, 4.0], "origin": [-1.0, -2.0], "features": []}, "start": [0.0, 0.0, 0.0], "tasks": tasks}
    )


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_policy_loads_and_its_torchscript_and_onnx_agree(name: str) -> None:
    cfg = load_robot_config("g1")
    folder = POLICIES / name
    onnx = load_policy(folder, cfg)
    assert isinstance(onnx, OnnxPolicy)  # the card runs the ONNX graph
    card = load_card(folder / "policy.yaml")
    ts = TorchScriptPolicy(onnx.bound, folder / "policy.pt")
    assert card.observation.history == 6 and set(ts.bound.joints) == set(cfg.upper_joints if card.role == "upper" else cfg.lower_joints)
    rng = np.random.default_rng(0)
    for _ in range(5):
        obs = rng.standard_normal(ts.bound.obs.size) * 0.2
        np.testing.assert_allclose(ts.act(obs, None), onnx.act(obs, None), atol=1e-5)


def test_shipped_upper_policy_tracks_a_clip_without_a_fall() -> None:
    scen = _flat([{"type": "clip", "clip": {"procedural": "wave", "duration": 3.0}}])
    res = run(scen, RunOptions(lower="expert", upper=str(POLICIES / "upper_g1"), progress=False))
    s = res.report["summary"]
    assert not res.report["fell"]
    assert s["wrist_pos_mae_cm"] < 3.0


def test_shipped_student_stands_five_seconds() -> None:
    res = run(_flat([{"type": "stand", "duration": 5.0}]), RunOptions(lower=str(POLICIES / "student_g1"), upper=str(POLICIES / "upper_g1"), progress=False))
    assert not res.report["fell"], res.report["fall_reason"]


def test_shipped_student_stands_then_walks_two_metres() -> None:
    tasks = [{"type": "stand", "duration": 5.0}, {"type": "walk", "to": [2.0, 0.0, 0.0], "speed": 0.4}, {"type": "stand", "duration": 1.0}]
    res = run(_flat(tasks), RunOptions(lower=str(POLICIES / "student_g1"), upper=str(POLICIES / "upper_g1"), progress=False))
    assert not res.report["fell"], res.report["fall_reason"]
    assert res.pelvis[-1][0] - res.pelvis[0][0] > 1.8, f"walked {res.pelvis[-1][0] - res.pelvis[0][0]:.2f} m of 2"


def test_bench_policies_times_the_pair_beside_the_experts_and_alone() -> None:
    """`strider-plan bench policies`: every figure is measured (a few ticks), interleaved with the
    experts and replayed alone on the same observations."""
    from strider_plan.learning.bench import run_bench

    ms = run_bench(str(ROOT / "scenarios" / "flat_walk.yaml"), "student_g1", "upper_g1", 5)
    assert ms["ticks"] == 5.0
    for key in ("student_act", "upper_act", "student_alone", "upper_alone", "expert_lower", "expert_upper", "observations"):
        assert ms[key] > 0.0, key
    assert ms["learned_alone_ms"] == pytest.approx(ms["student_alone"] + ms["upper_alone"])
