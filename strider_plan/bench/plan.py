"""`strider-plan bench plan`: every planner on every problem of a generated suite.

Each job is one problem, run by :mod:`strider_plan.jobs` in a fresh process (forked from a
forkserver, or from a Ray actor's, that has imported OMPL and the planner once): it builds the
problem's terrain model and runs every planner `trials` times, in a fixed order, each plan a new
query (OMPL seeded with the job's seed, the goal's cost-to-go field built again). Results
therefore do not depend on which worker ran which job, so the local process backend and the Ray
backend give identical statuses, steps and footholds (times differ, they are measured). Planning time is per plan on one core (each job is single-threaded),
excluding the per-map terrain model, which is reported separately (`prep_ms`): wall time
(`time_*`, the plan's own `planning_time_s`) and process CPU time (`cpu_*`), which a busy
machine inflates less. Times are over the solvable problems. The bench runs the planners with
`clock="cpu"`, so their time limits (and so their outcomes) do not depend on the machine's load.

The process's first plan (the first planner's, the same query) is timed apart as the *cold* plan
(`cold_cpu_ms`): after the fork it pays page faults and cold caches (about 2 ms) that a
long-lived planner (the page, a robot) does not. Before this split it was the first planner's
figure while the planners after it ran warm, which favoured them.

Every planned foothold is re-checked with `verify_plan` (step model, filter, swing) against its
stance foot; `valid_footholds_rate` must be 1.
"""

from __future__ import annotations

import argparse
import json
import os
import time
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from ..jobs import JobResult, PoolConfig, run_jobs
from .plan_suite import SUITES, Problem, generate_suite, start_stance

DEFAULT_PLANNERS = ("rrtconnect", "rrtstar", "bitstar", "astar")
#: The baseline that time and step ratios are taken against.
BASELINE = "astar"


def run_problem(problem: Problem, planners: tuple[str, ...], trials: int, time_limit: float, seed: int) -> dict:
    """All planners on one problem, in this process (call it in a fresh one: OMPL's seed is global)."""
    from ..planning.ompl_body import seed_ompl
    from ..planning.plan import FootstepPlan, final_stance
    from ..planning.planner import FootstepPlanner, PlannerParams, verify_plan
    from ..scenario import parse_scenario

    scen = parse_scenario(problem.scenario)
    t0 = time.perf_counter()
    planner = FootstepPlanner.from_scenario(scen, PlannerParams(time_limit=time_limit, clock="cpu"))
    prep = planner.terrain.build_time_s
    start = start_stance(planner, problem)
    out: dict[str, Any] = {
        "name": problem.name,
        "category": problem.category,
        "twin_of": problem.twin_of,
        "solvable": problem.solvable,
        "length_m": problem.length,
        "prep_ms": prep * 1e3,
        "build_ms": (time.perf_counter() - t0) * 1e3,
        "results": {},
    }
    seed_ompl(seed)
    c0 = time.process_time()
    planner.plan(start, problem.goal, planner=planners[0])  # the process's first plan: cold
    out["cold_cpu_ms"] = (time.process_time() - c0) * 1e3
    for name in planners:
        runs = []
        plans = []
        for _ in range(trials):
            planner.terrain.forget_queries()  # each timed plan a new query: its goal's field built again
            seed_ompl(seed)
            c0 = time.process_time()
            p = planner.plan(start, problem.goal, planner=name)
            cpu = time.process_time() - c0
            plans.append(p)
            problems = verify_plan(p, planner.checker)
            runs.append(
                {
                    "status": p.status,
                    "time_ms": p.planning_time_s * 1e3,
                    "cpu_ms": cpu * 1e3,
                    "steps": len(p.steps),
                    "invalid_steps": len(problems),
                    "fallback": "fallback" in p.message,
                    "footholds": [[s.side, round(s.x, 4), round(s.y, 4), round(s.yaw, 4)] for s in p.steps],
                    "message": p.message[:300],
                }
            )
        first = runs[0]
        if first["status"] == "solved" and first["steps"] >= 2:  # replan from the stance half-way along the plan
            p0 = plans[0]
            k = len(p0.steps) // 2
            mid = final_stance(FootstepPlan(p0.start, p0.steps[:k], "solved", 0.0))
            c0 = time.process_time()
            rp = planner.replan(mid, problem.goal, next_side=p0.steps[k].side, planner=name)
            first["replan"] = {"status": rp.status, "cpu_ms": (time.process_time() - c0) * 1e3, "time_ms": rp.planning_time_s * 1e3, "invalid_steps": len(verify_plan(rp, planner.checker))}
        out["results"][name] = runs
    return out


def _job(args: tuple) -> dict:
    return run_problem(*args)


#: Modules a job needs, imported once by the forkserver (or Ray actor) the jobs' processes fork from.
PRELOAD = ("strider_plan.planning.ompl_body", "strider_plan.planning.planner", "ompl.base", "ompl.geometric")


def _job_seed(base: int, index: int) -> int:
    return (base * 1_000_003 + index * 7919 + 1) % (2**31 - 1)


def run_suite(problems: list[Problem], planners: tuple[str, ...], trials: int, time_limit: float, seed: int, pool: PoolConfig, progress: Callable[[dict], None] | None = None) -> list[dict]:
    """Every problem as one job of :func:`strider_plan.jobs.run_jobs`, each in a fresh process (OMPL
    takes its seed only before its first draw), on the local pool or Ray actors. A job that raised is
    a record with its ``error`` (and no ``results``); the others are :func:`run_problem`'s."""
    jobs = [(pr, planners, trials, time_limit, _job_seed(seed, i)) for i, pr in enumerate(problems)]

    def record(r: JobResult) -> dict:
        if r.ok:
            return r.value
        pr = problems[r.index]
        return {"name": pr.name, "category": pr.category, "solvable": pr.solvable, "length_m": pr.length, "error": r.error, "results": {}}

    def report(r: JobResult) -> None:
        if progress is not None:
            progress(record(r))

    cfg = replace(pool, fresh_process=True, preload=pool.preload or PRELOAD)
    return [record(r) for r in run_jobs(_job, jobs, cfg, report)]


# ---------------------------------------------------------------------------- metrics


def summarize(results: list[dict], planners: tuple[str, ...]) -> dict:
    """Per-planner metrics over the suite (see the module docstring and the issue's JSON keys)."""
    crashed = [r for r in results if "error" in r]
    all_results, results = results, [r for r in results if "error" not in r]
    best: dict[str, int] = {}
    for r in results:
        counts = [run["steps"] for name in planners for run in r["results"][name][:1] if run["status"] == "solved"]
        if counts:
            best[r["name"]] = min(counts)
    by_name = {r["name"]: r for r in results}
    out: dict[str, dict] = {}
    for name in planners:
        solv = [r for r in results if r["solvable"]]
        unsolv = [r for r in results if not r["solvable"]]
        n_solv = sum(r["solvable"] for r in all_results)  # a crashed solvable problem is a failure

        def first(r: dict, name: str = name) -> dict:
            return r["results"][name][0]

        solved = [r for r in solv if first(r)["status"] == "solved"]
        times = [run["time_ms"] for r in solv for run in r["results"][name]]
        cpu = [run["cpu_ms"] for r in solv for run in r["results"][name]]
        steps = [first(r)["steps"] for r in solved]
        all_steps = sum(run["steps"] for r in results for run in r["results"][name] if run["status"] == "solved")
        invalid = sum(run["invalid_steps"] for r in results for run in r["results"][name] if run["status"] == "solved")
        ratio_best = [first(r)["steps"] / best[r["name"]] for r in solved if best.get(r["name"])]
        n_unsolv = len(all_results) - n_solv
        m = {
            "success_rate": len(solved) / max(1, n_solv),
            "no_plan_correct_rate": sum(first(r)["status"] == "no_plan" for r in unsolv) / n_unsolv if n_unsolv else float("nan"),
            "crashes": len(crashed),
            "false_solved": sum(first(r)["status"] == "solved" for r in unsolv),
            "timeouts": sum(first(r)["status"] == "timeout" for r in results),
            "valid_footholds_rate": 1.0 - invalid / all_steps if all_steps else 1.0,
            "time_p50_ms": float(np.percentile(times, 50)) if times else float("nan"),
            "time_p95_ms": float(np.percentile(times, 95)) if times else float("nan"),
            "cpu_p50_ms": float(np.percentile(cpu, 50)) if cpu else float("nan"),
            "cpu_p95_ms": float(np.percentile(cpu, 95)) if cpu else float("nan"),
            "steps_mean": float(np.mean(steps)) if steps else float("nan"),
            "step_ratio_to_best": float(np.mean(ratio_best)) if ratio_best else float("nan"),
            "fallback_rate": float(np.mean([first(r)["fallback"] for r in solv])) if solv else 0.0,
        }
        # Noisy-start twins against their nominal-start problems: the correct outcome of each
        # (solved where solvable, no_plan where not).
        twins = [r for r in results if r.get("twin_of") in by_name]
        if twins:
            right = lambda r, first=first: first(r)["status"] == ("solved" if r["solvable"] else "no_plan")  # noqa: E731
            m["noisy_correct_rate"] = float(np.mean([right(r) for r in twins]))
            m["nominal_twin_correct_rate"] = float(np.mean([right(by_name[r["twin_of"]]) for r in twins]))
            m["noisy_twins"] = len(twins)
        if name == planners[0]:
            cold = [r["cold_cpu_ms"] for r in solv if "cold_cpu_ms" in r]
            if cold:
                m["cold_cpu_p50_ms"], m["cold_cpu_p95_ms"] = float(np.percentile(cold, 50)), float(np.percentile(cold, 95))
        rep = [first(r)["replan"] for r in solv if "replan" in first(r)]
        if rep:
            m["replan_success_rate"] = float(np.mean([x["status"] == "solved" for x in rep]))
            m["replan_cpu_p50_ms"] = float(np.percentile([x["cpu_ms"] for x in rep], 50))
            m["replan_cpu_p95_ms"] = float(np.percentile([x["cpu_ms"] for x in rep], 95))
            m["replan_invalid_steps"] = int(sum(x["invalid_steps"] for x in rep))
        if BASELINE in planners:
            both = [r for r in solv if first(r)["status"] == "solved" and r["results"][BASELINE][0]["status"] == "solved"]
            if both:
                m["time_ratio_to_astar"] = float(np.median([np.median([x["time_ms"] for x in r["results"][name]]) / np.median([x["time_ms"] for x in r["results"][BASELINE]]) for r in both]))
                m["step_ratio_to_astar"] = float(np.mean([first(r)["steps"] / r["results"][BASELINE][0]["steps"] for r in both]))
                m["both_solved"] = len(both)
        out[name] = m
    return out


def table(summary: dict, results: list[dict]) -> str:
    prep = [r["prep_ms"] for r in results if "prep_ms" in r]
    n_s = sum(r["solvable"] for r in results)
    crashes = sum("error" in r for r in results)
    head = (
        f"{len(results)} problems ({n_s} solvable, {len(results) - n_s} unsolvable, {crashes} crashed); terrain model (once per map) "
        f"p50 {np.median(prep) if prep else float('nan'):.0f} ms, p95 {np.percentile(prep, 95) if prep else float('nan'):.0f} ms\n"
    )
    cols = ["planner", "success", "no_plan ok", "valid fh", "p50 ms", "p95 ms", "cpu p50", "cpu p95", "steps", "÷best", "t÷A*", "steps÷A*", "timeouts", "fallback"]
    rows = [cols]
    for name, m in summary.items():
        rows.append(
            [
                name,
                f"{m['success_rate']:.1%}",
                f"{m['no_plan_correct_rate']:.1%}",
                f"{m['valid_footholds_rate']:.1%}",
                f"{m['time_p50_ms']:.1f}",
                f"{m['time_p95_ms']:.1f}",
                f"{m['cpu_p50_ms']:.1f}",
                f"{m['cpu_p95_ms']:.1f}",
                f"{m['steps_mean']:.1f}",
                f"{m['step_ratio_to_best']:.3f}",
                f"{m.get('time_ratio_to_astar', float('nan')):.2f}",
                f"{m.get('step_ratio_to_astar', float('nan')):.3f}",
                str(m["timeouts"]),
                f"{m['fallback_rate']:.0%}",
            ]
        )
    w = [max(len(r[i]) for r in rows) for i in range(len(cols))]
    lines = ["  ".join(c.rjust(w[i]) if i else c.ljust(w[i]) for i, c in enumerate(r)) for r in rows]
    for name, m in summary.items():
        if "cold_cpu_p50_ms" in m:
            lines.append(f"first plan of each fresh process ({name}, the same query, cold): cpu p50 {m['cold_cpu_p50_ms']:.1f} ms, p95 {m['cold_cpu_p95_ms']:.1f} ms")
        if "noisy_twins" in m:
            lines.append(f"noisy starts ({name}, {m['noisy_twins']} twins): correct {m['noisy_correct_rate']:.1%}; the same problems from the nominal start: {m['nominal_twin_correct_rate']:.1%}")
        if "replan_cpu_p50_ms" in m:
            lines.append(
                f"replan from mid-course ({name}): success {m['replan_success_rate']:.1%}, cpu p50 {m['replan_cpu_p50_ms']:.1f} ms, "
                f"p95 {m['replan_cpu_p95_ms']:.1f} ms, invalid steps {m['replan_invalid_steps']}"
            )
    return head + "\n".join(lines)


def plot(summary: dict, results: list[dict], out: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(summary)
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    times = [[run["cpu_ms"] for r in results if r["solvable"] for run in r["results"][n]] for n in names]
    axes[0].boxplot(times, whis=(5, 95), showfliers=True)
    axes[0].set_xticks(range(1, len(names) + 1), names)
    axes[0].set_yscale("log")
    axes[0].set_ylabel("planning CPU time per plan (ms), solvable problems")
    axes[0].axhline(50, color="g", ls="--", lw=0.8, label="50 ms")
    axes[0].axhline(250, color="r", ls="--", lw=0.8, label="250 ms")
    axes[0].legend(fontsize=8)
    cats = sorted({r["category"] for r in results})
    width = 0.8 / len(names)
    for k, n in enumerate(names):
        rates = []
        for c in cats:
            rs = [r for r in results if r["category"] == c]
            good = [(r["results"][n][0]["status"] == "solved") == r["solvable"] and (r["solvable"] or r["results"][n][0]["status"] == "no_plan") for r in rs]
            rates.append(np.mean(good))
        axes[1].bar(np.arange(len(cats)) + k * width, rates, width, label=n)
    axes[1].set_xticks(np.arange(len(cats)) + 0.4, cats, rotation=60, ha="right", fontsize=7)
    axes[1].set_ylabel("correct outcome rate")
    axes[1].legend(fontsize=7)
    for n in names:
        pts = [(r["length_m"], r["results"][n][0]["cpu_ms"]) for r in results if r["solvable"] and r["results"][n][0]["status"] == "solved"]
        if pts:
            a = np.array(pts)
            axes[2].scatter(a[:, 0], a[:, 1], s=10, label=n)
    axes[2].set_yscale("log")
    axes[2].set_xlabel("course length (m)")
    axes[2].set_ylabel("planning CPU time (ms)")
    axes[2].legend(fontsize=7)
    fig.suptitle("strider-plan bench plan")
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


# ---------------------------------------------------------------------------- CLI


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--suite", default="default", choices=sorted(SUITES), help="generated suite (default: default, ≥ 100 problems)")
    p.add_argument("--seed", type=int, default=0, help="suite and OMPL seed")
    p.add_argument("--trials", type=int, default=1, help="plans per (problem, planner); times pool over trials")
    p.add_argument("--workers", type=int, default=max(1, (os.cpu_count() or 1)), help="parallel jobs (processes)")
    p.add_argument("--backend", choices=["local", "ray"], default="local")
    p.add_argument("--ray-address", default=None, help="Ray cluster address (default: start a local one)")
    p.add_argument("--planners", default=",".join(DEFAULT_PLANNERS), help="comma-separated planner names")
    p.add_argument("--time-limit", type=float, default=2.0, help="seconds per plan")
    p.add_argument("--limit", type=int, default=None, help="only the first N problems (quick looks)")
    p.add_argument("--json", default="out/bench_plan.json", help="JSON output (default out/bench_plan.json)")
    p.add_argument("--png", default="out/bench_plan.png", help="plot (default out/bench_plan.png)")


def main(args: argparse.Namespace) -> int:
    from ..errors import UserError
    from ..planning.planner import PLANNER_NAMES

    planners = tuple(s.strip() for s in args.planners.split(",") if s.strip())
    bad = [n for n in planners if n not in PLANNER_NAMES]
    if bad or not planners:
        raise UserError(f"--planners: unknown {bad}; choose from {', '.join(PLANNER_NAMES)}")
    if args.trials < 1 or args.workers < 1 or args.time_limit <= 0:
        raise UserError("--trials and --workers must be ≥ 1 and --time-limit > 0")
    problems = generate_suite(args.suite, args.seed)[: args.limit]
    done = [0]

    def progress(r: dict) -> None:
        done[0] += 1
        st = f"error: {r['error']}" if "error" in r else " ".join(f"{n}:{r['results'][n][0]['status'][:2]}" for n in planners)
        print(f"[{done[0]:3d}/{len(problems)}] {r['name']:22s} {'solvable' if r['solvable'] else 'no plan '}  {st}", flush=True)

    t0 = time.perf_counter()
    try:
        results = run_suite(problems, planners, args.trials, args.time_limit, args.seed, PoolConfig(workers=args.workers, backend=args.backend, ray_address=args.ray_address), progress)
    except RuntimeError as e:
        raise UserError(str(e)) from None
    failed = [r for r in results if "error" in r]
    ran = [r for r in results if "error" not in r]
    summary = summarize(ran, planners)
    print(table(summary, ran))
    for r in failed:
        print(f"job failed: {r['name']}: {r['error']}")
    print(f"wall time {time.perf_counter() - t0:.1f} s with {args.workers} worker(s), backend {args.backend}; {len(failed)} failed job(s)")
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps({"suite": args.suite, "seed": args.seed, "trials": args.trials, "backend": args.backend, "problems": results, "planners": summary}, indent=1))
        print(f"wrote {args.json}")
    if args.png:
        print(f"wrote {plot(summary, ran, Path(args.png))}")
    return 0
