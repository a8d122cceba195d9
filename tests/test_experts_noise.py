"""The experts from noisy resets (the runner's seeded reset noise) and the seeds sweep.

The seeds here fell before the fixes they name (flat_walk, reset noise ×1.0):
seed 6 at 2.4 s (the walk's first swing lifted 0.04 s after the walk command, the DCM still
between the feet) and at 14.3 s; seed 5 at 8.7 s (walking step adaptation counting the ankle's
share of the DCM correction twice: a growing period-2 oscillation of the stance width).
"""

from __future__ import annotations

from pathlib import Path

import pytest

from strider_plan.experts.sweep import SeedJob, format_table, run_job, summarize

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"


def _run(name: str, seed: int, noise: float, duration: float | None):
    from strider_plan.sim.runner import RunOptions, run

    return run(SCENARIOS / f"{name}.yaml", RunOptions(lower="expert", upper="expert", seed=seed, reset_noise=noise, progress=False, duration=duration))


@pytest.mark.slow
def test_flat_walk_noisy_start_seed6():
    """Walk start from a noisy reset: the first swing waits for the weight shift (fell at 2.4 s)."""
    res = _run("flat_walk", 6, 1.0, 4.0)
    assert not res.report["fell"], (res.report["fall_time_s"], res.report["fall_reason"])
    assert res.report["sim_time_s"] >= 3.9


@pytest.mark.slow
def test_flat_walk_noisy_seed5_step_adaptation():
    """10 s of walking from a noisy reset (fell at 8.7 s with the double-counted adaptation)."""
    res = _run("flat_walk", 5, 1.0, 10.0)
    assert not res.report["fell"], (res.report["fall_time_s"], res.report["fall_reason"])
    assert res.report["summary"]["vel_err_mean"] < 0.3


@pytest.mark.slow
def test_stepping_stones_noisy_seed1():
    """Stepping stones from a noisy reset: no fall, touchdown targets met. Seed 1 fell (3.4–12 s)
    without the pelvis-height acceleration bound while swinging (the reach cap's fast pelvis drop
    took the normal force and the lateral CoM authority with it) on the plans of a05ce79."""
    res = _run("stepping_stones", 1, 1.0, None)
    s = res.report["summary"]
    assert not res.report["fell"], (res.report["fall_time_s"], res.report["fall_reason"])
    assert s["steps_touched"] >= 8
    assert s["e2d_mm_mean"] <= 10.0 and s["e3d_mm_mean"] <= 15.0


def test_sweep_job_and_summary():
    """One sweep job (a short scenario run) gives the figures the table prints."""
    r = run_job(SeedJob(str(SCENARIOS / "flat_walk.yaml"), 0, 0.0, duration=3.0))
    assert r.ticks > 0 and r.expert_cpu_ms_per_tick is not None
    assert set(r.expert_cpu_ms_per_tick) == {"lower", "upper"}
    assert not r.fell
    summ = summarize([r])
    assert summ["flat_walk"]["falls"] == 0 and summ["flat_walk"]["runs"] == 1
    assert summ["flat_walk"]["vel_err"] is not None
    table = format_table(summ, 0.0)
    assert "flat_walk" in table and "0/1" in table


def test_sweep_unknown_scenario_is_a_clear_error():
    with pytest.raises(FileNotFoundError, match="no scenario file"):
        run_job(SeedJob("no_such_scenario", 0, 1.0))


@pytest.mark.slow
def test_bullet_dodge_noisy_seed6_closing_step():
    """bullet_dodge from seed 6 (reset noise ×1.0) fell at 16.8 s in the plan's closing step: the
    double support's DCM transfer onto the front foot stalled sideways and the rear foot lifted
    with a 0.1 m lateral error. A lift-off gate (``PhaseParams.max_lift_delay`` 0.3) held that
    lift-off until the transfer was done; without the gate (the command's phase clock) it fell at
    16.56 s, and with the softer leg and waist gains and orientation weights of Session 15 it
    passes on the clock. Run in a fresh process (``run_sweep``) so that OMPL takes the seed."""
    from strider_plan.experts.sweep import run_sweep

    (r,) = run_sweep(["bullet_dodge"], [6], 1.0, workers=1, scenario_dir=str(SCENARIOS))
    assert not r.fell, r.fall_time_s
    assert r.steps_touched == r.steps_commanded
    assert r.metrics["e2d_mm_mean"] <= 10.0
