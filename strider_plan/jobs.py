"""One job runner for every sweep: a process pool (local) or Ray actors, failures recorded, never raised.

Used by ``bench plan`` (one planning problem a job), ``bench robustness`` (one seeded run a job) and
the trainer's evaluations.

API::

    from strider_plan.jobs import PoolConfig, run_jobs

    results = run_jobs(fn, jobs, PoolConfig(workers=2, preload=("strider_plan.sim.runner",)), progress=print)
    for r in results:               # one JobResult per job, in the jobs' order
        r.ok, r.value, r.error      # value: what fn(job) returned; error: "Type: message" if it raised

* ``fn`` must be a module-level function (it is pickled by reference) and ``jobs`` picklable.
* A job that raises is a ``JobResult`` with ``ok = False``, ``error`` (the exception's type and
  message) and ``traceback``; a worker process that dies (a segfault, ``os._exit``) is retried
  once in a pool of its own, then recorded the same way. The other jobs go on: ``run_jobs``
  returns a result for every job.
* ``progress(result)`` is called in the calling process as each job finishes (completion order).
* ``PoolConfig.fresh_process`` (default): every job runs in a fresh process forked from a
  forkserver that has imported ``preload`` once (``max_tasks_per_child=1``), so global state that
  can be seeded only once per process (OMPL's RNG) is seeded by the job itself and a result does
  not depend on which worker ran it. With ``fresh_process=False`` a worker process runs many jobs
  (``initializer`` then builds per-worker state once).
* ``backend="ray"``: ``workers`` Ray actors (``num_cpus=1`` each) on ``ray.init(ray_address)``
  (a local cluster when None). Each actor is built once: it imports ``preload`` and runs
  ``initializer`` (or, with ``fresh_process``, starts its own preloaded forkserver) and then runs
  batches of ``batch`` jobs, so no job pays for a Python start and the imports; results are the
  same as the local backend's.
* ``initializer`` (a module-level function or None) runs once in each worker process before its
  first job (once per job with ``fresh_process``).

The forkserver is one per calling process: the preload of the first pool that starts it applies
to every later pool of that process.
"""

from __future__ import annotations

import importlib
import math
import multiprocessing
import sys
import time
import traceback
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from typing import Any, Generic, Literal, TypeVar

__all__ = ["JobResult", "PoolConfig", "run_jobs"]

J = TypeVar("J")
T = TypeVar("T")


@dataclass
class JobResult(Generic[T]):
    """The outcome of one job."""

    index: int  #: position of the job in the list given to run_jobs
    value: T | None  #: what the job returned (None when it failed)
    error: str | None = None  #: "ExceptionType: message" when the job raised or its process died
    traceback: str | None = None  #: the formatted traceback of a raised job
    wall_s: float = 0.0  #: wall time of the job in its worker

    @property
    def ok(self) -> bool:
        return self.error is None


@dataclass(frozen=True)
class PoolConfig:
    """How jobs are run."""

    workers: int = 1  #: parallel worker processes (local) or actors (ray)
    backend: Literal["local", "ray"] = "local"  #: local process pool or Ray actors
    fresh_process: bool = True  #: each job in a fresh process forked from a preloaded forkserver
    start_method: Literal["forkserver", "spawn"] = "forkserver"  #: how local worker processes start
    preload: tuple[str, ...] = ()  #: modules imported once per worker (forkserver or actor) before any job
    initializer: Callable[[], None] | None = None  #: runs once per worker process before its first job
    ray_address: str | None = None  #: Ray cluster to join (None: start a local one with `workers` CPUs)
    batch: int | None = None  #: jobs per Ray call (None: about four batches per actor)

    def __post_init__(self) -> None:
        if self.workers < 1:
            raise ValueError(f"PoolConfig.workers must be >= 1, got {self.workers}")
        if self.backend not in ("local", "ray"):
            raise ValueError(f"PoolConfig.backend must be 'local' or 'ray', got {self.backend!r}")
        if self.start_method not in ("forkserver", "spawn"):
            raise ValueError(f"PoolConfig.start_method must be 'forkserver' or 'spawn', got {self.start_method!r}")
        if self.batch is not None and self.batch < 1:
            raise ValueError(f"PoolConfig.batch must be >= 1 or None, got {self.batch}")


def run_jobs(fn: Callable[[J], T], jobs: Sequence[J], config: PoolConfig = PoolConfig(), progress: Callable[[JobResult[T]], None] | None = None) -> list[JobResult[T]]:
    """Run ``fn(job)`` for every job; one ``JobResult`` per job, in the jobs' order (see the module docstring)."""
    if not jobs:
        return []
    items = list(enumerate(jobs))
    if config.backend == "ray":
        return _run_ray(fn, items, config, progress)
    return _run_local(fn, items, config, progress)


# ---------------------------------------------------------------------------- one job


def _call(fn: Callable[[Any], Any], index: int, job: Any) -> JobResult:
    """Run one job, turning an exception into a failed result."""
    t0 = time.perf_counter()
    try:
        value = fn(job)
    except Exception as e:  # the point: a job's failure is data, not a crash of the sweep
        return JobResult(index, None, f"{type(e).__name__}: {e}", traceback.format_exc(), time.perf_counter() - t0)
    return JobResult(index, value, None, None, time.perf_counter() - t0)


def _run_initializer(initializer: Callable[[], None] | None) -> None:
    if initializer is not None:
        initializer()


# ---------------------------------------------------------------------------- local


def _executor(config: PoolConfig, workers: int) -> ProcessPoolExecutor:
    ctx = multiprocessing.get_context(config.start_method)
    if config.start_method == "forkserver" and config.preload:
        ctx.set_forkserver_preload(list(config.preload))
    return ProcessPoolExecutor(
        max_workers=workers,
        mp_context=ctx,
        max_tasks_per_child=1 if config.fresh_process else None,
        initializer=_run_initializer,
        initargs=(config.initializer,),
    )


def _run_local(fn: Callable, items: list[tuple[int, Any]], config: PoolConfig, progress: Callable | None) -> list[JobResult]:
    out: dict[int, JobResult] = {}

    def record(r: JobResult) -> None:
        out[r.index] = r
        if progress is not None:
            progress(r)

    broken = _pool_pass(fn, items, config, config.workers, record)
    for item in broken:  # a worker died: each such job again, alone, so it cannot take others down
        again = _pool_pass(fn, [item], config, 1, record)
        for index, _ in again:
            record(JobResult(index, None, "BrokenProcessPool: the worker process running this job died (twice)"))
    return [out[i] for i, _ in items]


def _pool_pass(fn: Callable, items: list[tuple[int, Any]], config: PoolConfig, workers: int, record: Callable[[JobResult], None]) -> list[tuple[int, Any]]:
    """Run items in one pool; returns the items whose worker died (not recorded)."""
    broken: list[tuple[int, Any]] = []
    with _executor(config, min(workers, len(items))) as ex:
        futures: dict[Future, tuple[int, Any]] = {ex.submit(_call, fn, i, job): (i, job) for i, job in items}
        pending = set(futures)
        while pending:
            done, pending = wait(pending, return_when=FIRST_COMPLETED)
            for f in done:
                try:
                    record(f.result())
                except BrokenProcessPool:
                    broken.append(futures[f])
    return sorted(broken, key=lambda it: it[0])


# ---------------------------------------------------------------------------- ray


class _Actor:
    """A Ray worker: built once (imports, initializer or its own forkserver), then runs batches."""

    def __init__(self, config: PoolConfig) -> None:
        self.config = config
        if config.fresh_process:
            # The actor's main module is Ray's worker script, which multiprocessing would run again in
            # every job's process (importing Ray: ~1 s a job). This process is the actor's alone, so
            # its main module is made anonymous to multiprocessing (no __file__, as in `python -c`).
            main = sys.modules["__main__"]
            if getattr(main, "__spec__", None) is None and hasattr(main, "__file__"):
                del main.__file__
            self.pool = _executor(config, 1)
        else:
            self.pool = None
            for m in config.preload:
                importlib.import_module(m)
            _run_initializer(config.initializer)

    def run(self, fn: Callable, batch: list[tuple[int, Any]]) -> list[JobResult]:
        if self.pool is None:
            return [_call(fn, i, job) for i, job in batch]
        out: list[JobResult] = []
        for i, job in batch:
            try:
                out.append(self.pool.submit(_call, fn, i, job).result())
            except BrokenProcessPool:
                out.append(JobResult(i, None, "BrokenProcessPool: the worker process running this job died"))
                self.pool = _executor(self.config, 1)
        return out


def _run_ray(fn: Callable, items: list[tuple[int, Any]], config: PoolConfig, progress: Callable | None) -> list[JobResult]:
    try:
        import ray
        from ray.util import ActorPool
    except ImportError:
        raise RuntimeError("the ray backend needs Ray: install the optional extra (pip install 'strider_plan[ray]')") from None
    if not ray.is_initialized():
        ray.init(address=config.ray_address, num_cpus=None if config.ray_address else config.workers, include_dashboard=False, log_to_driver=False)
    size = config.batch or max(1, math.ceil(len(items) / (4 * config.workers)))
    batches = [items[k : k + size] for k in range(0, len(items), size)]
    actor = ray.remote(num_cpus=1)(_Actor)
    pool = ActorPool([actor.remote(config) for _ in range(min(config.workers, len(batches)))])
    out: dict[int, JobResult] = {}
    for results in pool.map_unordered(lambda a, b: a.run.remote(fn, b), batches):
        for r in results:
            out[r.index] = r
            if progress is not None:
                progress(r)
    return [out[i] for i, _ in items]
