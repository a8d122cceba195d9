"""`strider-plan`: one console script; each concern registers its own subcommands.

A concern's `cli` module exposes `register(commands, bench)`: `commands` is the top-level
subparser set, `bench` the one under `strider-plan bench`. Each command's handler returns the exit
code. User errors (a bad scenario, a bad argument value) exit 2 with the message on stderr.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from .errors import UserError
from .scenario import ScenarioError

__all__ = ["COMMAND_MODULES", "UserError", "build_parser", "main"]

#: Modules that contribute commands, in the order their commands are listed.
COMMAND_MODULES = (
    "strider_plan.footholds.cli",
    "strider_plan.planning.cli",
    "strider_plan.bench.cli",
    "strider_plan.wbik.cli",
    "strider_plan.commands.cli",
    "strider_plan.sim.cli",
    "strider_plan.experts.cli",
    "strider_plan.viz.cli",
    "strider_plan.learning.cli",
    "strider_plan.demo",
)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="strider-plan", description=__doc__.splitlines()[0])
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    bench_parser = commands.add_parser("bench", help="benchmarks that print their figures")
    bench = bench_parser.add_subparsers(dest="bench", required=True, metavar="BENCH")
    for name in COMMAND_MODULES:
        try:
            module = importlib.import_module(name)
        except ModuleNotFoundError as e:
            if e.name == name:  # a concern that has no commands yet
                continue
            raise
        module.register(commands, bench)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except (ScenarioError, UserError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
