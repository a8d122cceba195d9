"""Rollout workers: processes that each keep the experts and a student network, and run episodes.

``local``: a pool of persistent processes on this machine (forkserver, the heavy modules preloaded),
one per ``TrainConfig.workers``. ``ray``: the same workers as Ray actors (the ``ray`` extra), for a
cluster; on one machine ``ray.init()`` starts a local one. Both take a list of episode specs and
the actor's weights and return one :class:`Result` per spec, in order: its episodes (one per life), and
the failure (exception type and message) of an episode that raised — recorded, never hiding the
others. The student-alone evaluations go through the project's job runner instead
(:func:`run_evaluation`, ``strider_plan.jobs``): a fresh process per episode.
"""

from __future__ import annotations

import multiprocessing as mp
import traceback
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from typing import Literal

import numpy as np

from .config import TrainConfig
from .curriculum import EpisodeSpec
from .rollout import Episode

__all__ = ["Task", "Result", "WorkerPool", "RayPool", "make_pool", "run_evaluation"]

Backend = Literal["local", "ray"]


@dataclass
class Task:
    spec: EpisodeSpec
    weights: dict[str, np.ndarray]  # the actor's state dict
    expert_prob: float
    explore: bool


@dataclass
class Result:
    spec: EpisodeSpec
    episodes: list[Episode]  # one per life (a fall starts a new life in the same scene)
    error: str | None


class _Worker:
    """What one worker process holds: the robot, both experts, the student network, the rewards."""

    def __init__(self, cfg_dict: dict) -> None:
        import torch

        from strider_plan.experts.policy import make_policy
        from strider_plan.robots import load_robot_config
        from strider_plan.sim.registry import resolve_policy

        from .cards import NetworkPolicy, build_actor, role_card
        from .rewards import RewardFunction

        torch.set_num_threads(1)
        self.tc = TrainConfig.model_validate(cfg_dict)
        self.cfg = load_robot_config("g1")
        self.experts = {"lower": make_policy("lower", self.cfg), "upper": make_policy("upper", self.cfg)}
        names = [self.tc.arms] if isinstance(self.tc.arms, str) else list(self.tc.arms)
        #: the arms policies an episode draws from (None: the upper expert); role upper: the student's own
        self.arms = [None if n == "expert" else resolve_policy(n, "upper", self.cfg) for n in names] if self.tc.role == "student" else [None]
        card = role_card(self.tc)
        self.actor = build_actor(self.tc, card, self.cfg)
        from .networks import DeployedActor

        self.policy = NetworkPolicy(card, self.cfg, DeployedActor(self.actor))
        self.rewards = RewardFunction(self.tc.rewards.weights)
        self._torch = torch

    def run(self, task: Task) -> Result:
        from .rollout import RolloutSetup, run_episode

        try:
            self.actor.load_state_dict({k: self._torch.as_tensor(v) for k, v in task.weights.items()})
            log_std = task.weights["log_std"]
            arms = self.arms[task.spec.seed % len(self.arms)]
            setup = RolloutSetup(self.cfg, self.tc.role, self.experts, self.policy, log_std, task.expert_prob, self.tc.dagger, self.tc.curriculum, self.rewards, task.explore, arms)
            lives = run_episode(task.spec, setup)
            return Result(task.spec, lives, next((e.stats.failed for e in lives if e.stats.failed), None))
        except Exception as e:
            return Result(task.spec, [], f"{type(e).__name__}: {e}\n{traceback.format_exc(limit=4)}")


_WORKER: _Worker | None = None


def _init(cfg_dict: dict) -> None:
    global _WORKER
    _WORKER = _Worker(cfg_dict)


def _run(task: Task) -> Result:
    assert _WORKER is not None
    return _WORKER.run(task)


#: What every worker process imports before its first episode.
_PRELOAD = ("numpy", "mujoco", "torch", "pinocchio", "strider_plan.experts.policy", "strider_plan.sim.env")


class WorkerPool:
    """Local persistent worker processes."""

    def __init__(self, tc: TrainConfig) -> None:
        ctx = mp.get_context("forkserver")
        ctx.set_forkserver_preload(list(_PRELOAD))
        self.ex = ProcessPoolExecutor(tc.workers, mp_context=ctx, initializer=_init, initargs=(tc.model_dump(mode="json"),))

    def submit(self, tasks: list[Task]) -> list:
        """Start the tasks; :meth:`gather` waits for their results (in order)."""
        return [self.ex.submit(_run, t) for t in tasks]

    def gather(self, handle: list) -> list[Result]:
        return [f.result() for f in handle]

    def close(self) -> None:
        self.ex.shutdown(cancel_futures=True)


class RayPool:
    """The same workers as Ray actors (``pip install -e '.[ray]'``)."""

    def __init__(self, tc: TrainConfig) -> None:
        import ray

        if not ray.is_initialized():
            ray.init(num_cpus=tc.workers, include_dashboard=False, log_to_driver=False)
        actor_cls = ray.remote(num_cpus=1)(_RayWorker)
        self._ray = ray
        self.actors = [actor_cls.remote(tc.model_dump(mode="json")) for _ in range(tc.workers)]

    def submit(self, tasks: list[Task]) -> list:
        return [self.actors[i % len(self.actors)].run.remote(t) for i, t in enumerate(tasks)]

    def gather(self, handle: list) -> list[Result]:
        return self._ray.get(handle)

    def close(self) -> None:
        for a in self.actors:
            self._ray.kill(a)


class _RayWorker:
    def __init__(self, cfg_dict: dict) -> None:
        self.w = _Worker(cfg_dict)

    def run(self, task: Task) -> Result:
        return self.w.run(task)


def _evaluation_job(job: tuple[dict, Task]) -> Result:
    """One evaluation episode in a process of its own (``strider_plan.jobs``): the worker's state is
    built for it, so the result does not depend on what ran before."""
    cfg_dict, task = job
    return _Worker(cfg_dict).run(task)


def run_evaluation(tc: TrainConfig, tasks: list[Task], backend: Backend) -> list[Result]:
    """The student-alone evaluation episodes through the project's one job runner
    (``strider_plan.jobs.run_jobs``, a fresh process a job); a job that fails is recorded."""
    from strider_plan.jobs import PoolConfig, run_jobs

    cfg = tc.model_dump(mode="json")
    config = PoolConfig(workers=min(tc.workers, max(len(tasks), 1)), backend=backend, preload=_PRELOAD)
    out = run_jobs(_evaluation_job, [(cfg, t) for t in tasks], config)
    return [r.value if r.ok and r.value is not None else Result(t.spec, [], r.error) for r, t in zip(out, tasks, strict=True)]


def make_pool(tc: TrainConfig, backend: Backend) -> WorkerPool | RayPool:
    if backend == "local":
        return WorkerPool(tc)
    if backend == "ray":
        return RayPool(tc)
    raise ValueError(f"--backend: expected local or ray, got {backend!r}")
