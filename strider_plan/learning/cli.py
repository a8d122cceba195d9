"""``strider-plan train student|upper CONFIG --out runs/NAME [--resume] [--backend local|ray]`` and
``strider-plan export RUN --out policies/NAME``."""

from __future__ import annotations

import argparse
import json
from pathlib import Path


def _train(args: argparse.Namespace) -> int:
    from .config import TrainConfigError, load_train_config
    from .trainer import Trainer

    if not args.resume:
        tc = load_train_config(args.config)
        want = "student" if args.role == "student" else "upper"
        if tc.role != want:
            raise TrainConfigError(f"{args.config}: role is {tc.role!r}, but `train {args.role}` was asked for")
    t = Trainer.create(Path(args.config), Path(args.out), args.backend, args.resume, args.iterations)
    print(f"train {t.tc.role} ({t.tc.variant}): {t.tc.iterations} iterations x {t.tc.workers * t.tc.episodes_per_worker} episodes, from iteration {t.iteration}; run folder {args.out}")
    t.train(progress=not args.quiet)
    print(f"done: {t.iteration} iterations, {t.samples} samples, {t.wall / 60:.1f} min; checkpoint {Path(args.out) / 'checkpoint.pt'}")
    return 0


def _export(args: argparse.Namespace) -> int:
    from .export import export_run

    print(json.dumps(export_run(args.run, args.out, args.name), indent=1))
    return 0


def register(commands: argparse._SubParsersAction, bench: argparse._SubParsersAction) -> None:
    p = commands.add_parser("train", help="train the lower-body student or the upper-body policy by LD-PPO (experts as teachers)")
    p.add_argument("role", choices=["student", "upper"])
    p.add_argument("config", help="training config YAML (configs/train/*.yaml)")
    p.add_argument("--out", required=True, help="run folder (checkpoints, TensorBoard logs, data)")
    p.add_argument("--resume", action="store_true", help="continue the run in --out from its checkpoint")
    p.add_argument("--iterations", type=int, default=None, help="train up to this many iterations in all (overrides the config's; with --resume, extends the run)")
    p.add_argument("--backend", choices=["local", "ray"], default="local", help="rollout workers: local processes or Ray actors")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_train)
    p = commands.add_parser("export", help="export a training run as a policy folder (TorchScript + ONNX + model card)")
    p.add_argument("run", help="training run folder")
    p.add_argument("--out", required=True, help="policy folder to write (e.g. policies/student_g1)")
    p.add_argument("--name", default=None, help="policy name in the card")
    p.set_defaults(func=_export)
    from . import bench as policy_bench

    b = bench.add_parser("policies", help="inference cost per tick of the learned student and upper policy against the experts, on the same states")
    policy_bench.add_arguments(b)
    b.set_defaults(func=policy_bench.run_from_args)
