"""Commands of the sim layer: ``strider-plan run`` and ``strider-plan bench sim``."""

from __future__ import annotations

import argparse
import json
import time
from functools import partial
from pathlib import Path

__all__ = ["register"]


def _run(args: argparse.Namespace) -> int:
    from strider_plan.errors import UserError
    from strider_plan.sim.card import CardError
    from strider_plan.sim.runner import RunOptions, run
    from strider_plan.sim.sources import SourceError

    if not args.target_noise >= 0.0:
        raise UserError(f"run: --target-noise must be >= 0 (rad), got {args.target_noise}")
    window = None
    if args.noise_window is not None:
        try:
            window = tuple(float(v) for v in args.noise_window.split(","))
        except ValueError:
            raise UserError(f"run: --noise-window: expected T0,T1 (seconds), got {args.noise_window!r}") from None
        if not args.target_noise > 0.0:
            raise UserError("run: --noise-window needs --target-noise SIGMA > 0")
    try:
        opts = RunOptions(
            lower=args.lower,
            upper=args.upper,
            seed=args.seed,
            json=args.json,
            video=args.video,
            plot=args.plot,
            viewer=args.viewer,
            duration=args.duration,
            max_time=args.max_time,
            commands=args.commands,
            progress=not args.no_progress,
            reset_noise=args.reset_noise,
            target_noise=args.target_noise,
            noise_window=window,
            trace=args.trace,
        )
    except ValueError as e:  # RunOptions checks the window's range (the target noise is checked above)
        raise UserError(f"run: --noise-window: {e}") from None
    try:
        res = run(args.scenario, opts)
    except (CardError, SourceError) as e:
        raise UserError(str(e)) from None
    rep = res.report
    print(f"{rep['scenario']}: lower={args.lower} upper={args.upper} seed={args.seed}  sim {rep['sim_time_s']:.2f} s in {rep['wall_time_s']:.1f} s wall")
    print(f"fell: {rep['fell']}" + (f" at {rep['fall_time_s']:.2f} s ({rep['fall_reason']})" if rep["fell"] else ""))
    if rep["contact_cap_ticks"]:
        print(f"warning: on {rep['contact_cap_ticks']} policy steps a geom pair reached MuJoCo's contact cap and lost contacts (a height field finer than the sole?)")
    for k, v in rep["summary"].items():
        print(f"  {k:20s} {'null' if v is None else (f'{v:.3f}' if isinstance(v, float) else v)}")
    for what, p in res.files.items():
        print(f"{what}: {p}")
    return 0


def _bench(args: argparse.Namespace) -> int:
    import numpy as np

    from strider_plan.scenario import load_scenario
    from strider_plan.sim.batch import BatchEnv
    from strider_plan.sim.config import SimConfig
    from strider_plan.sim.env import MujocoEnv

    scen = load_scenario(args.scenario)
    cfg = SimConfig() if args.timestep is None else SimConfig(timestep=args.timestep, decimation=args.decimation)
    env = MujocoEnv(scen, config=cfg)
    env.reset()
    q = env.q_nominal
    n = max(1, round(args.seconds / env.policy_dt))
    rows = []

    def timed(fn, steps):
        t0 = time.perf_counter()
        for _ in range(steps):
            fn()
        return time.perf_counter() - t0

    wall = timed(lambda: env.step_targets_only(q), n)
    rows.append(("1 env, no state read", 1, n, wall))
    env.reset()
    wall = timed(lambda: env.step(q), n)
    rows.append(("1 env, SimState read each step", 1, n, wall))
    for threads in (1, 2):
        b = BatchEnv(scen, args.n, env.cfg, cfg, threads=threads)
        b.reset()
        Q = np.tile(q, (args.n, 1))
        nb = max(1, n // args.n)
        wall = timed(partial(b.step, Q, read_state=True), nb)
        rows.append((f"batch {args.n}, {threads} thread(s), state read", args.n, nb, wall))
        b.close()
    import os

    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"scenario {scen.name}: timestep {env.dt} s, decimation {env.decimation} (policy {1 / env.policy_dt:.0f} Hz); {os.cpu_count()} CPUs, load average {load:.1f} (figures scale with free cores)")
    print(f"{'case':40s} {'policy steps/s':>15s} {'sim steps/s':>12s} {'us/sim step':>12s} {'real-time x':>12s}")
    out = []
    for name, k, steps, wall in rows:
        ps = k * steps / wall
        ss = ps * env.decimation
        rtf = ps * env.policy_dt
        print(f"{name:40s} {ps:15.0f} {ss:12.0f} {1e6 / ss:12.1f} {rtf:12.1f}")
        out.append({"case": name, "envs": k, "policy_steps_per_s": ps, "sim_steps_per_s": ss, "real_time_factor": rtf})
    if args.json:
        Path(args.json).write_text(json.dumps(out, indent=1))
    return 0


def register(commands: argparse._SubParsersAction, bench: argparse._SubParsersAction) -> None:
    p = commands.add_parser("run", help="run a scenario in MuJoCo: plan -> IK -> commands -> policies -> metrics")
    p.add_argument("scenario", type=Path)
    p.add_argument("--lower", default="hold", help="lower policy: expert | hold | replay | NAME (policies/NAME) | PATH (card or its folder)")
    p.add_argument("--upper", default="hold", help="upper policy: expert | hold | replay | NAME | PATH")
    p.add_argument("--seed", type=int, default=0, help="draws the reset noise and seeds OMPL (the footstep plan's body path): the same seed, the same run")
    p.add_argument("--reset-noise", type=float, default=0.0, metavar="K", help="reset noise scale (0: deterministic; 1: joints 0.02 rad, 0.05 rad/s, base 0.02 m, 0.05 rad, 0.05 m/s; drawn by --seed)")
    p.add_argument("--target-noise", type=float, default=0.0, metavar="SIGMA", help="σ (rad) of Gaussian noise on each of the lower policy's joint targets every tick (drawn by --seed)")
    p.add_argument("--noise-window", metavar="T0,T1", help="with --target-noise: the noise only at sim times in [T0, T1) s (a burst to recover from)")
    p.add_argument("--json", type=Path, help="write the metrics JSON here")
    p.add_argument(
        "--trace",
        type=Path,
        help="write the lower expert's per-tick internals here (DCM, ZMP, QP forces and CoP, swing); print a window with strider-plan trace FILE --from T0 --to T1",
    )
    p.add_argument("--video", type=Path, help="write an offscreen-rendered mp4 here (MUJOCO_GL=egl|osmesa)")
    p.add_argument("--plot", type=Path, help="write the overhead foothold plot (Fig. 5) here")
    p.add_argument("--viewer", action="store_true", help="MuJoCo passive viewer (meshcat when there is no display)")
    p.add_argument("--duration", type=float, help="stop after this many seconds (default: when all tasks are done)")
    p.add_argument("--max-time", type=float, default=120.0, help="hard stop (s) if the tasks never finish")
    p.add_argument("--commands", choices=["generator", "scripted"], default="generator", help="command stream: strider_plan.commands, or the sim layer's scripted stand-in")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=_run)

    b = bench.add_parser("sim", help="env steps/s and real-time factor: one env, and a batch on 1 and 2 threads")
    b.add_argument("--scenario", type=Path, default=Path(__file__).resolve().parents[2] / "scenarios" / "flat_walk.yaml")
    b.add_argument("--n", type=int, default=8, help="environments in the batch")
    b.add_argument("--seconds", type=float, default=10.0, help="simulated seconds per case (single env)")
    b.add_argument("--timestep", type=float, help="override the simulator step (s)")
    b.add_argument("--decimation", type=int, default=4)
    b.add_argument("--json", type=Path)
    b.set_defaults(func=_bench)
