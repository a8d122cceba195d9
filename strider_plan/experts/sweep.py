"""``strider-plan bench robustness``: a lower and an upper policy (default: the experts) over seeds of scenarios with the sim's reset noise.

Each job is one ``(scenario, seed)`` run of :func:`strider_plan.sim.runner.run` with
``--lower``/``--upper`` (a policy name or folder: a shipped policy is evaluated exactly like the
experts) and ``RunOptions.reset_noise`` = ``--reset-noise`` (the runner's
seeded reset noise, scale 1 = joints ±0.02 rad, ±0.05 rad/s, base ±0.02 m xy, ±0.05 rad yaw,
±0.05 m/s). Jobs run in a process pool (``--workers``). Per scenario it prints falls/N and the
means over the runs that define them: e_2D / e_3D at touch-down (mm), wrist position MAE (cm),
velocity-tracking error (m/s), and, where the experts run, each expert's CPU time per 50 Hz tick (lower, upper: ms of
process time inside its ``act``; a loaded machine inflates it). Timings are printed, never asserted.
"""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from strider_plan.jobs import JobResult, PoolConfig, run_jobs

if TYPE_CHECKING:
    from strider_plan.sim.runner import RunOptions

__all__ = ["SeedJob", "SeedResult", "run_job", "run_sweep", "summarize", "format_table", "add_arguments", "run_from_args"]

#: Per-run summary keys averaged per scenario (report key → column name).
METRICS: dict[str, str] = {
    "e2d_mm_mean": "e2d_mm",
    "e3d_mm_mean": "e3d_mm",
    "wrist_pos_mae_cm": "wrist_cm",
    "vel_err_mean": "vel_err",
    "height_mae_cm": "height_cm",
    "roll_mae_deg": "roll_deg",
    "pitch_mae_deg": "pitch_deg",
    "yaw_mae_deg": "yaw_deg",
}
#: The posture columns, printed together as height / roll / pitch / yaw MAE (cm, deg).
_POSTURE = ("height_cm", "roll_deg", "pitch_deg", "yaw_deg")


@dataclass(frozen=True)
class SeedJob:
    scenario: str  #: scenario name (``scenarios/<name>.yaml``) or a path to a scenario file
    seed: int
    reset_noise: float
    scenario_dir: str = "scenarios"
    duration: float | None = None  #: stop after this many seconds (None: when the command stream is done)
    lower: str = "expert"  #: lower policy: a name (strider_plan.sim.registry) or a policy folder
    upper: str = "expert"  #: upper policy: a name or a policy folder
    target_noise: float = 0.0  #: σ (rad) of the runner's per-tick noise on the lower policy's joint targets
    noise_burst: tuple[float, float, float] | None = None  #: (duration, earliest, latest start) s: the target noise only in one burst, its start drawn by the seed (None: the whole run)

    def noise_window(self) -> tuple[float, float] | None:
        """The sim-time window of this job's noise burst: its start uniform in [earliest, latest],
        from the seed's own stream (the same seed, the same window)."""
        if self.noise_burst is None:
            return None
        d, lo, hi = self.noise_burst
        t0 = float(np.random.default_rng([self.seed, NOISE_BURST_STREAM]).uniform(lo, hi))
        return (t0, t0 + d)

    def run_options(self) -> RunOptions:
        """The runner's options of this job (no progress bar, no files)."""
        from strider_plan.sim.runner import RunOptions

        return RunOptions(
            lower=self.lower,
            upper=self.upper,
            seed=self.seed,
            reset_noise=self.reset_noise,
            target_noise=self.target_noise,
            noise_window=self.noise_window(),
            progress=False,
            duration=self.duration,
        )


#: Second key of the random stream that places a job's noise burst (the first is the job's seed).
NOISE_BURST_STREAM = 0xB0257


@dataclass
class SeedResult:
    scenario: str
    seed: int
    fell: bool
    fall_time_s: float | None
    fall_reason: str | None
    sim_time_s: float
    wall_s: float
    steps_commanded: int
    steps_touched: int
    metrics: dict[str, float | None]
    expert_cpu_ms_per_tick: dict[str, float] | None  #: per role (lower, upper)
    ticks: int
    error: str | None = None  #: why the run failed (the job raised: a planner error, a simulator error); None when it ran
    contact_cap_ticks: int = 0  #: policy steps that ended with a geom pair at MuJoCo's contact cap (contacts dropped: docs/metrics.md)

    @staticmethod
    def failed(scenario: str, job: SeedJob, r: JobResult) -> SeedResult:
        """The record of a job that raised: no figures, its reason (``scenario``: the scenario's name)."""
        return SeedResult(scenario, job.seed, False, None, None, 0.0, r.wall_s, 0, 0, {}, None, 0, r.error)


def _scenario_path(job: SeedJob) -> Path:
    p = Path(job.scenario)
    if p.suffix in (".yaml", ".yml"):
        return p
    p = Path(job.scenario_dir) / f"{job.scenario}.yaml"
    if not p.is_file():
        raise FileNotFoundError(f"bench robustness: no scenario file {p} (give a name under {job.scenario_dir}/ or a .yaml path)")
    return p


def run_job(job: SeedJob) -> SeedResult:
    """One run of the job's policies (in a worker process); the experts' CPU per tick where they run."""
    from strider_plan.experts import policy as expert_policy
    from strider_plan.sim.runner import run

    t0 = time.perf_counter()
    n0 = len(expert_policy.LIVE)
    res = run(_scenario_path(job), job.run_options())
    created = expert_policy.LIVE[n0:]
    ticks = max((p.ticks for p in created), default=0)
    cpu = {role: sum(p.cpu_s for p in created if p.role == role) for role in ("lower", "upper")}
    rep, summ = res.report, res.report["summary"]
    return SeedResult(
        scenario=rep["scenario"],
        seed=job.seed,
        fell=bool(rep["fell"]),
        fall_time_s=rep.get("fall_time_s"),
        fall_reason=rep.get("fall_reason"),
        sim_time_s=float(rep["sim_time_s"]),
        wall_s=time.perf_counter() - t0,
        steps_commanded=int(summ.get("steps_commanded") or 0),
        steps_touched=int(summ.get("steps_touched") or 0),
        metrics={k: summ.get(k) for k in METRICS},
        expert_cpu_ms_per_tick={role: 1e3 * c / ticks for role, c in cpu.items()} if ticks else None,
        ticks=ticks,
        contact_cap_ticks=int(rep.get("contact_cap_ticks") or 0),
    )


#: Modules a run needs, imported once by the forkserver the runs' processes fork from.
PRELOAD = ("strider_plan.sim.runner", "strider_plan.experts.policy")


def run_sweep(
    scenarios: list[str],
    seeds: list[int],
    reset_noise: float,
    workers: int = 1,
    scenario_dir: str = "scenarios",
    lower: str = "expert",
    upper: str = "expert",
    target_noise: float = 0.0,
    noise_burst: tuple[float, float, float] | None = None,
) -> list[SeedResult]:
    """All ``(scenario, seed)`` jobs through :func:`strider_plan.jobs.run_jobs`, each in a fresh
    process (OMPL takes the run's seed only in a process that has not drawn from it yet:
    reproducible). A job that raises is a failed ``SeedResult`` with its ``error``; the sweep goes on."""
    jobs = [SeedJob(s, k, reset_noise, scenario_dir, lower=lower, upper=upper, target_noise=target_noise, noise_burst=noise_burst) for s in scenarios for k in seeds]
    from strider_plan.scenario import load_scenario

    names = {j.scenario: load_scenario(_scenario_path(j)).name for j in jobs}  # fail before starting any worker
    results = run_jobs(run_job, jobs, PoolConfig(workers=workers, preload=PRELOAD))
    return [r.value if r.ok else SeedResult.failed(names[jobs[r.index].scenario], jobs[r.index], r) for r in results]


def _mean(xs: list[float | None]) -> float | None:
    v = [float(x) for x in xs if x is not None]
    return float(np.mean(v)) if v else None


def summarize(results: list[SeedResult]) -> dict[str, dict]:
    """Per scenario: runs, falls, fall seeds, metric means over the runs that define them."""
    out: dict[str, dict] = {}
    for name in dict.fromkeys(r.scenario for r in results):
        every = [r for r in results if r.scenario == name]
        rs = [r for r in every if r.error is None]
        row = {
            "runs": len(rs),
            "failed": len(every) - len(rs),
            "failed_seeds": [r.seed for r in every if r.error is not None],
            "falls": sum(r.fell for r in rs),
            "fall_seeds": [r.seed for r in rs if r.fell],
            "steps_touched": _mean([r.steps_touched for r in rs]),
            "steps_commanded": _mean([r.steps_commanded for r in rs]),
            "contact_cap_seeds": [r.seed for r in rs if r.contact_cap_ticks],
        }
        ok = [r for r in rs if not r.fell]
        for k, col in METRICS.items():
            row[col] = _mean([r.metrics.get(k) for r in rs])
            row[f"{col}_no_fall"] = _mean([r.metrics.get(k) for r in ok])
        for role in ("lower", "upper"):
            row[f"cpu_ms_{role}"] = _mean([r.expert_cpu_ms_per_tick[role] if r.expert_cpu_ms_per_tick else None for r in rs])
        out[name] = row
    return out


def _burst_text(burst: tuple[float, float, float] | list[float] | None) -> str:
    return "" if burst is None else f" in one {burst[0]:g} s burst starting at {burst[1]:g}-{burst[2]:g} s (per seed)"


def format_table(
    summary: dict[str, dict], reset_noise: float, results: list[SeedResult] | None = None, target_noise: float = 0.0, noise_burst: tuple[float, float, float] | list[float] | None = None
) -> str:
    """The per-scenario table; with ``results``, one line per failed run and its reason."""

    def f(v: float | None, fmt: str) -> str:
        return "-" if v is None else format(v, fmt)

    lines = [
        f"reset noise x{reset_noise:g}{f'; target noise σ {target_noise:g} rad' if target_noise else ''}{_burst_text(noise_burst)}; figures: mean over all runs | over the runs that did not fall",
        f"{'scenario':<18} {'falls':>7} {'steps':>11} {'e2d_mm':>11} {'e3d_mm':>11} {'wrist_cm':>11} {'vel_err':>11} {'posture h/r/p/y':>19} {'cpu_lo_ms':>9} {'cpu_up_ms':>9}  fall seeds",
    ]
    for name, r in summary.items():

        def both(col: str, fmt: str, r: dict = r) -> str:
            return f"{f(r[col], fmt)}|{f(r[col + '_no_fall'], fmt)}"

        steps = "-" if not r["steps_commanded"] else f"{r['steps_touched']:.1f}/{r['steps_commanded']:.1f}"
        posture = "/".join(f(r.get(c), ".1f") for c in _POSTURE)  # over all runs (before their falls)
        lines.append(
            f"{name:<18} {r['falls']:>3}/{r['runs']:<3} {steps:>11} {both('e2d_mm', '.1f'):>11} {both('e3d_mm', '.1f'):>11} "
            f"{both('wrist_cm', '.2f'):>11} {both('vel_err', '.3f'):>11} {posture:>19} {f(r['cpu_ms_lower'], '.2f'):>9} {f(r['cpu_ms_upper'], '.2f'):>9}  {r['fall_seeds'] or ''}"
            + (f"  failed runs (not counted): seeds {r['failed_seeds']}" if r.get("failed") else "")
            + (f"  contact cap reached (contacts dropped): seeds {r['contact_cap_seeds']}" if r.get("contact_cap_seeds") else "")
        )
    failures = [r for r in results if r.error is not None] if results is not None else []
    lines += [f"failed: {r.scenario} seed {r.seed}: {r.error}" for r in failures]
    return "\n".join(lines)


def add_arguments(ap: argparse.ArgumentParser) -> None:
    ap.add_argument("--scenarios", default="flat_walk,stepping_stones,bullet_dodge", help="comma-separated scenario names (scenarios/NAME.yaml) or .yaml paths")
    ap.add_argument("--seeds", type=int, default=10, help="seeds 0 .. N-1")
    ap.add_argument("--seed0", type=int, default=0, help="first seed")
    ap.add_argument("--reset-noise", type=float, default=1.0, help="scale of the runner's reset noise (0 = deterministic reset)")
    ap.add_argument("--target-noise", type=float, default=0.0, metavar="SIGMA", help="σ (rad) of Gaussian noise on each of the lower policy's joint targets every tick (0 = none)")
    ap.add_argument(
        "--noise-burst",
        metavar="D,T0,T1",
        help="with --target-noise: the noise only in one burst of D s, starting at a time each seed draws in [T0, T1] s (recovery from a perturbed mid-course state)",
    )
    ap.add_argument("--workers", type=int, default=1, help="worker processes")
    ap.add_argument("--lower", default="expert", help="lower policy: a name (expert, hold, replay, ...) or a policy folder (default expert)")
    ap.add_argument("--upper", default="expert", help="upper policy: a name or a policy folder (default expert)")
    ap.add_argument("--json", type=Path, help="write per-run results and the summary here")
    ap.add_argument("--table", type=Path, metavar="JSON", help="only print the table of an earlier --json file (runs nothing)")


def parse_noise_burst(spec: str | None, target_noise: float) -> tuple[float, float, float] | None:
    """``--noise-burst D,T0,T1`` as (duration, earliest, latest start); a clear error otherwise."""
    from strider_plan.errors import UserError

    if spec is None:
        return None
    try:
        d, lo, hi = (float(v) for v in spec.split(","))
    except ValueError:
        raise UserError(f"bench robustness: --noise-burst: expected D,T0,T1 (three numbers, seconds), got {spec!r}") from None
    if not (d > 0.0 and 0.0 <= lo <= hi):
        raise UserError(f"bench robustness: --noise-burst: expected D > 0 and 0 <= T0 <= T1, got {spec!r}")
    if not target_noise > 0.0:
        raise UserError("bench robustness: --noise-burst needs --target-noise SIGMA > 0")
    return (d, lo, hi)


def run_from_args(args: argparse.Namespace) -> int:
    if args.table is not None:
        d = json.loads(args.table.read_text())
        runs = [SeedResult(**r) for r in d["runs"]]
        print(format_table(summarize(runs), d["reset_noise"], runs, d.get("target_noise", 0.0), d.get("noise_burst")))
        return 0
    scenarios = [s.strip() for s in args.scenarios.split(",") if s.strip()]
    if not scenarios:
        from strider_plan.errors import UserError

        raise UserError("bench robustness: --scenarios is empty")
    from strider_plan.errors import UserError
    from strider_plan.sim.card import CardError
    from strider_plan.sim.registry import check_policy

    for role in ("lower", "upper"):
        try:
            check_policy(getattr(args, role))
        except CardError as e:
            raise UserError(f"bench robustness: --{role}: {e}") from None
    if not args.target_noise >= 0.0:
        raise UserError(f"bench robustness: --target-noise must be >= 0 (rad), got {args.target_noise}")
    burst = parse_noise_burst(args.noise_burst, args.target_noise)
    seeds = list(range(args.seed0, args.seed0 + args.seeds))
    t0 = time.perf_counter()
    try:
        results = run_sweep(scenarios, seeds, args.reset_noise, args.workers, lower=args.lower, upper=args.upper, target_noise=args.target_noise, noise_burst=burst)
    except FileNotFoundError as e:
        from strider_plan.errors import UserError

        raise UserError(str(e)) from None
    summary = summarize(results)
    print(f"lower {args.lower}, upper {args.upper}")
    print(format_table(summary, args.reset_noise, results, args.target_noise, burst))
    print(f"{len(results)} runs ({sum(r.error is not None for r in results)} failed) in {time.perf_counter() - t0:.0f} s wall, {args.workers} worker(s)")
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(
            json.dumps(
                {
                    "lower": args.lower,
                    "upper": args.upper,
                    "reset_noise": args.reset_noise,
                    "target_noise": args.target_noise,
                    "noise_burst": list(burst) if burst is not None else None,
                    "seeds": seeds,
                    "summary": summary,
                    "runs": [asdict(r) for r in results],
                },
                indent=1,
            )
        )
        print(f"json: {args.json}")
    return 0
