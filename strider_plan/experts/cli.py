"""``strider-plan bench experts`` (closed-loop expert benchmark, ``strider_plan.experts.bench``) and
``strider-plan bench seeds`` (the experts over seeds of scenarios with reset noise, ``.sweep``)."""

from __future__ import annotations

import argparse


def register(commands: argparse._SubParsersAction, bench: argparse._SubParsersAction) -> None:
    from .bench import add_arguments, run_from_args

    b = bench.add_parser("experts", help="expert closed loop: pushes, step touchdown errors, walking, per-tick cost")
    add_arguments(b)
    b.set_defaults(func=run_from_args)

    from . import sweep

    b = bench.add_parser("seeds", help="experts over seeds of scenarios with reset noise: falls/N, e_2D/e_3D, wrist MAE, velocity error, CPU per tick")
    sweep.add_arguments(b)
    b.set_defaults(func=sweep.run_from_args)
