"""`strider-plan demo`: the main job on one scenario, stage by stage, every output in one folder.

The stages are the toolkit's own commands, run in-process in pipeline order, so the demo shows
exactly what a user gets from each:

1. `check`      validate the scenario;
2. `show`       the foothold filter's verdicts over the terrain (filter.png);
3. `plan`       the OMPL footstep plan of its `footsteps` tasks (plan.json, plan.png);
4. `ik`         kinematic playback through the whole-body IK and the command generator (ik.json);
5. `run`        MuJoCo with the model-based experts: metrics.json and the paper's Fig. 5 plot
                (fig5.png), plus a video with `--video`;
6. `run`        again with the shipped learned policies (``policies/student_g1`` legs,
                ``policies/upper_g1`` arms; the expert for a role none is shipped for):
                metrics_learned.json, fig5_learned.png (``--no-learned`` skips it).

A stage that fails is reported and the demo goes on; the exit code is the first failure's.
"""

from __future__ import annotations

import argparse
import time
import traceback
from pathlib import Path


def learned_pair() -> tuple[str, str] | None:
    """The shipped learned policies (``policies/student_g1``, ``policies/upper_g1``); where only one
    is shipped, the expert takes the other role. None where neither is."""
    from .sim.registry import POLICIES_DIR

    lo, up = POLICIES_DIR / "student_g1", POLICIES_DIR / "upper_g1"
    if not lo.is_dir() and not up.is_dir():
        return None
    return (str(lo) if lo.is_dir() else "expert", str(up) if up.is_dir() else "expert")


def stages(scenario: str, out: Path, video: bool, lower: str, upper: str, learned: tuple[str, str] | None = None) -> list[tuple[str, list[str]]]:
    run = ["run", scenario, "--lower", lower, "--upper", upper, "--json", str(out / "metrics.json"), "--plot", str(out / "fig5.png"), "--no-progress"]
    if video:
        run += ["--video", str(out / "run.mp4")]
    extra = []
    if learned is not None:
        lo, up = learned
        extra = [
            (
                f"MuJoCo run with the learned policies ({lo} / {up})",
                ["run", scenario, "--lower", lo, "--upper", up, "--json", str(out / "metrics_learned.json"), "--plot", str(out / "fig5_learned.png"), "--no-progress"],
            )
        ]
    return [
        ("validate the scenario", ["check", scenario]),
        ("foothold filter over the terrain", ["show", scenario, "--png", str(out / "filter.png")]),
        ("footstep plan (OMPL + filter)", ["plan", scenario, "--json", str(out / "plan.json"), "--png", str(out / "plan.png")]),
        ("whole-body IK playback of the task list", ["ik", scenario, "--json", str(out / "ik.json")]),
        ("MuJoCo run with the experts", run),
        *extra,
    ]


def run_demo(scenario: str, out: Path, video: bool = False, lower: str = "expert", upper: str = "expert", learned: bool = True) -> int:
    from .cli import main

    out.mkdir(parents=True, exist_ok=True)
    results = []
    pair = learned_pair() if learned else None
    if learned and pair is None:
        print("(no policies/student_g1 or policies/upper_g1: the learned-policy stage is skipped)")
    for title, argv in stages(scenario, out, video, lower, upper, pair):
        print(f"\n== {title}: strider-plan {' '.join(argv)}", flush=True)
        t0 = time.perf_counter()
        try:
            code = main(argv)
        except Exception:  # a crash in one stage is reported in full, and the next stage still runs
            traceback.print_exc()
            code = 1
        results.append((title, code, time.perf_counter() - t0))
    print("\n== summary")
    for title, code, dt in results:
        print(f"  {'ok  ' if code == 0 else f'FAIL({code})'}  {dt:6.1f} s  {title}")
    print(f"outputs in {out}/")
    return next((code for _, code, _ in results if code), 0)


def _demo(args: argparse.Namespace) -> int:
    return run_demo(args.scenario, Path(args.out), args.video, args.lower, args.upper, not args.no_learned)


def register(commands: argparse._SubParsersAction, bench: argparse._SubParsersAction) -> None:
    p = commands.add_parser("demo", help="run the whole pipeline on a scenario: filter, plan, IK, simulation, metrics")
    p.add_argument("scenario", nargs="?", default="scenarios/stairs_box.yaml")
    p.add_argument("--out", default="out/demo")
    p.add_argument("--video", action="store_true", help="also render run.mp4 (slow with software rendering)")
    p.add_argument("--lower", default="expert", help="lower-body policy for the run stage")
    p.add_argument("--upper", default="expert", help="upper-body policy for the run stage")
    p.add_argument("--no-learned", action="store_true", help="skip the second run with the shipped learned policies (policies/student_g1, policies/upper_g1)")
    p.set_defaults(func=_demo)
