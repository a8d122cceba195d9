"""Commands: `footholds` (judge footholds), `map` (draw the filter's map), `bench filter`."""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

import numpy as np

from ..robots import load_robot_config
from ..scenario import Scenario, load_scenario
from ..terrain.terrain import Terrain
from .filter import FilterParams, FootholdFilter
from .reference import evaluate_one


def add_filter_args(p: argparse.ArgumentParser) -> None:
    """--eps/--z-max/--kappa/--c2/--patch overriding the robot config's filter defaults."""
    p.add_argument("--eps", type=float, help="C1 band / C2 planarity tolerance (m)")
    p.add_argument("--z-max", type=float, help="C3 reachable height change (m)")
    p.add_argument("--kappa", type=float, help="sole envelope inflation")
    p.add_argument("--c2", choices=["planar", "paper"], help="C2 form (default planar)")
    p.add_argument("--patch", type=int, choices=[3, 5, 7], help="samples per patch side")


def filter_for(scen: Scenario, args: argparse.Namespace) -> FootholdFilter:
    """The scenario's height map with the robot's filter defaults and any command-line overrides."""
    cfg = load_robot_config(scen.robot)
    params = FilterParams.from_robot(cfg, eps=args.eps, z_max=args.z_max, kappa=args.kappa, c2=args.c2, patch=args.patch)
    return FootholdFilter(Terrain.from_scenario(scen).heightmap(), params)


def _read_points(path: Path) -> list[dict]:
    from ..errors import UserError

    try:
        pts = json.loads(Path(path).read_text())
    except (OSError, json.JSONDecodeError) as e:
        raise UserError(f"{path}: cannot read points JSON ({e})") from None
    if not isinstance(pts, list):
        raise UserError(f"{path}: expected a JSON list of points")
    out = []
    for i, p in enumerate(pts):
        if not isinstance(p, dict) or not {"x", "y"} <= p.keys():
            raise UserError(f"{path}: [{i}] needs at least 'x' and 'y'")
        extra = set(p) - {"x", "y", "yaw", "stance_yaw", "stance_height"}
        if extra:
            raise UserError(f"{path}: [{i}] unknown keys {sorted(extra)}")
        vals = {k: p.get(k, 0.0) for k in ("x", "y", "yaw", "stance_yaw", "stance_height")}
        for k, v in vals.items():
            if not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v):
                raise UserError(f"{path}: [{i}].{k}: expected a finite number, got {v!r}")
        out.append(vals)
    return out


def _footholds(args: argparse.Namespace) -> int:
    scen = load_scenario(args.scenario)
    pts = _read_points(args.points)
    filt = filter_for(scen, args)

    def col(k: str) -> np.ndarray:
        return np.array([p[k] for p in pts], dtype=float)

    res = filt.evaluate(col("x"), col("y"), col("yaw"), col("stance_yaw"), col("stance_height"))
    records = [res.record(i) for i in range(len(pts))]
    for p, r in zip(pts, records):
        verdict = "accepted" if r["accepted"] else "rejected (" + ", ".join(r["reasons"]) + ")"
        z = "  off map" if r["z"] is None else f"z={r['z']:+.3f}"
        print(f"x={p['x']:+.3f} y={p['y']:+.3f} yaw={p['yaw']:+.2f}  {z}  C1={int(r['c1'])} C2={int(r['c2'])} C3={int(r['c3'])}  {verdict}")
    if args.json:
        Path(args.json).write_text(json.dumps(records, indent=1))
    return 0


def render_filter_map(scen: Scenario, filt: FootholdFilter, out: Path, foot_yaw: float = 0.0, stance_height: float | None = None) -> Path:
    """Top view: the verdict for a foot placed at every cell, stance frame aligned with the world.

    C3 is taken against one stance height for the whole map (default: the terrain under the
    scenario's start), so the map shows where a step from start level could land.
    """
    from ..draw.topview import draw_heightmap, draw_mask, figure_for, save

    hm = filt.hm
    gx, gy = hm.cell_centres()
    sx, sy, _ = scen.start
    h0 = float(hm.lookup(sx, sy)) if stance_height is None else stance_height
    res = filt.evaluate(gx, gy, foot_yaw, 0.0, h0)
    fig, ax = figure_for(hm)
    ax.title.set_fontsize(10)
    draw_heightmap(ax, hm, cmap="gray")
    draw_mask(ax, hm, res.accepted, (0.1, 0.8, 0.2, 0.45))
    draw_mask(ax, hm, ~(res.c1 | res.c2), (0.9, 0.1, 0.1, 0.5))
    draw_mask(ax, hm, (res.c1 | res.c2) & ~res.c3, (0.95, 0.6, 0.0, 0.5))
    ax.plot([sx], [sy], "k^", ms=9, label="start (pelvis)")
    p = filt.params
    ax.set_title(
        f"{scen.name}: green accepted ({np.mean(res.accepted):.0%} of cells), red C1 and C2 fail, orange C3 fails\n"
        f"{p.c2} C2, ε={p.eps} m, z_max={p.z_max} m, κ={p.kappa}; foot yaw {foot_yaw:+.2f} rad; stance at z={h0:+.2f} m"
    )
    ax.legend(loc="upper right", fontsize=8)
    return save(fig, out)


def _show(args: argparse.Namespace) -> int:
    scen = load_scenario(args.scenario)
    path = render_filter_map(scen, filter_for(scen, args), Path(args.png), args.foot_yaw, args.stance_height)
    print(f"wrote {path}")
    return 0


def bench_filter(n: int = 1_000_000, n_baseline: int = 20_000, seed: int = 0, scenario: str | None = None) -> dict:
    """Candidates per second: vectorised filter vs the per-candidate reference, same inputs."""
    from ..robots import load_robot_config

    if scenario:
        scen = load_scenario(scenario)
        hm = Terrain.from_scenario(scen).heightmap()
    else:
        from ..scenario import parse_scenario

        scen = parse_scenario(
            {
                "name": "bench",
                "terrain": {
                    "resolution": 0.02,
                    "size": [8, 3],
                    "origin": [-1, -1.5],
                    "features": [
                        {"type": "stairs", "start": [0.5, 0.0], "width": 1.2, "steps": 4, "tread": 0.3, "riser": 0.12},
                        {"type": "slope", "start": [2.0, 0.0], "length": 2.0, "width": 1.2, "angle_deg": 12},
                        {"type": "rough", "min": [4.2, -1.2], "max": [6.8, 1.2], "amplitude": 0.03, "seed": 1},
                    ],
                },
            }
        )
        hm = Terrain.from_scenario(scen).heightmap()
    filt = FootholdFilter(hm, FilterParams.from_robot(load_robot_config(scen.robot)))
    rng = np.random.default_rng(seed)
    x0, y0, x1, y1 = hm.extent
    x, y = rng.uniform(x0, x1, n), rng.uniform(y0, y1, n)
    yaw, syaw, sh = rng.uniform(-0.5, 0.5, n), rng.uniform(-np.pi, np.pi, n), rng.uniform(0, 0.4, n)
    filt.evaluate(x[:1000], y[:1000], yaw[:1000], syaw[:1000], sh[:1000])  # warm-up
    best = math.inf
    for _ in range(3):
        t0 = time.perf_counter()
        res = filt.evaluate(x, y, yaw, syaw, sh)
        best = min(best, time.perf_counter() - t0)
    t0 = time.perf_counter()
    agree = 0
    for i in range(n_baseline):
        agree += evaluate_one(hm, filt.params, x[i], y[i], yaw[i], syaw[i], sh[i])["accepted"] == bool(res.accepted[i])
    base = time.perf_counter() - t0
    fast, slow = n / best, n_baseline / base
    return {
        "candidates_per_s": fast,
        "baseline_candidates_per_s": slow,
        "ratio": fast / slow,
        "candidates": n,
        "baseline_candidates": n_baseline,
        "agreement": agree / n_baseline,
        "accepted_fraction": float(res.accepted.mean()),
    }


def _bench_filter(args: argparse.Namespace) -> int:
    r = bench_filter(args.candidates, args.baseline_candidates, scenario=args.scenario)
    print(f"vectorised filter : {r['candidates_per_s'] / 1e6:8.2f} M candidates/s  ({r['candidates']} candidates, best of 3)")
    print(f"per-candidate     : {r['baseline_candidates_per_s'] / 1e3:8.2f} k candidates/s  ({r['baseline_candidates']} candidates)")
    print(f"ratio             : {r['ratio']:8.1f} x   (verdicts agree on {r['agreement']:.2%})")
    if args.json:
        Path(args.json).write_text(json.dumps(r, indent=1))
    return 0


def register(commands: argparse._SubParsersAction, bench: argparse._SubParsersAction) -> None:
    p = commands.add_parser("footholds", help="judge footholds of a scenario with the three-criterion filter (accepted, C1/C2/C3 verdicts)")
    p.add_argument("scenario")
    p.add_argument("--points", required=True, type=Path, help='JSON list of {"x","y","yaw","stance_yaw","stance_height"}')
    p.add_argument("--json", help="write the records here")
    add_filter_args(p)
    p.set_defaults(func=_footholds)

    p = commands.add_parser("map", aliases=["show"], help="draw a scenario's foothold map: a top-view PNG of the height map with accepted/rejected regions")
    p.add_argument("scenario")
    p.add_argument("--png", required=True)
    p.add_argument("--foot-yaw", type=float, default=0.0, help="foot yaw relative to the stance frame (rad)")
    p.add_argument("--stance-height", type=float, help="stance height for C3 (default: terrain under the start)")
    add_filter_args(p)
    p.set_defaults(func=_show)

    p = bench.add_parser("filter", help="vectorised filter throughput vs a per-candidate implementation")
    p.add_argument("--candidates", type=int, default=1_000_000)
    p.add_argument("--baseline-candidates", type=int, default=20_000)
    p.add_argument("--scenario", help="terrain to evaluate on (default: a generated stairs/slope/rough course)")
    p.add_argument("--json")
    p.set_defaults(func=_bench_filter)
