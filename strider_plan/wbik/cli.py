"""Command: `bench ik` (whole-body IK solve times)."""

from __future__ import annotations

import argparse
import time

import numpy as np


def _bench_ik(args: argparse.Namespace) -> int:
    from ..robots import load_robot_config
    from .solver import HandTarget, IKTargets, Posture, WholeBodyIK

    cfg = load_robot_config(args.robot)
    ik = WholeBodyIK(cfg)
    TL, TR = ik.frame("left_foot"), ik.frame("right_foot")
    hands0 = {s: ik.frame(f"{s}_hand") for s in ("left", "right")}
    rng = np.random.default_rng(0)
    one, warm, cold, cold_it = [], [], [], []
    for _ in range(args.n):
        off = rng.uniform([-0.05, -0.05, -0.1], [0.15, 0.05, 0.1])
        post = Posture(cfg.pelvis_height - rng.uniform(0.0, 0.12), 0.0, rng.uniform(0.0, 0.3), 0.0)
        hands = {s: HandTarget(np.block([[T[:3, :3], (T[:3, 3] + off)[:, None]], [np.zeros((1, 3)), np.ones((1, 1))]])) for s, T in hands0.items()}
        tg = IKTargets(TL, TR, posture=post, hands=hands)
        ik.reset()
        r = ik.solve(tg)
        cold.append(r.solve_time_s)
        cold_it.append(r.iterations)
        t0 = time.perf_counter()
        ik.solver.solve(True)
        ik.robot.update_kinematics()
        one.append(time.perf_counter() - t0)
        r = ik.solve(tg, max_iterations=args.iterations)
        warm.append(r.solve_time_s)

    def ms(a: list[float]) -> str:
        return f"mean {np.mean(a) * 1e3:.3f} ms, median {np.median(a) * 1e3:.3f} ms, p95 {np.percentile(a, 95) * 1e3:.3f} ms"

    print(f"IK bench ({cfg.name}, {args.n} random stand-and-reach targets)")
    print(f"  one QP iteration (placo solve + FK update): {ms(one)}")
    print(f"  warm-start solve, <= {args.iterations} iterations + residuals: {ms(warm)}")
    print(f"  cold solve from q0 to convergence: {ms(cold)}; iterations mean {np.mean(cold_it):.0f}")
    return 0


def register(commands: argparse._SubParsersAction, bench: argparse._SubParsersAction) -> None:
    b = bench.add_parser("ik", help="whole-body IK solve times")
    b.add_argument("--robot", default="g1")
    b.add_argument("-n", type=int, default=50, help="number of random targets")
    b.add_argument("--iterations", type=int, default=3, help="iterations of the warm-start solve")
    b.set_defaults(func=_bench_ik)
