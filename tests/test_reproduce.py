"""`strider-plan reproduce`: Table III on a small sample; the per-wrist metrics Table II pools; the
pooling, caching and Table I / Fig. 3 machinery on constructed records and run folders (nothing
is simulated or trained here: fast)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from strider_plan.errors import UserError
from strider_plan.experts.sweep import SeedJob
from strider_plan.frames import rot_z
from strider_plan.reproduce import ablation, evaluate, table2
from strider_plan.reproduce.table3 import criteria_by_terrain, markdown
from strider_plan.sim.command import CommandFrame
from strider_plan.sim.metrics import MetricsRecorder, Sample, wrist_errors, wrist_stats

ROOT = Path(__file__).resolve().parents[1]


def test_table3_slope_is_admitted_by_c2_and_stairs_by_c1() -> None:
    rows = {r.terrain: r for r in criteria_by_terrain("planar", n=2000, seed=1)}
    assert rows["slope"].c1 == 0.0 and rows["slope"].accepted > 0.95 and rows["slope"].by_c2_only > 0.95
    assert rows["stairs"].by_c1 == 1.0 and 0.0 < rows["stairs"].accepted < 0.5
    paper = {r.terrain: r for r in criteria_by_terrain("paper", n=2000, seed=1)}
    assert paper["stairs"].accepted > rows["stairs"].accepted  # the literal C2 admits soles across a nosing
    assert "| slope | planar |" in markdown(list(rows.values()))


# ------------------------------------------------------------------ Table II: the metrics


def _hand_sample(t: float, err_left: float, err_right: float, yaw_left: float = 0.0, targets: bool = True) -> Sample:
    hp = np.array([[0.3, 0.2, 1.0], [0.3, -0.2, 1.0]])
    cmd = CommandFrame(t=t, command=np.zeros(15), phase=np.zeros(2), mode="stand", hand_pos=hp if targets else None, hand_R=np.stack([np.eye(3)] * 2) if targets else None)
    return Sample(
        t=t,
        contact=np.ones(2, bool),
        foot_pos=np.zeros((2, 3)),
        foot_yaw=np.zeros(2),
        height=0.75,
        rpy_torso=np.zeros(3),
        vel_xy=np.zeros(2),
        hand_pos=hp + np.array([[err_left, 0, 0], [0, err_right, 0]]),
        hand_R=np.stack([rot_z(yaw_left), np.eye(3)]),
        command=cmd,
    )


def test_wrist_errors_are_kept_per_hand_with_p95_and_orientation() -> None:
    rec = MetricsRecorder()
    for k in range(20):
        rec.add(_hand_sample(0.02 * k, 0.01 * (k + 1), 0.02, yaw_left=0.1))  # left 1..20 cm, right 2 cm
    rec.add(_hand_sample(0.5, 0.5, 0.5, targets=False))  # no hand targets: not counted
    we = wrist_errors(rec.samples)
    assert we["left"]["pos_cm"] == pytest.approx(np.arange(1, 21))
    assert we["right"]["pos_cm"] == pytest.approx(np.full(20, 2.0))
    assert we["left"]["ori_deg"] == pytest.approx(np.full(20, np.degrees(0.1)))
    left = wrist_stats(we["left"]["pos_cm"], we["left"]["ori_deg"])
    assert left["n"] == 20 and left["pos_mae_cm"] == pytest.approx(10.5) and left["pos_median_cm"] == pytest.approx(10.5)
    assert left["pos_p95_cm"] == pytest.approx(np.percentile(np.arange(1, 21), 95)) and left["ori_mae_deg"] == pytest.approx(np.degrees(0.1))
    doc = rec.report([], fell=False, fall_time=None)
    assert doc["wrists"]["right"]["pos_mae_cm"] == pytest.approx(2.0) and doc["wrists"]["right"]["ori_mae_deg"] == pytest.approx(0.0)
    assert len(doc["wrist_errors"]["left"]["pos_cm"]) == 20
    # the summary pools both hands from the same errors
    both = np.concatenate([we["left"]["pos_cm"], we["right"]["pos_cm"]])
    assert doc["summary"]["wrist_pos_mae_cm"] == pytest.approx(both.mean()) and doc["summary"]["wrist_pos_p95_cm"] == pytest.approx(np.percentile(both, 95))
    assert wrist_stats(np.zeros(0), np.zeros(0)) == {"n": 0, "pos_mae_cm": None, "pos_median_cm": None, "pos_p95_cm": None, "ori_mae_deg": None}


def _record(scen: str, lower: str, upper: str, left: list[float], right: list[float], fell: bool = False) -> dict:
    return {
        "scenario": scen,
        "seed": 0,
        "lower": lower,
        "upper": upper,
        "fell": fell,
        "wrist_errors": {"left": {"pos_cm": left, "ori_deg": [1.0] * len(left)}, "right": {"pos_cm": right, "ori_deg": [2.0] * len(right)}},
    }


def test_table2_pools_samples_over_runs_and_lists_failures() -> None:
    pairs = [("expert", "expert")]
    recs = [
        _record("bullet_dodge", "expert", "expert", [1.0, 3.0], [2.0, 2.0]),
        _record("stairs_box", "expert", "expert", [5.0], [4.0], fell=True),
        {"scenario": "stairs_box", "seed": 1, "lower": "expert", "upper": "expert", "error": "RuntimeError: boom"},
    ]
    rows = {(r.scenario, r.wrist): r for r in table2.wrist_rows(recs, pairs, ["bullet_dodge", "stairs_box"])}
    assert rows[("all", "left")].n == 3 and rows[("all", "left")].pos_mae_cm == pytest.approx(3.0)  # pooled samples, not runs' means
    assert rows[("all", "left")].pos_median_cm == pytest.approx(3.0) and rows[("all", "right")].ori_mae_deg == pytest.approx(2.0)
    assert rows[("stairs_box", "left")].runs == 1 and rows[("stairs_box", "left")].falls == 1 and rows[("stairs_box", "left")].failed == 1
    text = table2.markdown(list(rows.values()))
    assert "| paper (TianGong Omni), simulation | – | left | – | 22,000 | 2.67 | 1.73 | 10.32 | 7.92 |" in text
    assert table2.failures(recs) == ["- stairs_box seed 1, expert / expert: RuntimeError: boom"]
    assert "below the paper's simulation" not in table2.discussion(list(rows.values()), [9000, 9009], 1.0)  # 3 cm left is above 2.67


def test_evaluation_cache_is_reused_and_keyed_on_the_policy_files(tmp_path: Path) -> None:
    pol = tmp_path / "pol"
    pol.mkdir()
    (pol / "policy.yaml").write_text("a")
    scen = str(ROOT / "scenarios" / "bullet_dodge.yaml")
    job = SeedJob(scen, 9000, 1.0, lower=str(pol), upper="expert")
    k0 = evaluate.job_key(job)
    (pol / "policy.yaml").write_text("b")
    assert evaluate.job_key(job) != k0  # a retrained policy is evaluated again
    assert evaluate.job_key(SeedJob(scen, 9001, 1.0)) != evaluate.job_key(SeedJob(scen, 9000, 1.0))
    assert evaluate._portable(scen) == "scenarios/bullet_dodge.yaml"  # the key holds no checkout's absolute path
    job = SeedJob(scen, 9000, 1.0)
    (tmp_path / "cache").mkdir()
    (tmp_path / "cache" / f"{evaluate.job_key(job)}.json").write_text(json.dumps({"scenario": "bullet_dodge", "cached": True, "lower": "/elsewhere/expert"}))
    (rec,) = evaluate.evaluate([job], cache=tmp_path / "cache", progress=None)  # nothing runs
    assert rec["cached"] and "finished_utc" in rec  # when: the cache file's time
    assert rec["lower"] == job.lower  # made in another checkout, it answers for this job's policy
    with pytest.raises(UserError, match="no scenario"):
        evaluate.scenario_file("no_such_scenario")
    with pytest.raises(UserError, match="policy"):
        evaluate.evaluate([SeedJob(scen, 0, 1.0, lower=str(tmp_path / "missing"))], cache=None, progress=None)


# ------------------------------------------------------------------ Table I / Fig. 3: the machinery


def _plan(tmp_path: Path, **kw) -> ablation.AblationPlan:
    return ablation.AblationPlan(ROOT / "configs" / "train" / "tiny.yaml", budget=2, seeds=(0, 1), root=tmp_path, **kw)


def _fake_run(plan: ablation.AblationPlan, variant: str, seed: int, iterations: int, per_it: int = 100, per_s: float = 50.0) -> Path:
    d = plan.run_dir(variant, seed)
    d.mkdir(parents=True)
    (d / "checkpoint.pt").write_bytes(b"")
    (d / "config.yaml").write_text((ROOT / "configs" / "train" / "tiny.yaml").read_text())
    n = [per_it * (i + 1) for i in range(iterations)]
    curves = [{"rollout/reward_per_tick": 1.0 + i, "rollout/e2d_mm": 45.0 - i, "rollout/e3d_mm": 50.0 - i} for i in range(iterations)]
    rows = [{"iteration": i, "expert_prob": 1.0, "samples": n[i], "wall_s": n[i] / per_s, **curves[i]} for i in range(iterations)]
    if iterations >= plan.budget:
        rows.append({"iteration": iterations, "loss/final": 0.1, "samples": per_it * iterations, "wall_s": per_it * iterations / per_s})  # final fit
    (d / "metrics.jsonl").write_text("".join(json.dumps(r) + "\n" for r in rows))
    return d


def test_ablation_runs_differ_in_variant_and_seed_only(tmp_path: Path) -> None:
    plan = _plan(tmp_path)
    a, b = plan.run_config("ldppo", 0), plan.run_config("no_ppo", 1)
    assert (a.variant, a.seed, a.iterations, b.variant, b.seed) == ("ldppo", 0, 2, "no_ppo", 1)
    assert a.model_dump(exclude={"variant", "seed"}) == b.model_dump(exclude={"variant", "seed"})
    assert plan.run_dir("no_ppo", 1) == tmp_path / "tiny_2it" / "no_ppo_s1"
    with pytest.raises(UserError, match="unknown variant"):
        _plan(tmp_path, variants=("ldppo", "no_critic"))
    with pytest.raises(UserError, match="budget"):
        ablation.AblationPlan(plan.config, 0, (0,), root=tmp_path)


def test_finished_runs_are_reused_and_the_rest_estimated_from_samples_per_second(tmp_path: Path) -> None:
    plan = _plan(tmp_path, variants=("ldppo", "no_latent"))
    d = _fake_run(plan, "ldppo", 0, 2)  # done (with its final fit) and exported
    (d / "policy").mkdir()
    (d / "policy" / "policy.yaml").write_text("")
    _fake_run(plan, "ldppo", 1, 1)  # stopped after one iteration: resumed
    states = {(s.variant, s.seed): s.status for s in ablation.plan_runs(plan)}
    assert states == {("ldppo", 0): "done", ("ldppo", 1): "partial", ("no_latent", 0): "missing", ("no_latent", 1): "missing"}
    rate = ablation.measured_rate(plan)
    assert rate is not None and rate[0] == pytest.approx(100.0) and rate[1] == pytest.approx(50.0)
    assert ablation.estimate_s(plan, ablation.plan_runs(plan), rate) == pytest.approx((1 + 2 + 2) * 100 / 50.0)
    assert ablation.estimate_s(plan, ablation.plan_runs(plan), None) is None
    lines: list[str] = []
    fails = ablation.ensure_runs(plan, train=False, progress=lines.append)
    assert any("about 0.2 min" in x for x in lines)  # 10 s, printed before anything would train
    assert set(fails) == {("ldppo", 1), ("no_latent", 0), ("no_latent", 1)} and "--no-train" in fails[("ldppo", 1)]
    ablation._record_failure(plan, ablation.run_state(plan, "no_latent", 0), "failed: RuntimeError: boom")
    assert ablation.ensure_runs(plan, train=False, progress=lines.append)[("no_latent", 0)].endswith("its last training failed: RuntimeError: boom")


def test_table1_means_and_spread_over_training_seeds(tmp_path: Path) -> None:
    plan = _plan(tmp_path, variants=("ldppo",), eval_seeds=(9000,))
    recs = []
    for seed, e2d, h in ((0, 10.0, 2.0), (1, 30.0, 4.0)):
        pol = str(plan.run_dir("ldppo", seed) / "policy")
        recs.append({"scenario": "stepping_stones", "seed": 9000, "lower": pol, "fell": False, "summary": {"e2d_mm_mean": e2d, "e3d_mm_mean": e2d + 1, "height_mae_cm": 99.0}})
        recs.append({"scenario": "bullet_dodge", "seed": 9000, "lower": pol, "fell": seed == 1, "summary": {"e2d_mm_mean": 500.0, "height_mae_cm": h, "roll_mae_deg": None}})
    (row,) = ablation.variant_rows(plan, recs, {})
    assert row.seeds == (0, 1) and row.runs == 4 and row.falls == 1
    assert row.mean["e2d_mm_mean"] == pytest.approx(20.0) and row.spread["e2d_mm_mean"] == pytest.approx(np.std([10, 30], ddof=1))  # stones only
    assert row.mean["height_mae_cm"] == pytest.approx(3.0) and row.mean["roll_mae_deg"] is None  # posture from bullet_dodge only
    text = ablation.markdown([row])
    assert "| ldppo | ✓ | ✓ | ✓ | ✓ | this simulation (G1, MuJoCo) | 0, 1 | 1 / 4 | 20.0 ± 14.1 |" in text
    assert "| paper, real robot | – | – | 113.2 | 136.6 | 3.428 |" in text
    (row,) = ablation.variant_rows(plan, recs, {("ldppo", 1): "training failed: X"})
    assert row.seeds == (0,) and row.spread["e2d_mm_mean"] is None and row.failed == ("seed 1: training failed: X",)


def test_fig3_plots_the_runs_metrics(tmp_path: Path) -> None:
    plan = _plan(tmp_path, variants=("ldppo", "no_dagger"))
    _fake_run(plan, "ldppo", 0, 2)
    _fake_run(plan, "no_dagger", 0, 2)
    png, missing = ablation.plot_fig3(plan, tmp_path / "fig3.png")
    assert png.stat().st_size > 1000 and missing == ["ldppo seed 1", "no_dagger seed 1"]


def test_reproduce_cli_rejects_bad_input(capsys) -> None:
    from strider_plan.cli import main

    assert main(["reproduce", "table2", "--seeds", "0"]) == 2
    assert "--seeds must be >= 1" in capsys.readouterr().err
    assert main(["reproduce", "table1", "--config", "no/such.yaml", "--no-train"]) == 2
    assert "no training config" in capsys.readouterr().err
    assert main(["reproduce", "table1", "--variants", "ldppo,bogus", "--no-train"]) == 2
    assert "unknown variant" in capsys.readouterr().err


@pytest.mark.slow
def test_table1_trains_a_missing_run_on_the_tiny_config_and_then_reuses_it(tmp_path: Path) -> None:
    plan = ablation.AblationPlan(ROOT / "configs" / "train" / "tiny.yaml", budget=1, seeds=(0,), variants=("no_ppo",), root=tmp_path)
    lines: list[str] = []
    assert ablation.ensure_runs(plan, progress=lines.append) == {}
    (state,) = ablation.plan_runs(plan)
    assert state.status == "done" and (state.path / "policy" / "policy.onnx").is_file()
    lines.clear()
    assert ablation.ensure_runs(plan, progress=lines.append) == {}  # reused: nothing trains
    assert not any("trained" in x for x in lines) and "1 of 1 finished" in lines[0]


def test_provenance_names_the_code_and_when_the_runs_were_made() -> None:
    recs = [{"code": "abc1234", "finished_utc": "2026-12-18 12:00"}, {"finished_utc": "2026-12-18 12:30"}, {"error": "X: y"}]
    text = evaluate.provenance(recs)
    assert text.startswith("2 runs (1 failed), finished 2026-12-18 12:00 – 2026-12-18 12:30 UTC") and "abc1234 (1)" in text and "unrecorded" in text
