"""``strider-plan bench policies``: per-tick inference cost of learned policies against the experts.

The scenario runs with the experts in control; every tick the learned policies build their
observations from the same state and command and act (their actions are not applied), so both
are timed on identical inputs in one process. Printed: CPU ms per tick of the student's and the
upper policy's network call (``act``, one torch thread), of their observation building, and of the
experts' ``act``, and the ratio; and of a second lower expert's ``advance`` on the same inputs (the
unlabelled tick of subset labelling, ``dagger.label_every``: its state moves, no QP). The
interleaved calls run with caches the experts have just used; the recorded observations are then
replayed through the learned pair alone (``alone``: as deployed, no expert between ticks).
"""

from __future__ import annotations

import argparse
import time
from dataclasses import replace


def run_bench(scenario: str, lower: str, upper: str, ticks: int) -> dict[str, float]:
    import torch

    from strider_plan.robots import load_robot_config
    from strider_plan.scenario import load_scenario
    from strider_plan.sim.env import MujocoEnv
    from strider_plan.sim.policy import Controller, Privileged
    from strider_plan.sim.registry import resolve_policy
    from strider_plan.sim.sources import GeneratorSource

    torch.set_num_threads(1)
    scen = load_scenario(scenario)
    cfg = load_robot_config(scen.robot)
    experts = {r: resolve_policy("expert", r, cfg) for r in ("lower", "upper")}
    shadow = resolve_policy("expert", "lower", cfg)  # advanced only, never solved
    learned = {"lower": resolve_policy(lower, "lower", cfg), "upper": resolve_policy(upper, "upper", cfg)}
    env = MujocoEnv(scen, cfg)
    state = env.reset(seed=0)
    source = GeneratorSource(scen, cfg, env.policy_dt, posture=False, kinematic=False)
    ctl = {r: Controller(p, env.hm) for r, p in learned.items()}
    for c in ctl.values():
        c.reset(state.t)
    cpu = {"expert_lower": 0.0, "expert_upper": 0.0, "student_act": 0.0, "upper_act": 0.0, "observations": 0.0, "expert_lower_advance": 0.0}
    n = 0
    recorded: list[dict] = []
    for _ in range(ticks):
        if source.done or state.fallen:
            break
        cmd = source.frame(state)
        c0 = time.process_time()
        q_u = experts["upper"].bound.targets(experts["upper"].act(None, Privileged(state, cmd)))
        c1 = time.process_time()
        ctrl = state.ctrl.copy()
        ctrl[experts["upper"].bound.idx] = q_u
        s_l = replace(state, ctrl=ctrl)
        q_l = experts["lower"].bound.targets(experts["lower"].act(None, Privileged(s_l, cmd)))
        c2 = time.process_time()
        obs = {r: ctl[r].bound.obs.observe(ctl[r].context(s_l, cmd)) for r in ctl}
        recorded.append(obs)
        c3 = time.process_time()
        learned["lower"].act(obs["lower"], None)
        c4 = time.process_time()
        learned["upper"].act(obs["upper"], None)
        c5 = time.process_time()
        shadow.advance(None, Privileged(s_l, cmd))
        c6 = time.process_time()
        for k, dt in (("expert_upper", c1 - c0), ("expert_lower", c2 - c1), ("observations", c3 - c2), ("student_act", c4 - c3), ("upper_act", c5 - c4), ("expert_lower_advance", c6 - c5)):
            cpu[k] += dt
        target = env.q_nominal.copy()
        target[experts["upper"].bound.idx], target[experts["lower"].bound.idx] = q_u, q_l
        state = env.step(target)
        n += 1
    alone = {"student_alone": 0.0, "upper_alone": 0.0}
    for obs in recorded:  # the same observations, the learned pair alone
        c0 = time.process_time()
        learned["lower"].act(obs["lower"], None)
        c1 = time.process_time()
        learned["upper"].act(obs["upper"], None)
        c2 = time.process_time()
        alone["student_alone"] += c1 - c0
        alone["upper_alone"] += c2 - c1
    cpu.update(alone)
    ms = {k: 1e3 * v / max(n, 1) for k, v in cpu.items()}
    ms["ticks"] = float(n)
    ms["learned_ms"] = ms["student_act"] + ms["upper_act"]
    ms["learned_alone_ms"] = ms["student_alone"] + ms["upper_alone"]
    ms["experts_ms"] = ms["expert_lower"] + ms["expert_upper"]
    ms["ratio_experts_over_learned"] = ms["experts_ms"] / max(ms["learned_ms"], 1e-9)
    return ms


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--scenario", default=None, help="scenario YAML (default: the bundled bullet_dodge)")
    p.add_argument("--lower", default="student_g1", help="learned lower policy (a folder or a name under policies/)")
    p.add_argument("--upper", default="upper_g1", help="learned upper policy")
    p.add_argument("--ticks", type=int, default=500, help="ticks to time")


def run_from_args(args: argparse.Namespace) -> int:
    from strider_plan.sim.registry import POLICIES_DIR

    scenario = args.scenario or str(POLICIES_DIR.parent / "scenarios" / "bullet_dodge.yaml")
    ms = run_bench(scenario, args.lower, args.upper, args.ticks)
    print(f"ticks                 : {int(ms['ticks'])}  ({scenario}, experts in control; CPU time, one torch thread)")
    print(f"student act           : {ms['student_act']:.3f} ms/tick")
    print(f"upper act             : {ms['upper_act']:.3f} ms/tick")
    print(f"learned, together     : {ms['learned_ms']:.3f} ms/tick   (+ {ms['observations']:.3f} ms building both observations)")
    print(f"learned, alone        : {ms['learned_alone_ms']:.3f} ms/tick   (student {ms['student_alone']:.3f}, upper {ms['upper_alone']:.3f}: replayed, no expert between ticks)")
    print(f"experts, together     : {ms['experts_ms']:.3f} ms/tick   (lower {ms['expert_lower']:.3f}, upper {ms['expert_upper']:.3f})")
    print(f"ratio experts/learned : {ms['ratio_experts_over_learned']:.1f} x")
    print(f"lower expert, no QP   : {ms['expert_lower_advance']:.3f} ms/tick   (advance: an unlabelled tick; {ms['expert_lower_advance'] / max(ms['expert_lower'], 1e-9):.2f} x its act)")
    return 0
