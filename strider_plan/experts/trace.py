"""Per-tick trace of the lower expert's internals, for diagnosing a fall.

``strider-plan run SCENARIO --lower expert --upper expert --trace out/trace.json`` records one row
per 50 Hz tick: the command's phases and posture, the sole forces measured in MuJoCo, the feet and
the swing (side, progress, target), the DCM ξ, its reference ξ_ref, the planned ZMP p_ref and the
commanded one p_cmd, the CoM, the QP's normal force per foot, its CoP (from the solved point
forces), its horizontal CoM acceleration against the commanded one, the floating base's q̈ and the
joints at their torque limit. ``strider-plan trace out/trace.json --from 10
--to 11`` prints the rows of a time window.

Each row also holds what the QP plans for its tick against what the tick then does: the CoM
acceleration Σf/m + g and the arm joints' q̈ (the QP's model of the upper policy's arms) next to the
measured CoM and arm velocities. ``--fidelity`` compares them over the trace (:func:`fidelity`):
per channel, the correlation and least-squares gain of the realised mean acceleration over each
tick against the plan.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from strider_plan.robots.config import SIDES

__all__ = ["record", "format_rows", "fidelity", "format_fidelity", "add_arguments", "run_from_args"]


def _r(v, nd: int = 3) -> list[float]:
    return [round(float(x), nd) for x in np.ravel(v)]


def record(expert, t: float, phase: np.ndarray, command: np.ndarray, sole_force: dict[str, float]) -> dict:
    """One tick's row from a :class:`~strider_plan.experts.locomotion.LocomotionExpert` right after
    its ``act_state``."""
    row: dict = {
        "t": round(float(t), 3),
        "phase": _r(phase),
        "h": round(float(command[3]), 3),
        "torso_rpy": _r(command[4:7]),
        "sole_fz": [round(float(sole_force[s]), 1) for s in SIDES],
        "feet": {s: _r([*expert.feet[s].pos, expert.feet[s].yaw]) for s in SIDES} if expert.feet else None,
    }
    sw = expert.swing
    if sw is not None:
        row["swing"] = {"side": sw.plan.side, "s": round(float(sw.progress(t)), 3), "target": _r(sw.plan.target)}
    d = expert.debug
    if d is None:
        return row
    sol = d.solution
    F = np.asarray(sol.forces).reshape(-1, 3)
    pts = expert.qp.support_points_world()
    fz = F[:, 2]
    row.update(
        mode=d.mode,
        xi=_r(d.xi[:2]),
        xi_ref=_r(d.xi_ref[:2]),
        p_ref=_r(d.p_ref[:2]),
        p_cmd=_r(d.p_cmd[:2]),
        com=_r(d.com[:3]),
        a_des=_r(d.a_com_des[:2], 2),
        a_qp=_r(F[:, :2].sum(0) / expert.qp.mass, 2),
        qp_fz=[round(float(x), 1) for x in np.asarray(sol.forces)[:, :, 2].sum(axis=1)],
        qdd_base=_r(sol.qdd[:6], 2),
        comv=_r(d.comv),
        a_plan=_r(F.sum(0) / expert.qp.mass + expert.qp.gravity),
        qd_arms=_r(expert.qp.qd[expert.idx_arms]),
        qdd_arms=_r(sol.qdd[expert.qp.dof[expert.idx_arms]], 2),
        tau_limit=[expert.cfg.joints[k] for k in np.flatnonzero(np.abs(sol.tau) >= 0.98 * expert.qp.tau_max)],
    )
    if fz.sum() > 1.0:
        row["qp_cop"] = _r((pts[:, :2] * fz[:, None]).sum(0) / fz.sum())
    return row


def format_rows(rows: list[dict], t0: float = 0.0, t1: float = float("inf"), every: int = 1) -> str:
    """The rows with t0 ≤ t ≤ t1 (every ``every``-th), one line each: t, phases, sole forces, QP
    normal forces, swing, ξ − ξ_ref, ξ, p_cmd, QP CoP, commanded / QP CoM acceleration."""
    out = []
    sel = [r for r in rows if t0 <= r["t"] <= t1][:: max(1, every)]
    for r in sel:
        dxi = _r(np.subtract(r["xi"], r["xi_ref"])) if "xi" in r else None
        sw = r.get("swing")
        sws = f"{sw['side'][0]} s={sw['s']:.2f}" if sw else "-"
        out.append(
            f"{r['t']:7.2f} ph={r['phase']} fz={r['sole_fz']} qp_fz={r.get('qp_fz')} swing={sws} dxi={dxi} xi={r.get('xi')} "
            f"p_cmd={r.get('p_cmd')} cop={r.get('qp_cop')} a_des={r.get('a_des')} a_qp={r.get('a_qp')}" + (f" tau_limit={r['tau_limit']}" if r.get("tau_limit") else "")
        )
    return "\n".join(out)


def fidelity(rows: list[dict]) -> dict[str, dict[str, float]]:
    """Planned against realised accelerations, per channel: ``com_x/y/z`` (the QP's Σf/m + g) and
    ``arm_k`` (the QP's q̈ of the k-th joint of the robot config's ``groups.arms``). Realised: the
    mean over the tick, (v(t_next) − v(t)) / Δt, for ticks followed by the next one (Δt ≤ 1.5 × the
    median). Returns corr, gain (least squares realised ≈ gain · planned), rms_plan, rms_real, ticks."""
    rows = [r for r in rows if "comv" in r]
    if len(rows) < 3:
        raise ValueError(f"fidelity needs at least 3 traced ticks with QP rows, got {len(rows)}")
    t = np.array([r["t"] for r in rows])
    dt = np.diff(t)
    ok = dt <= 1.5 * np.median(dt)
    out: dict[str, dict[str, float]] = {}
    for key_v, key_a, names in (("comv", "a_plan", ["com_x", "com_y", "com_z"]), ("qd_arms", "qdd_arms", None)):
        v, a = np.array([r[key_v] for r in rows]), np.array([r[key_a] for r in rows])
        real, plan = (np.diff(v, axis=0) / dt[:, None])[ok], a[:-1][ok]
        for k in range(v.shape[1]):
            x, y = plan[:, k], real[:, k]
            sx, sy = float(x.std()), float(y.std())
            out[names[k] if names else f"arm_{k}"] = {
                "corr": float(np.corrcoef(x, y)[0, 1]) if sx > 0.0 and sy > 0.0 else float("nan"),
                "gain": float(x @ y / (x @ x)) if x @ x > 0.0 else float("nan"),
                "rms_plan": sx,
                "rms_real": sy,
                "ticks": int(ok.sum()),
            }
    return out


def format_fidelity(stats: dict[str, dict[str, float]]) -> str:
    lines = [f"{'channel':8s} {'corr':>6s} {'gain':>6s} {'rms_plan':>9s} {'rms_real':>9s}   (m/s², rad/s²; {next(iter(stats.values()))['ticks']} ticks)"]
    for name, s in stats.items():
        lines.append(f"{name:8s} {s['corr']:6.2f} {s['gain']:6.2f} {s['rms_plan']:9.2f} {s['rms_real']:9.2f}")
    return "\n".join(lines)


def add_arguments(ap: argparse.ArgumentParser) -> None:
    ap.add_argument("trace", type=Path, help="trace JSON written by strider-plan run --trace")
    ap.add_argument("--from", dest="t0", type=float, default=0.0, help="first time (s)")
    ap.add_argument("--to", dest="t1", type=float, default=float("inf"), help="last time (s)")
    ap.add_argument("--every", type=int, default=1, help="print every N-th tick")
    ap.add_argument("--fidelity", action="store_true", help="instead: the QP's planned CoM and arm accelerations against the realised ones over the window")


def run_from_args(a: argparse.Namespace) -> int:
    """``strider-plan trace``: print the rows (or the fidelity table) of a trace window."""
    from strider_plan.errors import UserError

    try:
        rows = json.loads(a.trace.read_text())
    except (OSError, json.JSONDecodeError) as e:
        raise UserError(f"{a.trace}: cannot read an expert trace ({e})") from None
    if a.fidelity:
        try:
            print(format_fidelity(fidelity([r for r in rows if a.t0 <= r["t"] <= a.t1])))
        except ValueError as e:
            raise UserError(f"{a.trace}: {e}") from None
        return 0
    print(format_rows(rows, a.t0, a.t1, a.every))
    return 0
