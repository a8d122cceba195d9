"""Command: `playback` (kinematic playback of a scenario's command stream through the whole-body IK:
posture, hand targets, residuals, reach-aware stances)."""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from ..scenario import load_scenario


def _fmt_pose(T: np.ndarray) -> str:
    from ..frames import rpy_from_mat

    r = np.rad2deg(rpy_from_mat(T[:3, :3]))
    return f"({T[0, 3]:+.3f}, {T[1, 3]:+.3f}, {T[2, 3]:+.3f}) rpy ({r[0]:+.0f}, {r[1]:+.0f}, {r[2]:+.0f}) deg"


def _ik(args: argparse.Namespace) -> int:
    from ..errors import UserError
    from .params import GeneratorError
    from .playback import KinematicPlayback, PlaybackParams

    scen = load_scenario(args.scenario)
    pb = KinematicPlayback(scen, params=PlaybackParams(iterations=args.iterations))
    t0 = time.perf_counter()
    try:
        res = pb.run()
    except GeneratorError as e:
        raise UserError(str(e)) from None
    wall = time.perf_counter() - t0
    st = res.solve_times * 1e3
    td = res.touchdown_residuals()
    print(f"{scen.name}: {len(res.ticks)} ticks ({len(res.ticks) / pb.gen.p.rate:.1f} s) in {wall:.1f} s, done={res.done}")
    for f in res.tasks:
        rep = f.report
        verdict = "ok" if f.ok else "FAILED"
        print(f"  [{f.index}] {f.type:9s} {verdict:6s} residual {f.max_position_residual_m * 100:.2f} cm / {f.max_orientation_residual_deg:.2f} deg ({f.evaluated_ticks} evaluated ticks)")
        if f.grasp_residual_m is not None:
            print(f"        hands at the end of the reach vs the grasp frames: {f.grasp_residual_m * 100:.2f} cm / {f.grasp_residual_deg:.2f} deg")
        if f.place_error_m is not None:
            print(f"        released object vs 'at': {f.place_error_m * 100:.2f} cm")
        if rep is not None and rep.ik is not None:
            ik = rep.ik
            h, r, p, y = ik.posture.as_array()
            print(
                f"        posture h={h:.3f} m roll={np.rad2deg(r):+.1f} pitch={np.rad2deg(p):+.1f} yaw={np.rad2deg(y):+.1f} deg; IK "
                + ", ".join(f"{k} {v.position * 100:.2f} cm/{np.rad2deg(v.orientation):.1f} deg" for k, v in ik.residuals.items())
            )
        if rep is not None and rep.reach is not None and rep.reach.grasp is not None:
            for s, T in rep.reach.grasp.hands.items():
                print(f"        {s} hand grasp {_fmt_pose(T)}")
        if rep is not None and rep.stance is not None:
            st_ = rep.stance
            print(
                f"        stance left ({st_.left.x:.3f}, {st_.left.y:.3f}, {st_.left.z:.3f}, {st_.left.yaw:+.2f}) right ({st_.right.x:.3f}, {st_.right.y:.3f}, {st_.right.z:.3f}, {st_.right.yaw:+.2f})"
            )
        if f.message:
            print(f"        {f.message}")
    if len(td):
        print(f"  touchdown foot residual: max {td.max() * 1000:.2f} mm over {len(td)} steps")
    h = np.array([r.command[3] for r in res.ticks])
    k = int(np.argmin(h))
    lo = pb.ik.params.posture_limits.height[0]
    print(
        f"  commanded pelvis height h: min {h[k]:.3f} m (task {res.ticks[k].task_index}, t = {res.ticks[k].t:.2f} s), max {h.max():.3f} m;"
        f" command range from {lo:.2f} m: {'ok' if h[k] >= lo - pb.ik.params.posture_limits.tol else 'BELOW'}"
    )
    print(f"  IK per tick ({args.iterations} iterations max, warm start): mean {st.mean():.3f} ms, median {np.median(st):.3f} ms, p95 {np.percentile(st, 95):.3f} ms")
    if args.json:
        doc = {
            "scenario": scen.name,
            "done": res.done,
            "ticks": len(res.ticks),
            "tasks": [f.to_json() for f in res.tasks],
            "touchdown_foot_residual_max_m": float(td.max()) if len(td) else None,
            "commanded_height_m": {"min": float(h[k]), "min_task": res.ticks[k].task_index, "max": float(h.max())},
            "ik_tick_ms": {"mean": float(st.mean()), "median": float(np.median(st)), "p95": float(np.percentile(st, 95)), "max": float(st.max())},
        }
        Path(args.json).write_text(json.dumps(doc, indent=1, default=float))
        print(f"  wrote {args.json}")
    if args.html:
        from ..wbik.recording import write_recording

        out = write_recording(pb, res, Path(args.html), stride=args.stride)
        print(f"  wrote {out}")
    return 0 if all(f.ok for f in res.tasks) else 1


def register(commands: argparse._SubParsersAction, bench: argparse._SubParsersAction) -> None:
    p = commands.add_parser("playback", aliases=["ik"], help="play a scenario's command stream back kinematically through the IK: posture, hand targets, residuals, reach-aware stances")
    p.add_argument("scenario", help="scenario YAML")
    p.add_argument("--json", help="write the per-task figures as JSON here")
    p.add_argument("--html", help="write a self-contained meshcat recording (.html) or a PNG strip (.png)")
    p.add_argument("--iterations", type=int, default=5, help="IK iterations per 50 Hz tick (default 5)")
    p.add_argument("--stride", type=int, default=5, help="ticks per recorded frame of --html (default 5)")
    p.set_defaults(func=_ik)
