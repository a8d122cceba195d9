"""The training loop: one iteration reads as its stages.

1. **schedule**: the curriculum level and the expert's mixing probability of the next iteration,
   whose episodes the workers start at once, with the weights of now: collection runs while this
   iteration updates (so the episodes lag the learner by one update; PPO uses the behaviour
   policy's own action means, recorded in the rollouts);
2. **collect**: this iteration's episodes come back (the experts label every tick, or a subset of
   the student's ticks: ``dagger.label_every``);
3. **aggregate**: the labelled ticks join the bounded DAgger buffer (except those of the last
   ``drop_before_fall`` seconds before a fall, where the expert cannot recover); the normalisers update;
4. **advantages**: the critic's values and GAE over each episode;
5. **update**: LD-PPO steps — a distillation minibatch from the buffer and a PPO minibatch of the
   ticks the student acted on, ``(1 − α) L_PPO + α L_LD``; the KL rule adapts the learning rate;
6. **evaluate** (every ``eval.every``): the student alone, no exploration, no expert;
7. **log and checkpoint**: TensorBoard scalars, ``metrics.jsonl``, an atomic ``checkpoint.pt``;

and after the last iteration, **the final fit** (``ld.final_steps``): a copy of the student
distilled on the whole aggregated buffer with a cosine-decayed rate (DAgger's final policy); the
checkpoint keeps it beside the training state, and ``export`` ships it.

A run folder (``--out runs/NAME``) holds ``config.yaml``, ``checkpoint.pt`` (networks, optimiser,
learning rate, counters, RNG states), ``data/iter_NNNNN.npz`` (each iteration's labelled samples:
the DAgger buffer is rebuilt from them on resume), ``tb/`` and ``metrics.jsonl``. ``--resume``
continues from the checkpoint with the same config.
"""

from __future__ import annotations

import json
import os
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
import yaml

from strider_plan.robots import load_robot_config
from strider_plan.sim.card import bind_card
from strider_plan.sim.config import SimConfig

from .cards import build_actor, residual_map, role_card
from .config import TrainConfig, TrainConfigError, load_train_config
from .curriculum import draw_episode
from .ld_ppo import ld_loss, variant_weights
from .networks import Critic, TeacherAutoencoder
from .ppo import PPOBatch, adapt_lr, gae, gaussian_kl, gaussian_log_prob, ppo_loss
from .workers import Result, Task, make_pool, run_evaluation

__all__ = ["Trainer", "CHECKPOINT"]

CHECKPOINT = "checkpoint.pt"
#: The policy step of every training episode (the simulator's defaults: 5 ms x 4).
POLICY_DT = SimConfig().policy_dt


class Buffer:
    """The aggregated DAgger dataset: the newest ``capacity`` (observation, label) pairs."""

    def __init__(self, capacity: int, n_obs: int, n_act: int) -> None:
        self.obs = np.zeros((capacity, n_obs), np.float32)
        self.label = np.zeros((capacity, n_act), np.float32)
        self.capacity, self.size, self.head = capacity, 0, 0

    def add(self, obs: np.ndarray, label: np.ndarray) -> None:
        n = len(obs)
        if n >= self.capacity:
            obs, label, n = obs[-self.capacity :], label[-self.capacity :], self.capacity
        idx = (self.head + np.arange(n)) % self.capacity
        self.obs[idx], self.label[idx] = obs, label
        self.head = int((self.head + n) % self.capacity)
        self.size = min(self.capacity, self.size + n)

    def sample(self, rng: np.random.Generator, n: int) -> tuple[torch.Tensor, torch.Tensor]:
        i = rng.integers(0, self.size, size=min(n, self.size))
        return torch.from_numpy(self.obs[i]), torch.from_numpy(self.label[i])


@dataclass
class IterationData:
    obs: np.ndarray
    critic: np.ndarray
    action: np.ndarray
    mu: np.ndarray  # the behaviour policy's mean (the weights the episodes ran with)
    log_std: np.ndarray  # and its log std
    student: np.ndarray
    advantage: np.ndarray
    ret: np.ndarray
    value: np.ndarray


class Trainer:
    def __init__(self, tc: TrainConfig, out: Path, backend: str = "local") -> None:
        self.tc, self.out, self.backend = tc, Path(out), backend
        torch.manual_seed(tc.seed)
        torch.set_num_threads(tc.threads)
        self.cfg = load_robot_config("g1")
        self.card = role_card(tc)
        b = bind_card(self.card, self.cfg)
        self.n_obs, self.n_act, self.n_crit = b.obs.size, b.n_action, b.privileged.size
        self.w = variant_weights(tc.variant, tc.ld)
        self.actor = build_actor(tc, self.card, self.cfg)
        res = residual_map(b) if tc.network.residual else None
        self.teacher = TeacherAutoencoder(self.n_obs, self.n_act, tc.network, res) if self.w.teacher else None
        self.critic = Critic(self.n_crit, tc.network)
        self._modules = [m for m in (self.actor, self.critic, self.teacher) if m is not None]
        params = [p for m in self._modules for p in m.parameters()]
        self.lr = tc.ppo.lr  # the PPO term's rate, adapted by the KL rule
        self.opt = torch.optim.Adam(params, lr=tc.ld.bc_lr)
        self.rng = np.random.default_rng(tc.seed)
        self.buffer = Buffer(tc.dagger.buffer, self.n_obs, self.n_act)
        self.iteration, self.samples, self.wall = 0, 0, 0.0
        #: the episodes of the iteration being collected (with the weights they run with)
        self.pending: list[Task] | None = None
        #: the student after the final distillation (``ld.final_steps``) and the iteration it ran at
        self.final_actor: dict | None = None
        self.final_iteration = -1
        self._tb = None

    # ------------------------------------------------------------------ run folder

    @classmethod
    def create(cls, config_path: Path | None, out: Path, backend: str, resume: bool, iterations: int | None = None) -> Trainer:
        """A new run from ``config_path`` in ``out``, or (``resume``) the run already in ``out``;
        ``iterations`` overrides the config's count (a resumed run takes everything else from its
        saved config)."""
        out = Path(out)
        if resume:
            saved = out / "config.yaml"
            if not (out / CHECKPOINT).is_file():
                raise TrainConfigError(f"--resume: {out} has no {CHECKPOINT} to resume from")
            tc = load_train_config(saved)
            if iterations is not None:
                tc = tc.model_copy(update={"iterations": iterations})
            t = cls(tc, out, backend)
            t.load(out / CHECKPOINT)
            return t
        if (out / CHECKPOINT).exists():
            raise TrainConfigError(f"{out}: a run is already there (pass --resume to continue it, or choose another --out)")
        if config_path is None:
            raise TrainConfigError("a new run needs a training config")
        tc = load_train_config(config_path)
        if iterations is not None:
            tc = tc.model_copy(update={"iterations": iterations})
        t = cls(tc, out, backend)
        if tc.init is not None:
            t.init_actor(tc.init, where=str(config_path))
        out.mkdir(parents=True, exist_ok=True)
        (out / "config.yaml").write_text(yaml.safe_dump(tc.model_dump(mode="json"), sort_keys=False))
        return t

    def init_actor(self, spec: str, where: str) -> None:
        """Load the actor (normaliser, encoder, decoder, log std) from an exported policy folder: the
        warm start of a fine-tuning run. The folder's card must have this run's role, joints and
        observation layout, and its weights this run's network shape."""
        from strider_plan.sim.card import CARD_FILE, CardError, load_card
        from strider_plan.sim.registry import POLICIES_DIR, policy_folder

        folder = policy_folder(spec) or POLICIES_DIR / spec
        if not (folder / "policy.pt").is_file() or not (folder / CARD_FILE).is_file():
            raise TrainConfigError(f"{where}: init: {spec!r} is no exported policy folder (expected {folder}/policy.pt and {CARD_FILE})")
        try:
            card = load_card(folder / CARD_FILE)
        except CardError as e:
            raise TrainConfigError(f"{where}: init: {e}") from None
        mine, theirs = bind_card(self.card, self.cfg), bind_card(card, self.cfg, str(folder / CARD_FILE))
        if card.role != self.card.role or list(theirs.joints) != list(mine.joints) or card.observation != self.card.observation:
            raise TrainConfigError(f"{where}: init: {folder} is the {card.role} policy of another joint set or observation layout than this run's {self.card.role} card")
        i, j = mine.idx, theirs.idx
        if not (np.array_equal(theirs.kp[j], mine.kp[i]) and np.array_equal(theirs.kd[j], mine.kd[i])):
            differ = [n for n, a, b, c, d in zip(mine.joints, theirs.kp[j], mine.kp[i], theirs.kd[j], mine.kd[i]) if a != b or c != d]
            raise TrainConfigError(
                f"{where}: init: {folder}'s PD gains differ from this run's (the robot config's) on {differ[:4]}{' ...' if len(differ) > 4 else ''}: "
                "a joint target means another torque at other gains, so its actions cannot be fine-tuned here"
            )
        sd = torch.jit.load(str(folder / "policy.pt")).state_dict()
        weights = {k.removeprefix("actor."): v for k, v in sd.items() if k.startswith("actor.")}
        try:
            self.actor.load_state_dict(weights)
        except RuntimeError as e:
            raise TrainConfigError(f"{where}: init: {folder}/policy.pt does not fit this run's network (network: {self.tc.network.model_dump()}): {' '.join(str(e).split())[:400]}") from None

    def state_dict(self) -> dict:
        return {
            "actor": self.actor.state_dict(),
            "critic": self.critic.state_dict(),
            "teacher": self.teacher.state_dict() if self.teacher else None,
            "opt": self.opt.state_dict(),
            "lr": self.lr,
            "iteration": self.iteration,
            "samples": self.samples,
            "wall": self.wall,
            "rng": self.rng.bit_generator.state,
            "torch_rng": torch.get_rng_state(),
            "card": self.card.model_dump(mode="json"),
            "config": self.tc.model_dump(mode="json"),
            "pending": self.pending,
            "final_actor": self.final_actor,
            "final_iteration": self.final_iteration,
        }

    def save(self) -> Path:
        path = self.out / CHECKPOINT
        tmp = path.with_suffix(".tmp")
        torch.save(self.state_dict(), tmp)
        os.replace(tmp, path)  # atomic: a stopped run never leaves a half-written checkpoint
        return path

    def load(self, path: Path) -> None:
        sd = torch.load(path, weights_only=False)
        self.actor.load_state_dict(sd["actor"])
        self.critic.load_state_dict(sd["critic"])
        if self.teacher is not None:
            self.teacher.load_state_dict(sd["teacher"])
        self.opt.load_state_dict(sd["opt"])
        self.lr, self.iteration, self.samples, self.wall = sd["lr"], sd["iteration"], sd["samples"], sd["wall"]
        self.rng.bit_generator.state = sd["rng"]
        torch.set_rng_state(sd["torch_rng"])
        self.pending = sd.get("pending")
        self.final_actor, self.final_iteration = sd.get("final_actor"), sd.get("final_iteration", -1)
        for f in sorted((self.out / "data").glob("iter_*.npz")):  # the DAgger buffer, oldest first
            if int(f.stem.split("_")[1]) < self.iteration:
                d = np.load(f)
                self.buffer.add(d["obs"], d["label"])

    # ------------------------------------------------------------------ stages

    def schedule(self, iteration: int) -> tuple[float, float]:
        """(curriculum level, expert probability) of an iteration."""
        c, d = self.tc.curriculum, self.tc.dagger
        level = min(1.0, iteration / c.widen_iterations)
        if iteration < self.tc.ld.warmup_iterations:
            return level, 1.0  # warm-up: the student does not act yet
        f = min(1.0, (iteration - self.tc.ld.warmup_iterations) / d.decay_iterations)
        return level, (1 - f) * d.expert_prob[0] + f * d.expert_prob[1]

    def weights(self) -> dict[str, np.ndarray]:
        return {k: v.detach().cpu().numpy().copy() for k, v in self.actor.state_dict().items()}

    def tasks(self, level: float, expert_prob: float, n: int, explore: bool) -> list[Task]:
        """``n`` episodes drawn by the curriculum, to run with the actor's current weights."""
        w = self.weights()
        return [Task(draw_episode(self.rng, self.tc.curriculum, self.cfg, level, int(self.rng.integers(1 << 30))), w, expert_prob, explore) for _ in range(n)]

    def next_tasks(self, iteration: int) -> list[Task]:
        level, p = self.schedule(iteration)
        return self.tasks(level, p, self.tc.workers * self.tc.episodes_per_worker, explore=True)

    def aggregate(self, eps: list) -> None:
        cut = round(self.tc.dagger.drop_before_fall / POLICY_DT)
        keep = [len(e.reward) - cut if e.terminal else len(e.reward) for e in eps]
        rows = [np.flatnonzero(e.labelled[: max(k, 0)]) for e, k in zip(eps, keep, strict=True)]  # the labelled ticks kept
        obs = np.concatenate([e.obs[i] for e, i in zip(eps, rows, strict=True)])
        label = np.concatenate([e.label[i] for e, i in zip(eps, rows, strict=True)])
        data = self.out / "data"
        data.mkdir(parents=True, exist_ok=True)
        np.savez(data / f"iter_{self.iteration:05d}.npz", obs=obs, label=label)
        self.buffer.add(obs, label)
        with torch.no_grad():
            t = torch.from_numpy(np.concatenate([e.obs for e in eps]))
            self.actor.norm.update(t)
            if self.teacher is not None:
                self.teacher.norm.update(t)
            self.critic.norm.update(torch.from_numpy(np.concatenate([e.critic for e in eps])))

    def advantages(self, eps: list, behaviour_log_std: np.ndarray) -> IterationData:
        vals, advs, rets = [], [], []
        with torch.no_grad():
            for e in eps:
                v = self.critic(torch.from_numpy(e.critic)).numpy()
                a, r = gae(e.reward * self.tc.ppo.reward_scale, v, e.terminal, self.tc.ppo.gamma, self.tc.ppo.lam)
                vals.append(v), advs.append(a), rets.append(r)
        cat = np.concatenate
        return IterationData(
            obs=cat([e.obs for e in eps]),
            critic=cat([e.critic for e in eps]),
            action=cat([e.action for e in eps]),
            mu=cat([e.mu for e in eps]),
            log_std=np.asarray(behaviour_log_std, np.float32),
            student=cat([e.student for e in eps]),
            advantage=cat(advs),
            ret=cat(rets),
            value=cat(vals),
        )

    def update(self, d: IterationData, warmup: bool) -> dict[str, float]:
        tc, w = self.tc, self.w
        on = np.flatnonzero(d.student) if (w.alpha < 1.0 and not warmup) else np.zeros(0, int)
        ppo = None
        if len(on) >= 8:
            obs = torch.from_numpy(d.obs[on])
            mu = torch.from_numpy(d.mu[on])  # the behaviour policy: the weights the episodes ran with
            logp = gaussian_log_prob(mu, torch.from_numpy(d.log_std), torch.from_numpy(d.action[on]))
            ppo = PPOBatch(obs, torch.from_numpy(d.critic[on]), torch.from_numpy(d.action[on]), logp, mu, torch.from_numpy(d.value[on]), torch.from_numpy(d.advantage[on]), torch.from_numpy(d.ret[on]))
        n_ppo = tc.ppo.epochs * int(np.ceil(len(on) / tc.ppo.minibatch)) if ppo is not None else 0
        n_ld = min(tc.ld.bc_steps, max(1, tc.ld.bc_epochs * self.buffer.size // tc.ppo.minibatch))
        logs: dict[str, list[float]] = {}
        order = np.zeros(0, int)
        for _ in range(max(n_ppo, n_ld)):
            obs_b, label_b = self.buffer.sample(self.rng, tc.ppo.minibatch)
            loss_ld, parts = ld_loss(self.actor, self.teacher, obs_b, label_b, w, tc.ld, warmup)
            loss = w.alpha * loss_ld if ppo is not None else loss_ld
            if ppo is not None:
                if len(order) < tc.ppo.minibatch // 2:
                    order = np.concatenate([order, self.rng.permutation(len(on))])
                i, order = order[: tc.ppo.minibatch], order[tc.ppo.minibatch :]
                b = PPOBatch(*(x[i] for x in (ppo.obs, ppo.critic, ppo.action, ppo.old_logp, ppo.old_mu, ppo.old_value, ppo.advantage, ppo.ret)))
                mu = self.actor(b.obs)[0]
                loss_ppo, pparts = ppo_loss(mu, self.actor.log_std, self.critic(b.critic), b, tc.ppo)
                # the optimiser runs at the distillation rate; the PPO term is weighted so that it moves at
                # its own, KL-adapted rate (the KL rule must not stall the distillation)
                loss = loss + (1 - w.alpha) * (self.lr / tc.ld.bc_lr) * loss_ppo
                parts.update(pparts)
            self.opt.zero_grad()
            if not torch.isfinite(loss):
                logs.setdefault("nonfinite_steps", []).append(1.0)  # reported, and the step is not taken
                continue
            loss.backward()
            for module in self._modules:  # each network's gradient clipped on its own: the critic's does not squash the actor's
                torch.nn.utils.clip_grad_norm_(module.parameters(), tc.ppo.max_grad_norm)
            self.opt.step()
            with torch.no_grad():
                self.actor.log_std.clamp_(max=tc.network.max_log_std)
            if ppo is not None:
                with torch.no_grad():  # the KL of this step on its PPO minibatch
                    kl = float(gaussian_kl(mu.detach(), self.actor.log_std, self.actor(b.obs)[0], self.actor.log_std).mean())
                parts["kl"] = kl
                self.lr = adapt_lr(self.lr, kl, tc.ppo)
            for k, v in parts.items():
                logs.setdefault(k, []).append(v)
        out = {f"loss/{k}": float(np.mean(v)) for k, v in logs.items()}
        out["train/lr"] = self.lr
        out["train/steps"] = float(max(n_ppo, n_ld))
        out["train/action_std"] = float(torch.exp(self.actor.log_std.detach()).mean())
        return out

    def final_fit(self) -> dict[str, float]:
        """The last stage of a run: ``ld.final_steps`` distillation steps on the whole aggregated
        buffer (no PPO, cosine-decayed rate, a fresh optimiser) on a copy of the student and teacher.
        DAgger's final policy is the one fit to the aggregate of every iteration's labels; the
        iterations' short updates chase a growing buffer. The copy is what ``export`` ships; the
        training state itself is untouched, so a resumed run goes on exactly."""
        import copy

        tc, n = self.tc, self.tc.ld.final_steps
        actor, teacher = copy.deepcopy(self.actor), copy.deepcopy(self.teacher)
        params = [p for m in (actor, teacher) if m is not None for p in m.parameters()]
        opt = torch.optim.Adam(params, lr=tc.ld.bc_lr)
        rng = np.random.default_rng([tc.seed, self.iteration])
        logs: dict[str, list[float]] = {}
        with torch.random.fork_rng():  # the training state's torch RNG is not advanced
            torch.manual_seed(tc.seed + self.iteration)
            self._final_steps(actor, teacher, opt, rng, n, logs)
        self.final_actor = {k: v.detach().clone() for k, v in actor.state_dict().items()}
        self.final_iteration = self.iteration
        return {f"final/{k}": float(np.mean(v[-100:])) for k, v in logs.items()}

    def _final_steps(self, actor, teacher, opt, rng: np.random.Generator, n: int, logs: dict) -> None:
        tc = self.tc
        for k in range(n):
            for g in opt.param_groups:
                g["lr"] = 0.5 * tc.ld.bc_lr * (1.0 + np.cos(np.pi * k / n))
            obs_b, label_b = self.buffer.sample(rng, tc.ld.final_batch)
            loss, parts = ld_loss(actor, teacher, obs_b, label_b, self.w, tc.ld, warmup=False)
            opt.zero_grad()
            loss.backward()
            for module in (actor, teacher):
                if module is not None:
                    torch.nn.utils.clip_grad_norm_(module.parameters(), tc.ppo.max_grad_norm)
            opt.step()
            for key, v in parts.items():
                logs.setdefault(key, []).append(v)

    # ------------------------------------------------------------------ the loop

    def _log(self, row: dict) -> None:
        if self._tb is None:
            from torch.utils.tensorboard import SummaryWriter

            self._tb = SummaryWriter(str(self.out / "tb"))
        for k, v in row.items():
            if isinstance(v, (int, float)) and np.isfinite(v):
                self._tb.add_scalar(k, v, self.samples)
        self._tb.flush()
        with open(self.out / "metrics.jsonl", "a") as f:
            f.write(json.dumps(row) + "\n")

    @staticmethod
    def episode_stats(results: list[Result], prefix: str) -> dict[str, float]:
        eps = [e for r in results for e in r.episodes]
        errs = [r.error.splitlines()[0] for r in results if r.error]
        row: dict[str, float] = {f"{prefix}/episodes": float(len(results)), f"{prefix}/lives": float(len(eps)), f"{prefix}/failed": float(len(errs))}
        if eps:
            row[f"{prefix}/falls"] = float(np.mean([e.stats.fell for e in eps]))
            row[f"{prefix}/reward_per_tick"] = float(np.mean([e.stats.reward / max(e.stats.ticks, 1) for e in eps]))
            row[f"{prefix}/episode_s"] = float(np.mean([e.stats.ticks for e in eps]) * POLICY_DT)
            row[f"{prefix}/labelled"] = float(sum(e.stats.labels for e in eps) / max(sum(e.stats.ticks for e in eps), 1))
            td = np.array([x for e in eps for x in e.stats.touchdown_errors], float).reshape(-1, 2)
            if len(td):
                row[f"{prefix}/e2d_mm"], row[f"{prefix}/e3d_mm"] = (1e3 * td.mean(0)).tolist()
            for k in eps[0].stats.terms:
                row[f"{prefix}/term_{k}"] = float(np.mean([e.stats.terms.get(k, 0.0) for e in eps]))
        return row

    def train(self, progress: bool = True) -> None:
        tc = self.tc
        pool = make_pool(tc, self.backend)
        bar = None
        if progress:
            from tqdm import tqdm

            bar = tqdm(total=tc.iterations, initial=self.iteration, desc=f"train {tc.role}", unit="it")
        try:
            if self.pending is None:
                self.pending = self.next_tasks(self.iteration)
            handle = pool.submit(self.pending) if self.iteration < tc.iterations else None
            while self.iteration < tc.iterations:
                t0 = time.perf_counter()
                results = pool.gather(handle)  # 2. collect (started while the last update ran)
                t_wait = time.perf_counter() - t0
                done, level, p_exp = self.pending, self.pending[0].spec.level, self.pending[0].expert_prob
                self.pending = self.next_tasks(self.iteration + 1)  # 1. schedule the next iteration ...
                handle = pool.submit(self.pending) if self.iteration + 1 < tc.iterations else None  # ... and start it now
                eps = [e for r in results for e in r.episodes if len(e.reward) > 0]
                row: dict = {"iteration": self.iteration, "level": level, "expert_prob": p_exp, **self.episode_stats(results, "rollout")}
                row["errors"] = [r.error.splitlines()[0] for r in results if r.error]
                t_up = time.perf_counter()
                if eps:
                    self.aggregate(eps)  # 3
                    data = self.advantages(eps, done[0].weights["log_std"])  # 4
                    row.update(self.update(data, warmup=self.iteration < tc.ld.warmup_iterations and self.teacher is not None))  # 5: the warm-up trains the teacher; variants without one have none
                    self.samples += int(sum(len(e.reward) for e in eps))
                row["time/wait_collect_s"], row["time/update_s"] = t_wait, time.perf_counter() - t_up
                if tc.eval.episodes and (self.iteration + 1) % tc.eval.every == 0:  # 6
                    row.update(self.episode_stats(run_evaluation(tc, self.tasks(1.0, 0.0, tc.eval.episodes, explore=False), self.backend), "eval"))
                self.iteration += 1
                dt = time.perf_counter() - t0
                self.wall += dt
                row.update({"samples": self.samples, "buffer": self.buffer.size, "wall_s": self.wall, "samples_per_s": sum(len(e.reward) for e in eps) / dt})
                self._log(row)  # 7
                if self.iteration % tc.checkpoint_every == 0 or self.iteration == tc.iterations:
                    self.save()
                if bar is not None:
                    bar.update(1)
                    bar.set_postfix(falls=row.get("rollout/falls"), rec=row.get("loss/rec_student"), samples=self.samples)
            if tc.ld.final_steps and self.final_iteration != self.iteration and self.iteration >= tc.iterations:  # 8. the final fit
                t0 = time.perf_counter()
                row = {"iteration": self.iteration, **self.final_fit()}
                self.wall += time.perf_counter() - t0
                row.update({"samples": self.samples, "buffer": self.buffer.size, "wall_s": self.wall})
                self._log(row)
                self.save()
        finally:
            if bar is not None:
                bar.close()
            pool.close()
            if self._tb is not None:
                self._tb.close()
