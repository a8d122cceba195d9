"""Per-tick trace of the lower expert's internals, for diagnosing a fall.

``strider-plan run SCENARIO --lower expert --upper expert --trace out/trace.json`` records one row
per 50 Hz tick: the command's phases and posture, the sole forces measured in MuJoCo, the feet and
the swing (side, progress, target), the DCM ξ, its reference ξ_ref, the planned ZMP p_ref and the
commanded one p_cmd, the CoM, the QP's normal force per foot, its CoP (from the solved point
forces), its horizontal CoM acceleration against the commanded one, the floating base's q̈ and the
joints at their torque limit. ``python -m strider_plan.experts.trace out/trace.json --from 10
--to 11`` prints the rows of a time window.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from strider_plan.robots.config import SIDES

__all__ = ["record", "format_rows", "main"]


def _r(v, nd: int = 3) -> list[float]:
    return [round(float(x), nd) for x in np.ravel(v)]


def record(expert, t: float, phase: np.ndarray, command: np.ndarray, sole_force: dict[str, float]) -> dict:
    """One tick's row from a :class:`~strider_plan.experts.locomotion.LocomotionExpert` right after
    its ``act_state``."""
    row: dict = {"t": round(float(t), 3), "phase": _r(phase), "h": round(float(command[3]), 3), "torso_rpy": _r(command[4:7]),
                 "sole_fz": [round(float(sole_force[s]), 1) for s in SIDES],
                 "feet": {s: _r([*expert.feet[s].pos, expert.feet[s].yaw]) for s in SIDES} if expert.feet else None}
    sw = expert.swing
    if sw is not None:
        row["swing"] = {"side": sw.plan.side, "s": round(float(sw.progress(t)), 3), "target": _r(sw.plan.target)}
    d = expert.debug
    if d is None:
        return row
    sol = d.solution
    F = np.asarray(sol.forces).reshape(-1, 3)
    pts = np.vstack([expert.qp.contact_points_world(s) for s in SIDES])
    fz = F[:, 2]
    row.update(mode=d.mode, xi=_r(d.xi[:2]), xi_ref=_r(d.xi_ref[:2]), p_ref=_r(d.p_ref[:2]), p_cmd=_r(d.p_cmd[:2]), com=_r(d.com[:3]),
               a_des=_r(d.a_com_des[:2], 2), a_qp=_r(F[:, :2].sum(0) / expert.qp.mass, 2),
               qp_fz=[round(float(x), 1) for x in np.asarray(sol.forces)[:, :, 2].sum(axis=1)],
               qdd_base=_r(sol.qdd[:6], 2),
               tau_limit=[expert.cfg.joints[k] for k in np.flatnonzero(np.abs(sol.tau) >= 0.98 * expert.qp.tau_max)])
    if fz.sum() > 1.0:
        row["qp_cop"] = _r((pts[:, :2] * fz[:, None]).sum(0) / fz.sum())
    return row


def format_rows(rows: list[dict], t0: float = 0.0, t1: float = float("inf"), every: int = 1) -> str:
    """The rows with t0 ≤ t ≤ t1 (every ``every``-th), one line each: t, phases, sole forces, QP
    normal forces, swing, ξ − ξ_ref, ξ, p_cmd, QP CoP, commanded / QP CoM acceleration."""
    out = []
    sel = [r for r in rows if t0 <= r["t"] <= t1][::max(1, every)]
    for r in sel:
        dxi = _r(np.subtract(r["xi"], r["xi_ref"])) if "xi" in r else None
        sw = r.get("swing")
        sws = f"{sw['side'][0]} s={sw['s']:.2f}" if sw else "-"
        out.append(f"{r['t']:7.2f} ph={r['phase']} fz={r['sole_fz']} qp_fz={r.get('qp_fz')} swing={sws} dxi={dxi} xi={r.get('xi')} "
                   f"p_cmd={r.get('p_cmd')} cop={r.get('qp_cop')} a_des={r.get('a_des')} a_qp={r.get('a_qp')}"
                   + (f" tau_limit={r['tau_limit']}" if r.get("tau_limit") else ""))
    return "\n".join(out)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description="print rows of an expert trace (strider-plan run --trace)")
    ap.add_argument("trace", type=Path)
    ap.add_argument("--from", dest="t0", type=float, default=0.0, help="first time (s)")
    ap.add_argument("--to", dest="t1", type=float, default=float("inf"), help="last time (s)")
    ap.add_argument("--every", type=int, default=1, help="print every N-th tick")
    a = ap.parse_args(argv)
    try:
        rows = json.loads(a.trace.read_text())
    except (OSError, json.JSONDecodeError) as e:
        ap.exit(2, f"{a.trace}: cannot read an expert trace ({e})\n")
    print(format_rows(rows, a.t0, a.t1, a.every))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
