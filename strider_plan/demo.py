"""`strider-plan demo`: the main job on one scenario, stage by stage, outputs in one folder."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from .scenario import load_scenario


def _stage(name: str) -> None:
    print(f"\n== {name}", flush=True)


def run_demo(scenario: str, out: Path) -> int:
    from .footholds.cli import filter_for, render_filter_map

    out.mkdir(parents=True, exist_ok=True)
    _stage("scenario")
    scen = load_scenario(scenario)
    print(f"{scenario}: {len(scen.terrain.features)} terrain features, {len(scen.objects)} objects, {len(scen.tasks)} tasks")

    _stage("foothold filter")
    args = argparse.Namespace(eps=None, z_max=None, kappa=None, c2=None, patch=None)
    filt = filter_for(scen, args)
    print(f"wrote {render_filter_map(scen, filt, out / 'filter.png')}")
    (out / "summary.json").write_text(json.dumps({"scenario": scen.name}, indent=1))
    return 0


def _demo(args: argparse.Namespace) -> int:
    return run_demo(args.scenario, Path(args.out))


def register(commands: argparse._SubParsersAction, bench: argparse._SubParsersAction) -> None:
    p = commands.add_parser("demo", help="the main job on a scenario: filter, plan, IK, simulation, metrics")
    p.add_argument("scenario", nargs="?", default="scenarios/stairs_box.yaml")
    p.add_argument("--out", default="out/demo")
    p.set_defaults(func=_demo)
