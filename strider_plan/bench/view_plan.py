"""The click page's "plan to here", timed in-process: `python -m strider_plan.bench.view_plan`.

It builds the page's session (`viz.session.FootstepSession`, no browser, no meshcat), clicks the
README screenshot's eight steps on stairs_box (up to the first tread), then makes the call the
page's "plan to here" makes (`FootstepPlanner.plan` from the session's stance, its next side
first, the page's time limit) to the screenshot's goal, `--repeats` times, and prints the wall
and CPU time of each (the first includes the goal's cost-to-go field, later ones reuse it), the
status and the step count. Every plan's footholds are re-checked with `verify_plan`.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

#: The README screenshot's clicked steps on stairs_box (side, x, y, yaw) and its goal.
CLICKS: tuple[tuple[str, float, float, float], ...] = (
    ("left", 0.30, 0.12, 0.0),
    ("right", 0.60, -0.12, 0.0),
    ("left", 0.90, 0.12, 0.0),
    ("right", 1.20, -0.12, 0.0),
    ("left", 1.50, 0.12, 0.0),
    ("right", 1.60, -0.12, 0.0),
    ("left", 1.92, 0.12, 0.0),
    ("right", 1.92, -0.12, 0.0),
)
GOAL = (4.30, 0.0, 0.0)
SCENARIO = Path(__file__).resolve().parents[2] / "scenarios" / "stairs_box.yaml"


def time_plan_to_here(scenario: Path = SCENARIO, repeats: int = 5, planner: str | None = None) -> list[dict]:
    """Click `CLICKS` in a fresh session of `scenario`, then time "plan to here" to `GOAL`."""
    from ..planning.planner import verify_plan
    from ..viz.session import FootstepSession

    s = FootstepSession.from_file(scenario)
    for side, x, y, yaw in CLICKS:
        v = s.evaluate(x, y, yaw, side)  # type: ignore[arg-type]
        if not v.accepted:
            raise RuntimeError(f"{scenario.name}: the screenshot's click {side} ({x}, {y}) is rejected: {', '.join(v.reasons)}")
        s.add(v)
    out = []
    for _ in range(repeats):
        w0, c0 = time.perf_counter(), time.process_time()
        plan = s.planner.plan(s.stance, GOAL, first_side=s.next_side(), time_limit=s.params.plan_time_limit, planner=planner)
        wall, cpu = time.perf_counter() - w0, time.process_time() - c0
        out.append({"status": plan.status, "steps": len(plan.steps), "wall_ms": wall * 1e3, "cpu_ms": cpu * 1e3, "invalid": len(verify_plan(plan, s.planner.checker)), "message": plan.message})
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--planner", default=None, help="planner name (default: the planner's default)")
    args = ap.parse_args(argv)
    runs = time_plan_to_here(repeats=args.repeats, planner=args.planner)
    for i, r in enumerate(runs):
        print(f"plan to here {i + 1}: {r['status']}, {r['steps']} steps, wall {r['wall_ms']:.1f} ms, cpu {r['cpu_ms']:.1f} ms, invalid steps {r['invalid']}  ({r['message'][:120]})")
    print(f"median wall {np.median([r['wall_ms'] for r in runs]):.1f} ms, cpu {np.median([r['cpu_ms'] for r in runs]):.1f} ms")
    return 0 if all(r["status"] == "solved" and r["invalid"] == 0 for r in runs) else 1


if __name__ == "__main__":
    raise SystemExit(main())
