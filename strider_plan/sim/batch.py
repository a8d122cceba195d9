"""N environments stepped together for training (a thread pool; MuJoCo releases the GIL in mj_step).

Each environment has its own model copy, so domain randomisation is per environment. With
``threads = 1`` the batch steps sequentially in the calling thread. On this project's 2-core
machines two threads are the natural choice; a process pool would add a copy of every state per
step and is not worth it at ~50 µs a simulator step.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np
from numpy.typing import ArrayLike

from strider_plan.robots import RobotConfig
from strider_plan.scenario import Scenario
from strider_plan.sim.config import SimConfig
from strider_plan.sim.env import MujocoEnv, SimError
from strider_plan.sim.state import SimState

__all__ = ["BatchEnv"]


class BatchEnv:
    def __init__(self, scenario: Scenario, n: int, cfg: RobotConfig | None = None, config: SimConfig = SimConfig(), threads: int = 2) -> None:
        if n < 1:
            raise SimError(f"BatchEnv: n must be >= 1, got {n}")
        first = MujocoEnv(scenario, cfg, config)
        self.envs = [first] + [MujocoEnv(scenario, first.cfg, config) for _ in range(n - 1)]
        self.n = n
        self.threads = max(1, min(threads, n))
        self._pool = ThreadPoolExecutor(self.threads) if self.threads > 1 else None
        self._chunks = np.array_split(np.arange(n), self.threads)

    @property
    def cfg(self) -> RobotConfig:
        return self.envs[0].cfg

    def _map(self, fn) -> list:
        if self._pool is None:
            return fn(self._chunks[0])
        out: list = []
        for part in self._pool.map(fn, self._chunks):
            out.extend(part)
        return out

    def reset(self, seeds: ArrayLike | None = None) -> list[SimState]:
        seeds = [None] * self.n if seeds is None else list(seeds)
        return self._map(lambda idx: [self.envs[i].reset(seed=seeds[i]) for i in idx])

    def step(self, q_targets: ArrayLike, read_state: bool = True) -> list[SimState] | None:
        """One policy step of every environment; ``q_targets`` (n, nj). Fallen environments
        keep stepping (the trainer decides when to reset them)."""
        q = np.asarray(q_targets, float)
        if q.shape != (self.n, self.envs[0].nj):
            raise SimError(f"BatchEnv.step: q_targets must be ({self.n}, {self.envs[0].nj}), got {q.shape}")

        def work(idx):
            out = []
            for i in idx:
                s = self.envs[i].step(q[i]) if read_state else self.envs[i].step_targets_only(q[i])
                out.append(s)
            return out

        res = self._map(work)
        return res if read_state else None

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown()
