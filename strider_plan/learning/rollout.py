"""One training episode: the mode-selected experts label every tick, the student acts in segments.

A tick reads as its stages (the runner's order: the upper body acts first, the lower body sees the
arms' new targets):

1. command: the scenario's command generator ticks on the measured state;
2. upper: the upper expert labels; the upper student acts in its segments (``role: upper``); for
   ``role: student`` the arms are driven by ``TrainConfig.arms`` (the upper expert, or the shipped
   upper policy the student is deployed beside; with a list, the worker draws one per episode);
3. lower: the lower expert labels; the student acts in its segments (``role: student``);
4. step the simulator with both targets (objects attached as the command says, pushes applied);
5. reward, and the sample (actor and critic observations, label, executed action, who acted).

Segments of random length (``DAggerConfig.segment``) each go to the expert with probability
``expert_prob`` (the mixing schedule) or to the student, which then samples from its Gaussian
(exploration) unless ``explore`` is off (evaluation). The expert runs every tick either way, so
its internal state (phases, swing, DCM plan) follows the state the student leads it to, and
every visited state gets its label. With subset labelling (``DAggerConfig.label_every`` k > 1)
the trained role's expert solves its QP on every k-th tick where the student acts and only
advances its state on the others (the labels it gives are those of an expert solving every tick,
to the bit); those ticks carry no label (``Episode.labelled``). An episode ends on a fall, when
the command stream is done, or at ``CurriculumConfig.episode_time``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace

import numpy as np

from strider_plan.robots import SIDES, RobotConfig
from strider_plan.scenario import Scenario
from strider_plan.sim.command import channel_index
from strider_plan.sim.config import DomainRandomization, ResetNoise, SimConfig
from strider_plan.sim.env import MujocoEnv
from strider_plan.sim.policy import Controller, Policy, Privileged
from strider_plan.sim.sources import GeneratorSource

from .cards import NetworkPolicy, Role
from .config import CurriculumConfig, DAggerConfig
from .curriculum import EpisodeSpec
from .rewards import RewardContext, RewardFunction

__all__ = ["Episode", "EpisodeStats", "RolloutSetup", "run_episode", "RESET_NOISE"]

#: Reset noise at scale 1 (the runner's ``--reset-noise 1.0``).
RESET_NOISE = ResetNoise(joint_pos=0.02, joint_vel=0.05, base_xy=0.02, base_yaw=0.05, base_lin_vel=0.05)


@dataclass
class EpisodeStats:
    kind: str
    seed: int
    ticks: int
    student_ticks: int
    labels: int  #: ticks with an expert label
    fell: bool
    fall_time: float | None
    reward: float
    terms: dict[str, float]
    touchdown_errors: list[tuple[float, float]]  #: (e_2D, e_3D) in m of every commanded swing foot's touchdown
    wall_s: float
    expert_ms: float
    failed: str | None = None


@dataclass
class Episode:
    """The samples of one episode (float32 arrays, one row a tick) and its statistics."""

    obs: np.ndarray
    critic: np.ndarray
    label: np.ndarray  # NaN rows where ``labelled`` is False
    labelled: np.ndarray  # bool: the expert labelled this tick
    action: np.ndarray
    mu: np.ndarray  # the behaviour policy's action mean (where the student acted)
    student: np.ndarray  # bool: the student acted
    reward: np.ndarray
    terminal: bool  # ended by a fall (no bootstrap)
    stats: EpisodeStats
    extra: dict = field(default_factory=dict)


def _smooth_offsets(rng: np.random.Generator, n: int, dt: float, amp: float) -> np.ndarray:
    """(n, 2, 3) smooth random offsets: a sum of three random sinusoids per axis, peak ≈ amp."""
    t = np.arange(n) * dt
    out = np.zeros((n, 2, 3))
    for _ in range(3):
        f = rng.uniform(0.1, 0.6, size=(2, 3))
        ph = rng.uniform(0, 2 * np.pi, size=(2, 3))
        out += np.sin(2 * np.pi * f[None] * t[:, None, None] + ph[None]) * rng.uniform(0, amp / 2, size=(2, 3))[None]
    return out


@dataclass
class RolloutSetup:
    """What stays fixed across one worker's episodes of an iteration."""

    cfg: RobotConfig
    role: Role
    experts: dict  # "lower" / "upper" -> the expert policies (built once per worker)
    student: NetworkPolicy
    log_std: np.ndarray  # exploration noise of the student's Gaussian
    expert_prob: float  # probability that the expert acts in a segment
    dagger: DAggerConfig
    curriculum: CurriculumConfig
    rewards: RewardFunction
    explore: bool = True  # False: the student acts on its mean (evaluation)
    arms: Policy | None = None  # role student: the policy driving the arms (None: the upper expert)


def run_episode(spec: EpisodeSpec, setup: RolloutSetup) -> list[Episode]:
    """Run one episode (see the module docstring). A fall ends a *life*: the scene (compiled once,
    the costly part of an episode's set-up) is reset and a new life starts, until the episode's
    tick budget is spent or its command stream is done; one :class:`Episode` per life."""
    from strider_plan.planning.ompl_body import seed_ompl

    seed_ompl(spec.seed)
    scen = Scenario.model_validate(spec.scenario)
    c = setup.curriculum
    n = RESET_NOISE
    k = c.reset_noise
    sim_cfg = replace(SimConfig(), reset_noise=ResetNoise(n.joint_pos * k, n.joint_vel * k, n.base_xy * k, n.base_yaw * k, n.base_lin_vel * k))
    env = MujocoEnv(scen, setup.cfg, sim_cfg)
    for pol in (*setup.experts.values(), *([setup.arms] if setup.arms is not None else [])):  # the experts' and the arms' gains (the student's card keeps the robot's)
        env.set_gains(pol.bound.kp[pol.bound.idx], pol.bound.kd[pol.bound.idx], pol.bound.joints)
    if (c.friction, c.link_mass, c.gains) != ((1.0, 1.0),) * 3:
        env.randomize(DomainRandomization(friction=c.friction, link_mass=c.link_mass, kp=c.gains, kd=c.gains), np.random.default_rng(spec.seed + 1))
    budget = round(c.episode_time / env.policy_dt)
    lives: list[Episode] = []
    while budget > 0:
        ep = _life(env, scen, spec, len(lives), budget, setup)
        lives.append(ep)
        budget -= max(ep.stats.ticks, 1)
        if not ep.terminal:  # done, cut by the budget, or failed: no new life
            break
    return lives


def _life(env: MujocoEnv, scen: Scenario, spec: EpisodeSpec, life: int, n_ticks: int, setup: RolloutSetup) -> Episode:
    cfg, role, experts, student, log_std = setup.cfg, setup.role, setup.experts, setup.student, setup.log_std
    expert_prob, dagger, curriculum, rewards, explore = setup.expert_prob, setup.dagger, setup.curriculum, setup.rewards, setup.explore
    t_wall = time.perf_counter()
    seed = spec.seed + 7919 * life
    rng = np.random.default_rng(seed)
    for pol in experts.values():
        pol.reset()
    state = env.reset(seed=seed)
    source = GeneratorSource(scen, cfg, env.policy_dt, posture=False, kinematic=False)
    ctl = Controller(student, env.hm, env.config.height_scan_n, env.config.height_scan_spacing)
    ctl.reset(state.t)
    arms = Controller(setup.arms, env.hm, env.config.height_scan_n, env.config.height_scan_spacing) if setup.arms is not None and role == "student" else None
    if arms is not None:
        arms.reset(state.t)
    sb = student.bound
    offsets = _smooth_offsets(rng, n_ticks, env.policy_dt, curriculum.hand_offset) if spec.kind == "upper" else None
    push_tick = int(rng.integers(n_ticks // 4, n_ticks)) if rng.random() < curriculum.push_prob else -1
    std = np.exp(log_std)
    rows: dict[str, list] = {k: [] for k in ("obs", "critic", "label", "labelled", "action", "mu", "student", "reward")}
    no_label = np.full(sb.n_action, np.nan)
    terms_sum: dict[str, float] = {}
    touch: list[float] = []
    target_w: dict[int, np.ndarray] = {}
    seg_end, student_on = -1, False
    prev_a = np.zeros(sb.n_action)
    prev_contact, prev_feet = state.contact.copy(), state.foot_pos.copy()
    expert_cpu, failed, terminal = 0.0, None, False
    for tick in range(n_ticks):
        if source.done:
            break
        # 1. command
        try:
            cmd = source.frame(state)
        except Exception as e:
            failed = f"command source: {type(e).__name__}: {e}"
            break
        if offsets is not None and cmd.hand_pos is not None:
            cmd = replace(cmd, hand_pos=cmd.hand_pos + offsets[tick])
        if tick > seg_end:
            seg_end = tick + int(rng.uniform(*dagger.segment) / env.policy_dt)
            student_on = rng.random() >= expert_prob
        # 2.-3. upper, then lower; the expert of the trained role labels (or only advances on an
        # unlabelled tick), the student may act
        labelled = not student_on or tick % dagger.label_every == 0
        c0 = time.process_time()
        if arms is not None:
            idx_u, q_u = arms.act(state, cmd)
        else:
            idx_u, q_u = _expert_targets(experts["upper"], state, cmd, solve=labelled or role != "upper")
        ctrl = state.ctrl.copy()
        if role == "upper":
            q_u, a, mu, label, obs, crit = _student_tick(ctl, sb, state, cmd, q_u, student_on, explore, std, rng, dagger)
        ctrl[idx_u] = q_u
        state_l = replace(state, ctrl=ctrl)
        idx_l, q_l = _expert_targets(experts["lower"], state_l, cmd, solve=labelled or role != "student")
        if role == "student":
            q_l, a, mu, label, obs, crit = _student_tick(ctl, sb, state_l, cmd, q_l, student_on, explore, std, rng, dagger)
        expert_cpu += time.process_time() - c0
        # 4. simulator
        target = env.q_nominal.copy()
        target[idx_u], target[idx_l] = q_u, q_l
        env.hold_as(cmd.attach)
        if tick == push_tick:
            ang = rng.uniform(0, 2 * np.pi)
            env.push("torso", curriculum.push_force * rng.uniform(0.3, 1.0) * np.array([np.cos(ang), np.sin(ang), 0.0]), 0.1)
        state = env.step(target)
        # 5. reward and sample
        miss = _touchdown_miss(state, cmd, prev_contact, target_w)
        err = None if miss is None else float(np.linalg.norm(miss))
        if miss is not None:
            touch.append((float(np.linalg.norm(miss[:2])), err))
        foot_vel = (state.foot_pos - prev_feet) / env.policy_dt
        q_role = q_l if role == "student" else q_u
        ctx = RewardContext(state, cmd, a, prev_a, label, q_role, sb.idx, env.kp, env.kd, foot_vel, err, label_weight=1.0 if not student_on else float(dagger.label_every))
        r, parts = rewards(ctx)
        for key, v in parts.items():
            terms_sum[key] = terms_sum.get(key, 0.0) + v
        sample = {"obs": obs, "critic": crit, "label": no_label if label is None else label, "labelled": label is not None, "action": a, "mu": mu, "student": student_on, "reward": r}
        for key, v in sample.items():
            rows[key].append(v)
        prev_a, prev_contact, prev_feet = a, state.contact.copy(), state.foot_pos.copy()
        if state.fallen:
            terminal = True
            break
    ticks = len(rows["reward"])
    stats = EpisodeStats(
        kind=spec.kind,
        seed=spec.seed,
        ticks=ticks,
        student_ticks=int(np.sum(rows["student"])) if ticks else 0,
        labels=int(np.sum(rows["labelled"])) if ticks else 0,
        fell=bool(env.fallen),
        fall_time=env.fall_time,
        reward=float(np.sum(rows["reward"])) if ticks else 0.0,
        terms={k: v / max(ticks, 1) for k, v in terms_sum.items()},
        touchdown_errors=touch,
        wall_s=time.perf_counter() - t_wall,
        expert_ms=1e3 * expert_cpu / max(ticks, 1),
        failed=failed,
    )

    def arr(key: str, width: int) -> np.ndarray:
        return np.asarray(rows[key], np.float32).reshape(ticks, width) if ticks else np.zeros((0, width), np.float32)

    return Episode(
        obs=arr("obs", sb.obs.size),
        critic=arr("critic", sb.privileged.size),
        label=arr("label", sb.n_action),
        labelled=np.asarray(rows["labelled"], bool),
        action=arr("action", sb.n_action),
        mu=arr("mu", sb.n_action),
        student=np.asarray(rows["student"], bool),
        reward=np.asarray(rows["reward"], np.float32),
        terminal=terminal,
        stats=stats,
    )


def _expert_targets(pol, state, cmd, solve: bool = True) -> tuple[np.ndarray, np.ndarray | None]:
    """An expert's joint targets (it reads only the privileged state and the command); with
    ``solve`` False it only advances its state and gives no targets (None)."""
    if not solve:
        pol.advance(None, Privileged(state, cmd))
        return pol.bound.idx, None
    return pol.bound.idx, pol.bound.targets(pol.act(None, Privileged(state, cmd)))


def _student_tick(ctl: Controller, sb, state, cmd, q_expert: np.ndarray | None, student_on: bool, explore: bool, std: np.ndarray, rng: np.random.Generator, dagger: DAggerConfig):
    """The student's observation and action this tick; returns (executed targets, executed action,
    behaviour mean (the student's action mean where it acts), expert label (None on an unlabelled
    tick, where the student acts), actor obs, critic obs). The student's a_{t−1} is the executed action."""
    ctx = ctl.context(state, cmd)
    obs = sb.obs.observe(ctx)
    crit = sb.privileged.observe(ctx)
    label = None if q_expert is None else sb.action_for(q_expert)
    if student_on:
        mu = np.asarray(ctl.policy.act(obs, None), float)
        a = mu + std * rng.standard_normal(mu.shape) if explore else mu
    else:
        mu = label
        a = label + (dagger.action_noise * rng.standard_normal(label.shape) if dagger.action_noise > 0 and explore else 0.0)
    ctl.last_action = a
    return sb.targets(a), a, mu, label, obs, crit


#: The swing-target (x, y, z) channels of the left and the right foot.
_FOOT_CHANNELS = tuple(channel_index([f"{s}_x", f"{s}_y", f"{s}_z"]) for s in SIDES)


def _touchdown_miss(state, cmd, prev_contact: np.ndarray, target_w: dict[int, np.ndarray]) -> np.ndarray | None:
    """World (x, y, z) miss of a foot that touches down this tick against the last commanded target
    for it (the stance-foot-relative channels turned into the world by the measured stance foot)."""
    if cmd.mode == "step":
        c = cmd.command
        for k, ch in enumerate(_FOOT_CHANNELS):
            rel = c[ch]
            if np.any(rel != 0.0):
                st = 1 - k
                yaw = float(state.foot_yaw[st])
                cs, sn = np.cos(yaw), np.sin(yaw)
                target_w[k] = state.foot_pos[st] + np.array([cs * rel[0] - sn * rel[1], sn * rel[0] + cs * rel[1], rel[2]])
    miss = None
    for k in np.flatnonzero(state.contact & ~prev_contact):
        if k in target_w:
            miss = np.asarray(state.foot_pos[k] - target_w.pop(k), float)
    return miss
