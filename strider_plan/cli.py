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
from .scenario import ScenarioError, load_scenario

__all__ = ["COMMAND_MODULES", "UserError", "build_parser", "main"]

#: Modules that contribute commands, in the order their commands are listed (the scenario's
#: pipeline: footholds, plan, playback, run and its trace, the viewer; training; benchmarks).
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
    "strider_plan.reproduce.cli",
    "strider_plan.demo",
)

EPILOG = """commands by what they act on:
  a scenario file      check, footholds, map, plan, playback, run, view, demo
  a run's trace        trace
  policies             train, export
  benchmarks           bench filter | plan | ik | sim | experts | robustness | policies
"""


def _check(args: argparse.Namespace) -> int:
    scen = load_scenario(args.scenario)
    print(f"{args.scenario}: ok ({len(scen.terrain.features)} terrain features, {len(scen.objects)} objects, {len(scen.tasks)} tasks)")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="strider-plan", description=__doc__.splitlines()[0], epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    p = commands.add_parser("check", help="validate a scenario file against the schema (exit 2 with the errors)")
    p.add_argument("scenario")
    p.set_defaults(func=_check)
    bench_parser = commands.add_parser("bench", help="benchmarks that print their figures")
    bench = bench_parser.add_subparsers(dest="bench", required=True, metavar="BENCH")
    for name in COMMAND_MODULES:
        try:
            module = importlib.import_module(name)
        except ModuleNotFoundError as e:
            if e.name is not None and (name == e.name or name.startswith(e.name + ".")):
                raise ImportError(f"strider_plan.cli.COMMAND_MODULES lists {name}, which does not exist") from e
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
