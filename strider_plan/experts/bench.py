"""Closed-loop benchmark of the experts (bare 50 Hz MuJoCo loop, G1, PD at the robot config's gains).

``python -m strider_plan.experts.bench`` (or ``strider-plan bench experts``) prints one line per case:
standing pushes (100 N × 0.1 s on the pelvis every 45°: peak CoM excursion), posture commands while
standing (height −8 cm, torso pitch ±0.3 rad, torso yaw ±0.5 rad: MAE) and while stepping (the same
commands over 8 flat steps: MAE, printed beside the paper's Table I), discrete flat steps
(touch-down e_2D), a step up and a step down (e_3D), walking (velocity tracking), pushes while
walking (60 N × 0.1 s), and the per-tick cost of the expert (wall and CPU time) with the real-time
factor of sim + expert. Timings are printed, never asserted.
"""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import asdict
from pathlib import Path

import numpy as np

from strider_plan.robots import load_robot_config
from strider_plan.robots.config import RobotConfig

from .bench_runner import PAPER_TABLE1_POSTURE, STAIRS_FEATURES, STAIRS_STEPS, BenchRunner, CaseResult
from .config import ExpertParams
from .rollout import build_world

__all__ = ["CaseResult", "run_bench", "compare_qp_solvers", "run_stairs", "STAIRS_FEATURES", "STAIRS_STEPS", "PAPER_TABLE1_POSTURE", "main"]


def run_stairs(
    cfg: RobotConfig, params: ExpertParams = ExpertParams(), step_time: float = 1.4, timestep: float = 0.005, payload: float = 0.0, payload_known: bool = True
) -> tuple[BenchRunner, list[float]]:
    """Climb the stairs case (step-to, ``step_time`` s per step, from x = −0.30); returns the runner and
    the touch-down errors (m) against the planned world footholds (the commands are relative to the
    measured stance foot, so their own errors do not add up in ``Rollout.touchdowns``). ``payload``:
    a weight (kg) at both hands (``Rollout.hand_load``), modelled in the expert's QP when
    ``payload_known`` (``LocomotionExpert.payload_mass``)."""
    from strider_plan.frames import rot_z, wrap_angle
    from strider_plan.scenario import parse_scenario
    from strider_plan.terrain.terrain import Terrain

    scen = parse_scenario({"name": "stairs", "terrain": {"resolution": 0.02, "size": [4.0, 2.0], "origin": [-1.0, -1.0], "features": STAIRS_FEATURES}})
    b = BenchRunner(cfg, build_world(cfg, Terrain.from_scenario(scen), timestep=timestep), params, pose=(-0.30, 0.0, 0.0), hand_load=payload)
    if payload > 0.0:
        b.r.expert.holding = ("left", "right")
        b.r.expert.payload_mass = payload if payload_known else None
    b.stand(10)
    world_err: list[float] = []
    for side, x, y, z in STAIRS_STEPS:
        # the command: the planned world foothold in the measured stance-foot frame (as the generator does)
        st = b.r.expert.feet["right" if side == "left" else "left"] if b.r.expert.feet else None
        p0, yaw0 = (st.pos, st.yaw) if st is not None else (np.array([-0.30, -0.12 if side == "left" else 0.12, 0.0]), 0.0)
        d = rot_z(-yaw0) @ (np.array([x, y, z]) - p0)
        b.steps([(side, float(d[0]), float(d[1]), float(d[2]), float(wrap_angle(-yaw0)))], T=step_time)
        target = np.array([x, y, z])
        if b.r.fallen:
            break
        if b.r.touchdowns and b.r.touchdowns[-1].side == side:
            world_err.append(float(np.linalg.norm(b.r.touchdowns[-1].measured[:3] - target)))
    b.stand(50)
    return b, world_err


def run_bench(cfg: RobotConfig | None = None, params: ExpertParams = ExpertParams(), timestep: float = 0.005, quick: bool = False) -> list[CaseResult]:
    """All cases; ``quick`` shortens the walks (for a smoke run)."""
    from strider_plan.scenario import parse_scenario
    from strider_plan.terrain.terrain import Terrain

    cfg = cfg or load_robot_config("g1")
    flat = build_world(cfg, timestep=timestep)
    out: list[CaseResult] = []

    # standing, pushes from 8 directions
    b = BenchRunner(cfg, flat, params)
    b.stand(50)
    com0 = b.r.data.subtree_com[1][:2].copy()
    peaks = {}
    for deg in range(0, 360, 45):  # any horizontal direction, every 45°
        name = f"{deg}deg"
        f = 100.0 * np.array([np.cos(np.radians(deg)), np.sin(np.radians(deg)), 0.0])
        b.r.push(f, 0.1)
        peak = 0.0
        for _ in range(100):
            b.stand(1)
            peak = max(peak, float(np.linalg.norm(b.r.data.subtree_com[1][:2] - com0)))
        peaks[f"peak_mm_{name}"] = 1e3 * peak
    b.stand(100)
    out.append(b.result("stand_push_100N", peaks))

    # posture commands while standing (ramped over 1 s, errors over the following 1.5 s)
    for name, (dh, pitch, yaw) in (("posture_h-0.08", (-0.08, 0.0, 0.0)), ("posture_pitch+-0.3", (0.0, 0.3, 0.0)), ("posture_yaw+-0.5", (0.0, 0.0, 0.5))):
        errs = []
        for sign in (1.0, -1.0) if dh == 0.0 else (1.0,):
            b = BenchRunner(cfg, flat, params)
            target = np.array([dh, 0.0, sign * pitch, sign * yaw])
            for k in range(125):
                b.posture = min(1.0, k / 50) * target
                b.track_posture = k >= 50
                b.stand(1)
            errs += b.posture_errs
        b.posture_errs = errs
        mae = b.posture_mae()
        out.append(b.result(name, {key: mae[key] for key in ("h_mae_cm", "pitch_mae_deg", "yaw_mae_deg")}))

    # posture commands while stepping: h −8 cm, torso pitch ±0.3 rad, torso yaw ±0.5 rad (ramped in
    # over 1 s of standing), 8 flat steps of 0.25 m each way; errors over the steps of both runs
    errs, e2d, fell = [], [], False
    for sign in (1.0, -1.0):
        b = BenchRunner(cfg, flat, params)
        b.stand(10)
        b.ramp_posture([-0.08, 0.0, sign * 0.3, sign * 0.5])
        b.track_posture = True
        b.steps([(("left", "right")[k % 2], 0.25, 0.22 if k % 2 == 0 else -0.22, 0.0, 0.0) for k in range(8)])
        b.track_posture = False
        b.stand(25)
        errs += b.posture_errs
        e2d += [td.e2d * 1e3 for td in b.r.touchdowns]
        fell |= b.r.fallen
    b.posture_errs = errs
    res = b.result("posture_stepping", {"touched": len(e2d), "e2d_mm_mean": float(np.mean(e2d)) if e2d else float("nan"), **b.posture_mae()})
    res.fell = fell
    out.append(res)

    # discrete flat steps: 10 × 0.30 m at 1.0 s
    b = BenchRunner(cfg, flat, params)
    b.stand(10)
    b.steps([(("left", "right")[k % 2], 0.30, 0.22 if k % 2 == 0 else -0.22, 0.0, 0.0) for k in range(10)])
    b.stand(25)
    e = [td.e2d * 1e3 for td in b.r.touchdowns]
    out.append(b.result("flat_steps_10x0.30", {"touched": len(e), "e2d_mm_mean": float(np.mean(e)), "e2d_mm_max": float(np.max(e))}))

    def terrain(features):
        scen = parse_scenario({"name": "bench", "terrain": {"resolution": 0.02, "size": [4.0, 2.0], "origin": [-1.0, -1.0], "features": features}})
        return Terrain.from_scenario(scen)

    for name, feats, seq, z0 in (
        ("step_up_0.10", [{"type": "box", "center": [0.75, 0.0], "size": [0.9, 1.2], "height": 0.10}], [("left", 0.35, 0.24, 0.10, 0.0), ("right", 0.0, -0.24, 0.0, 0.0)], 0.0),
        ("step_up_0.12", [{"type": "box", "center": [0.75, 0.0], "size": [0.9, 1.2], "height": 0.12}], [("left", 0.35, 0.24, 0.12, 0.0), ("right", 0.0, -0.24, 0.0, 0.0)], 0.0),
        ("step_down_0.10", [{"type": "box", "center": [-0.2, 0.0], "size": [0.8, 1.2], "height": 0.10}], [("left", 0.30, 0.24, -0.10, 0.0), ("right", 0.10, -0.24, 0.0, 0.0)], 0.10),
        ("step_down_0.12", [{"type": "box", "center": [-0.2, 0.0], "size": [0.8, 1.2], "height": 0.12}], [("left", 0.30, 0.24, -0.12, 0.0), ("right", 0.10, -0.24, 0.0, 0.0)], 0.12),
    ):
        b = BenchRunner(cfg, build_world(cfg, terrain(feats), timestep=timestep), params, ground_z=z0)
        b.stand(10)
        b.steps(seq)
        b.stand(50)
        e3 = [td.e3d * 1e3 for td in b.r.touchdowns]
        b.stand(50)  # 2 s of standing after the steps in all
        zf = min(b.r.expert.feet[s].pos[2] for s in ("left", "right"))
        out.append(b.result(name, {"touched": len(e3), "e3d_mm_max": float(np.max(e3)) if e3 else float("nan"), "pelvis_above_feet_end": float(b.r.pelvis[2] - zf)}))

    b, werr = run_stairs(cfg, params, timestep=timestep)
    e3 = [td.e3d * 1e3 for td in b.r.touchdowns]
    out.append(
        b.result("stairs_up_3x0.12_T1.4", {"touched": len(e3), "e3d_mm_max": float(np.max(e3)) if e3 else float("nan"), "tread_err_mm_max": 1e3 * float(np.max(werr)) if werr else float("nan")})
    )

    secs = 4.0 if quick else 8.0
    for name, v in (("walk_0.4", (0.4, 0.0, 0.0)), ("walk_0.2_lat0.1", (0.2, 0.1, 0.0)), ("turn_0.5", (0.0, 0.0, 0.5)), ("walk_0.4_turn0.2", (0.4, 0.0, 0.2))):
        b = BenchRunner(cfg, flat, params)
        b.stand(10)
        vel = b.walk(np.array(v, float), secs)
        b.stand(50)
        figs = {"mean_vx": float(vel[:, 0].mean()), "mean_vy": float(vel[:, 1].mean()), "mean_vyaw": float(vel[:, 2].mean())} if len(vel) else {}
        if len(vel):
            figs["vel_err"] = float(np.linalg.norm(vel.mean(0)[:2] - np.array(v[:2])))
        out.append(b.result(name, figs))

    for name, f in (("walk_push_60N_front", (-60, 0, 0)), ("walk_push_60N_back", (60, 0, 0)), ("walk_push_60N_left", (0, -60, 0)), ("walk_push_60N_right", (0, 60, 0))):
        b = BenchRunner(cfg, flat, params)
        b.stand(10)
        b.walk(np.array([0.3, 0.0, 0.0]), 5.0, push=(2.0, np.array(f, float)))
        b.stand(50)
        out.append(b.result(name, {}))
    return out


def compare_qp_solvers(cfg: RobotConfig | None = None, timestep: float = 0.005) -> list[dict[str, float | str]]:
    """The QPs of one closed-loop run (standing, 4 flat steps of 0.25 m, 2 s of walking at 0.3 m/s,
    solved by the default solver), each solved again by every :data:`~.wbc.QP_SOLVERS` backend:
    per-solve time and the solution's difference from DAQP's (q̈ and contact forces)."""
    import warnings

    from .wbc import QP_SOLVERS, solve_problem

    warnings.filterwarnings("ignore", module="qpsolvers")  # OSQP's sparse-conversion notices

    cfg = cfg or load_robot_config("g1")
    b = BenchRunner(cfg, build_world(cfg, timestep=timestep), ExpertParams())
    qp = b.r.expert.qp
    qp.recorded = []
    b.stand(10)
    b.steps([(("left", "right")[k % 2], 0.25, 0.22 if k % 2 == 0 else -0.22, 0.0, 0.0) for k in range(4)])
    b.walk(np.array([0.3, 0.0, 0.0]), 2.0)
    problems, qp.recorded = qp.recorded, None
    ref: list[np.ndarray | None] = []
    out = []
    for solver in QP_SOLVERS:
        times, dq, df, failed = [], [], [], 0
        for k, prob in enumerate(problems):
            t0 = time.perf_counter()
            x = solve_problem(prob, solver)
            times.append(time.perf_counter() - t0)
            if solver == "daqp":
                ref.append(x)
            if x is None:
                failed += 1
            elif ref[k] is not None:
                dq.append(float(np.max(np.abs(x[: qp.nv] - ref[k][: qp.nv]))))
                df.append(float(np.max(np.abs(x[qp.nv :] - ref[k][qp.nv :]))))
        out.append(
            {
                "solver": solver,
                "problems": len(problems),
                "failed": failed,
                "solve_ms_median": 1e3 * float(np.median(times)),
                "solve_ms_mean": 1e3 * float(np.mean(times)),
                "max_dqdd": max(dq, default=float("nan")),
                "median_dqdd": float(np.median(dq)) if dq else float("nan"),
                "max_dforce_N": max(df, default=float("nan")),
            }
        )
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_arguments(ap)
    return run_from_args(ap.parse_args(argv))


def add_arguments(ap: argparse.ArgumentParser) -> None:
    ap.add_argument("--timestep", type=float, default=0.005, help="simulator step (s); the sim layer's default is 0.005")
    ap.add_argument("--quick", action="store_true", help="shorter walks")
    ap.add_argument("--json", type=Path, help="also write the results here")
    ap.add_argument("--solver", default="daqp", help="QP backend of the expert: daqp | osqp | proxqp (qpsolvers)")
    ap.add_argument("--qp-compare", action="store_true", help="only compare the QP backends on the QPs of one run: per-solve time, difference from DAQP")
    ap.add_argument(
        "--target-noise", metavar="SIGMAS", help="only run the target-noise cases: comma-separated σ (rad) of Gaussian noise on every lower joint target each tick (walking 8 s, 10 flat steps)"
    )
    ap.add_argument("--recovery", metavar="SIGMAS", help="only run the recovery cases: 0.3 s of target noise of each σ (rad) from mid-gait, then the expert alone")
    ap.add_argument("--stairs-down", action="store_true", help="only descend the stairs case step-to (3 × 0.12 m)")
    ap.add_argument("--pushes", action="store_true", help="only the push cases: 80 N × 0.1 s from 8 directions walking at 0.4 m/s (two push times), 120 N × 0.1 s from 8 standing")
    ap.add_argument("--runs", type=int, default=5, help="runs per target-noise or recovery case")
    ap.add_argument("--seed0", type=int, default=0, help="first noise seed of the target-noise and recovery runs")


def run_from_args(args: argparse.Namespace) -> int:
    from dataclasses import replace

    if args.qp_compare:
        for row in compare_qp_solvers(timestep=args.timestep):
            print(
                f"{row['solver']:<7} {row['problems']} QPs, failed {row['failed']}: solve {row['solve_ms_median']:.3f} ms median ({row['solve_ms_mean']:.3f} mean);"
                f" vs daqp max |Δq̈| {row['max_dqdd']:.2e} (median {row['median_dqdd']:.2e}), max |Δf| {row['max_dforce_N']:.2e} N",
                flush=True,
            )
        return 0
    params = ExpertParams()
    params = replace(params, wbc=replace(params.wbc, solver=args.solver))
    if args.target_noise or args.recovery or args.stairs_down or args.pushes:
        from .robustness import push_runs, recovery_runs, run_stairs_down, target_noise_runs

        for sigma in [float(x) for x in args.target_noise.split(",")] if args.target_noise else []:
            for case, t_fall in target_noise_runs(sigma, args.runs, params=params, timestep=args.timestep, seed0=args.seed0).items():
                falls = {args.seed0 + k: round(t, 2) for k, t in enumerate(t_fall) if t is not None}
                print(f"target noise σ {sigma:g} rad, {case:<5}: falls {len(falls)}/{len(t_fall)} (seed: s into the gait {falls})", flush=True)
        for sigma in [float(x) for x in args.recovery.split(",")] if args.recovery else []:
            for case, ok in recovery_runs(sigma, args.runs, params=params, timestep=args.timestep, seed0=args.seed0).items():
                print(f"recovery after 0.3 s of σ {sigma:g} rad, {case:<5}: {sum(ok)}/{len(ok)} recovered ({100.0 * sum(ok) / len(ok):.0f} %)", flush=True)
        if args.stairs_down:
            b = run_stairs_down(params=params, timestep=args.timestep)
            e3 = [1e3 * td.e3d for td in b.r.touchdowns]
            print(f"stairs down 3 × 0.12 m step-to: fell {b.r.fallen}, touched {len(e3)}/10, e_3D max {max(e3, default=float('nan')):.1f} mm", flush=True)
        if args.pushes:
            for case, ok in push_runs(params=params, timestep=args.timestep).items():
                force = "120 N" if case == "stand" else "80 N"
                fell = [deg for deg, survived in ok.items() if not survived]
                print(f"push {force} × 0.1 s, {case:<9}: survived {len(ok) - len(fell)}/{len(ok)} (fell from {fell} deg)", flush=True)
        return 0
    res = run_bench(params=params, timestep=args.timestep, quick=args.quick)
    for r in res:
        print(r.line(), flush=True)
    p = PAPER_TABLE1_POSTURE
    print(f"paper Table I (real robot, LD-PPO) posture MAE: h {p['h_cm']} cm, roll {p['roll_deg']} deg, pitch {p['pitch_deg']} deg, yaw {p['yaw_deg']} deg", flush=True)
    if args.json:
        args.json.write_text(json.dumps([asdict(r) for r in res], indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
