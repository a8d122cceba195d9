"""Seeded closed-loop evaluations shared by the reproductions (Tables I and II), cached per run.

One job is one ``(scenario, seed, lower, upper)`` run of :func:`strider_plan.sim.runner.run` with
the runner's seeded reset noise — the job :class:`strider_plan.experts.sweep.SeedJob` of ``bench
robustness``, run through the one job runner :func:`strider_plan.jobs.run_jobs` (a fresh process a
run, so OMPL takes the run's seed; a run that raises is recorded with its reason and the others go
on). What is kept of a run is its metrics document (``strider_plan.sim.metrics``) less the
per-step records: falls, the summary, each wrist's figures and every sample's wrist errors (the
paper pools samples).

Each finished run is written to ``CACHE/<key>.json`` as it finishes; the key hashes the job and the files it
depends on (the scenario file, the policy folders' weights and cards), so a rerun reuses what is
still valid and runs only what is missing or stale.
"""

from __future__ import annotations

import hashlib
import json
import time
from collections.abc import Callable
from dataclasses import asdict
from pathlib import Path

from strider_plan.errors import UserError
from strider_plan.experts.sweep import PRELOAD, SeedJob
from strider_plan.jobs import JobResult, PoolConfig, run_jobs

__all__ = ["REPO", "CACHE", "scenario_file", "job_key", "run_report", "evaluate", "provenance", "KEPT"]

#: The repository root (scenarios/, policies/, runs/, docs/ are found from here, not from the working directory).
REPO = Path(__file__).resolve().parents[2]
#: Where finished evaluation runs are kept (runs/ is not under version control).
CACHE = REPO / "runs" / "reproduce" / "eval"
#: The report keys kept of a run.
KEPT = ("scenario", "seed", "lower", "upper", "fell", "fall_time_s", "fall_reason", "sim_time_s", "wall_time_s", "summary", "wrists", "wrist_errors")


def scenario_file(name: str) -> Path:
    """A scenario name (``scenarios/<name>.yaml`` of the repository) or a .yaml path."""
    p = Path(name)
    if p.suffix in (".yaml", ".yml"):
        if not p.is_file():
            raise UserError(f"no scenario file {p}")
        return p.resolve()
    p = REPO / "scenarios" / f"{name}.yaml"
    if not p.is_file():
        raise UserError(f"no scenario {name!r} (expected {p} or a .yaml path)")
    return p


def _policy_files(spec: str) -> list[Path]:
    """The files a policy argument depends on: a folder's card and weights (a built-in name: none)."""
    p = Path(spec)
    if not p.is_dir():
        return []
    return sorted(f for f in p.iterdir() if f.suffix in (".yaml", ".pt", ".onnx"))


def _portable(spec: str) -> str:
    """A path inside the repository relative to it (so a cache is valid in any checkout), anything else as given."""
    p = Path(spec)
    return str(p.relative_to(REPO)) if p.is_absolute() and p.is_relative_to(REPO) else spec


def job_key(job: SeedJob) -> str:
    """A name for the job's cached result: readable, plus a hash of the job (repository paths
    relative to it) and of its input files."""
    d = asdict(job) | {"scenario": _portable(job.scenario), "lower": _portable(job.lower), "upper": _portable(job.upper)}
    if not d["target_noise"]:
        del d["target_noise"]  # the key of a run without it as before the field existed (the cache stays valid)
    if d["noise_burst"] is None:
        del d["noise_burst"]  # likewise
    h = hashlib.sha256(json.dumps(d, sort_keys=True).encode())
    for f in [Path(job.scenario), *_policy_files(job.lower), *_policy_files(job.upper)]:
        h.update(f.read_bytes())
    short = {s: Path(s).name for s in (job.lower, job.upper)}
    return f"{Path(job.scenario).stem}_{short[job.lower]}_{short[job.upper]}_s{job.seed}_{h.hexdigest()[:12]}"


def run_report(job: SeedJob) -> dict:
    """One run (in a worker process): the kept part of its metrics document."""
    from strider_plan.sim.runner import run

    res = run(Path(job.scenario), job.run_options())
    return {k: res.report.get(k) for k in KEPT}


def evaluate(jobs: list[SeedJob], workers: int = 1, cache: Path | None = CACHE, fresh: bool = False, progress: Callable[[str], None] | None = print) -> list[dict]:
    """One record per job, in the jobs' order: the cached one where valid (unless ``fresh``), else a
    new run. A job that raised is ``{"scenario", "seed", "lower", "upper", "error"}`` (not cached)."""
    from strider_plan.sim.card import CardError
    from strider_plan.sim.registry import check_policy

    for spec in {s for j in jobs for s in (j.lower, j.upper)}:
        try:
            check_policy(spec)
        except CardError as e:
            raise UserError(f"policy {spec!r}: {e}") from None
    keys = [job_key(j) for j in jobs]
    out: list[dict | None] = [None] * len(jobs)
    if cache is not None and not fresh:
        for i, k in enumerate(keys):
            f = cache / f"{k}.json"
            if f.is_file():
                out[i] = json.loads(f.read_text())
                out[i].setdefault("finished_utc", time.strftime("%Y-%m-%d %H:%M", time.gmtime(f.stat().st_mtime)))
                # the key holds no checkout's absolute path: a run cached from another checkout
                # answers for this job's policies as this job names them
                out[i].update(lower=jobs[i].lower, upper=jobs[i].upper)
    todo = [i for i, r in enumerate(out) if r is None]
    if progress:
        progress(f"evaluation: {len(jobs) - len(todo)} of {len(jobs)} runs reused from {cache}, {len(todo)} to run with {workers} worker(s)")
    t0 = time.perf_counter()

    from .machine import revision

    code = revision()

    def done(r: JobResult) -> None:
        if r.ok:
            r.value["code"] = code  # what a cached run was made with
            r.value["finished_utc"] = time.strftime("%Y-%m-%d %H:%M", time.gmtime())
        if r.ok and cache is not None:  # kept as each run finishes: a stopped evaluation loses only the runs under way
            cache.mkdir(parents=True, exist_ok=True)
            (cache / f"{keys[todo[r.index]]}.json").write_text(json.dumps(r.value))
        if progress:
            j = jobs[todo[r.index]]
            what = r.error if not r.ok else (f"fell at {r.value['fall_time_s']:.1f} s" if r.value["fell"] else "no fall")
            progress(f"  {Path(j.scenario).stem} seed {j.seed} {j.lower} / {j.upper}: {what} ({r.wall_s:.0f} s; {time.perf_counter() - t0:.0f} s so far)")

    results = run_jobs(run_report, [jobs[i] for i in todo], PoolConfig(workers=workers, preload=PRELOAD), progress=done)
    for r in results:
        i = todo[r.index]
        j = jobs[i]
        if r.ok:
            out[i] = r.value
        else:
            out[i] = {"scenario": Path(j.scenario).stem, "seed": j.seed, "lower": j.lower, "upper": j.upper, "error": r.error}
    return [r for r in out if r is not None]


def provenance(records: list[dict]) -> str:
    """Which code and when the runs behind a table were made (a cached run keeps its own)."""
    ok = [r for r in records if "error" not in r]
    by_code: dict[str, int] = {}
    for r in ok:
        c = r.get("code", "unrecorded (cached before runs kept their commit)")
        by_code[c] = by_code.get(c, 0) + 1
    when = sorted(r["finished_utc"] for r in ok if "finished_utc" in r)
    span = f", finished {when[0]} – {when[-1]} UTC" if when else ""
    return f"{len(ok)} runs ({len(records) - len(ok)} failed){span}; made with: " + "; ".join(f"{c} ({n})" for c, n in by_code.items())
