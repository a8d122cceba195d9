"""The shared job runner on tiny jobs: order, a raising job recorded, a dying worker, progress."""

import os

import pytest

from strider_plan.jobs import JobResult, PoolConfig, run_jobs


def square_or_fail(x: int) -> int:
    if x == 3:
        raise ValueError("no plan for 3")
    return x * x


def die_on_two(x: int) -> int:
    if x == 2:
        os._exit(7)
    return x


def pid_of(_: int) -> int:
    return os.getpid()


def test_a_raising_job_is_a_failed_result_and_the_others_run() -> None:
    seen: list[JobResult] = []
    res = run_jobs(square_or_fail, list(range(6)), PoolConfig(workers=2), progress=seen.append)
    assert [r.index for r in res] == list(range(6))
    assert [r.value for r in res if r.ok] == [0, 1, 4, 16, 25]
    bad = res[3]
    assert not bad.ok and bad.value is None and bad.error == "ValueError: no plan for 3" and "square_or_fail" in bad.traceback
    assert sorted(r.index for r in seen) == list(range(6))


def test_a_dying_worker_is_recorded_and_costs_no_other_job() -> None:
    res = run_jobs(die_on_two, [0, 1, 2, 3, 4], PoolConfig(workers=2))
    assert [r.value for r in res] == [0, 1, None, 3, 4]
    assert res[2].error.startswith("BrokenProcessPool")


def test_fresh_process_per_job_or_reused_workers() -> None:
    fresh = run_jobs(pid_of, [0, 1, 2], PoolConfig(workers=1))
    assert len({r.value for r in fresh}) == 3
    reused = run_jobs(pid_of, [0, 1, 2], PoolConfig(workers=1, fresh_process=False))
    assert len({r.value for r in reused}) == 1


def test_bad_config_names_the_field() -> None:
    with pytest.raises(ValueError, match=r"PoolConfig\.workers"):
        PoolConfig(workers=0)
    with pytest.raises(ValueError, match=r"PoolConfig\.start_method"):
        PoolConfig(start_method="fork")  # type: ignore[arg-type]  (the point: a bad value)


@pytest.mark.slow
def test_ray_backend_gives_the_local_results() -> None:
    pytest.importorskip("ray")
    res = run_jobs(square_or_fail, list(range(6)), PoolConfig(workers=2, backend="ray", batch=2))
    assert [r.value for r in res] == [0, 1, 4, None, 16, 25] and res[3].error == "ValueError: no plan for 3"


def test_a_failed_seed_run_is_reported_not_counted() -> None:
    from strider_plan.experts.sweep import METRICS, SeedJob, SeedResult, format_table, summarize

    ok = SeedResult("flat_walk", 0, False, None, None, 4.0, 1.0, 3, 3, dict.fromkeys(METRICS, 1.0), {"lower": 2.0, "upper": 1.0}, 200)
    bad = SeedResult.failed("flat_walk", SeedJob("flat_walk", 1, 1.0), JobResult(1, None, "RuntimeError: planner: no_plan"))
    s = summarize([ok, bad])["flat_walk"]
    assert (s["runs"], s["failed"], s["failed_seeds"], s["falls"], s["e2d_mm"]) == (1, 1, [1], 0, 1.0)
    text = format_table(summarize([ok, bad]), 1.0, [ok, bad])
    assert "failed: flat_walk seed 1: RuntimeError: planner: no_plan" in text


def test_a_run_that_reached_the_contact_cap_is_named() -> None:
    from dataclasses import replace

    from strider_plan.experts.sweep import METRICS, SeedResult, format_table, summarize

    ok = SeedResult("rough", 0, False, None, None, 4.0, 1.0, 3, 3, dict.fromkeys(METRICS, 1.0), None, 200)
    capped = replace(ok, seed=1, contact_cap_ticks=12)
    s = summarize([ok, capped])["rough"]
    assert s["contact_cap_seeds"] == [1] and s["falls"] == 0
    assert "contact cap reached (contacts dropped): seeds [1]" in format_table(summarize([ok, capped]), 1.0, [ok, capped])
    assert "contact cap" not in format_table(summarize([ok]), 1.0, [ok])
