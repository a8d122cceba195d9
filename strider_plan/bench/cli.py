"""Command: `bench plan` (every planner on every problem of a generated suite, ``.plan``)."""

from __future__ import annotations

import argparse


def _bench_plan(args: argparse.Namespace) -> int:
    from .plan import main

    return main(args)


def register(commands: argparse._SubParsersAction, bench: argparse._SubParsersAction) -> None:
    from .plan import add_arguments

    p = bench.add_parser("plan", help="batch planning benchmark over a generated, seeded suite")
    add_arguments(p)
    p.set_defaults(func=_bench_plan)
