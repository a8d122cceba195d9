"""``strider-plan bench experts``: the closed-loop expert benchmark (``strider_plan.experts.bench``)."""

from __future__ import annotations

import argparse


def register(commands: argparse._SubParsersAction, bench: argparse._SubParsersAction) -> None:
    from .bench import add_arguments, run_from_args

    b = bench.add_parser("experts", help="expert closed loop: pushes, step touchdown errors, walking, per-tick cost")
    add_arguments(b)
    b.set_defaults(func=run_from_args)
