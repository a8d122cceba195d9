"""Table II of the paper: left and right wrist tracking (position MAE, median, P95; orientation MAE).

Each controller pair (lower / upper policy) runs the bundled scenarios with hand targets over a
range of seeds with the runner's reset noise (:mod:`strider_plan.reproduce.evaluate`, the
``bench robustness`` jobs). Every sample whose command carries hand targets counts, until a fall
(nothing is recorded after one); the errors of all samples of all runs are pooled per wrist, as
the paper pools its samples (``n`` is the number of 50 Hz samples a wrist). The figures are
:func:`strider_plan.sim.metrics.wrist_stats` of the pooled errors.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from strider_plan.experts.sweep import SeedJob
from strider_plan.sim.metrics import wrist_stats

from .evaluate import REPO, evaluate, scenario_file

__all__ = ["PAPER_TABLE2", "DEFAULT_PAIRS", "DEFAULT_SCENARIOS", "WristRow", "jobs_for", "wrist_rows", "markdown", "label"]

#: The paper's Table II: (domain, wrist) -> (n, position MAE cm, median cm, P95 cm, orientation MAE deg).
PAPER_TABLE2 = {
    ("simulation", "left"): (22000, 2.67, 1.73, 10.32, 7.92),
    ("simulation", "right"): (22000, 2.46, 1.79, 7.92, 8.60),
    ("real robot", "left"): (10000, 2.07, 2.22, 2.31, 12.70),
    ("real robot", "right"): (10000, 2.23, 2.38, 2.43, 13.90),
}
#: (lower, upper) pairs evaluated by default: the experts, the shipped upper policy on the lower
#: expert (the learned arm with legs that walk), the shipped student with the shipped upper policy.
DEFAULT_PAIRS = (("expert", "expert"), ("expert", "policies/upper_g1"), ("policies/student_g1", "policies/upper_g1"))
#: The bundled scenarios whose commands carry hand targets for the whole run (clips, a box carried).
DEFAULT_SCENARIOS = ("bullet_dodge", "stairs_box")


def label(spec: str) -> str:
    """A policy argument as written in the tables: a folder relative to the repository, else as given."""
    p = Path(spec)
    if p.is_absolute():
        try:
            return str(p.relative_to(REPO))
        except ValueError:
            return str(p)
    return spec


def _policy(spec: str) -> str:
    """A policy argument resolved: a folder of the repository (``policies/...``) from any working directory."""
    p = Path(spec)
    if not p.is_absolute() and not p.exists() and (REPO / p).is_dir():
        return str(REPO / p)
    return spec


@dataclass(frozen=True)
class WristRow:
    lower: str
    upper: str
    scenario: str  #: a scenario name, or "all" (every scenario pooled)
    wrist: str  #: left | right
    runs: int
    falls: int
    failed: int  #: runs that raised (not counted; their reasons are listed under the table)
    n: int
    pos_mae_cm: float | None
    pos_median_cm: float | None
    pos_p95_cm: float | None
    ori_mae_deg: float | None
    fall_s: tuple[float, float] | None = None  #: earliest and latest fall time (s) of the runs that fell


def jobs_for(pairs: list[tuple[str, str]], scenarios: list[str], seeds: list[int], reset_noise: float) -> list[SeedJob]:
    """One job per (pair, scenario, seed)."""
    files = [str(scenario_file(s)) for s in scenarios]
    return [SeedJob(f, k, reset_noise, lower=_policy(lo), upper=_policy(up)) for lo, up in pairs for f in files for k in seeds]


def wrist_rows(records: list[dict], pairs: list[tuple[str, str]], scenarios: list[str]) -> list[WristRow]:
    """Per pair: each scenario and all pooled, each wrist (see the module docstring)."""
    rows = []
    for lo, up in pairs:
        mine = [r for r in records if label(r["lower"]) == label(lo) and label(r["upper"]) == label(up)]
        for scen in [*scenarios, "all"] if len(scenarios) > 1 else scenarios:
            sel = [r for r in mine if scen == "all" or r["scenario"] == Path(scen).stem]
            ok = [r for r in sel if "error" not in r]
            for wrist in ("left", "right"):
                pos = np.concatenate([np.asarray(r["wrist_errors"][wrist]["pos_cm"], float) for r in ok] or [np.zeros(0)])
                ori = np.concatenate([np.asarray(r["wrist_errors"][wrist]["ori_deg"], float) for r in ok] or [np.zeros(0)])
                s = wrist_stats(pos, ori)
                figures = (s["pos_mae_cm"], s["pos_median_cm"], s["pos_p95_cm"], s["ori_mae_deg"])
                t_fall = [float(r["fall_time_s"]) for r in ok if r["fell"] and r.get("fall_time_s") is not None]
                fall_s = (min(t_fall), max(t_fall)) if t_fall else None
                rows.append(WristRow(label(lo), label(up), Path(scen).stem, wrist, len(ok), sum(bool(r["fell"]) for r in ok), len(sel) - len(ok), int(s["n"]), *figures, fall_s))
    return rows


def _f(v: float | None, fmt: str = ".2f") -> str:
    return "–" if v is None else format(v, fmt)


def markdown(rows: list[WristRow]) -> str:
    """This simulation's rows, then the paper's."""
    lines = [
        "| lower / upper | scenario | wrist | runs (falls) | n | Pos. MAE (cm) | Median (cm) | P95 (cm) | Ori. MAE (deg) |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        name = f"{r.lower} / {r.upper}"
        runs = f"{r.runs} ({r.falls})" + (f", {r.failed} failed" if r.failed else "")
        scen = f"**{r.scenario}**" if r.scenario == "all" else r.scenario
        lines.append(f"| {name} | {scen} | {r.wrist} | {runs} | {r.n:,} | {_f(r.pos_mae_cm)} | {_f(r.pos_median_cm)} | {_f(r.pos_p95_cm)} | {_f(r.ori_mae_deg)} |")
    for (domain, wrist), (n, mae, med, p95, ori) in PAPER_TABLE2.items():
        lines.append(f"| paper (TianGong Omni), {domain} | – | {wrist} | – | {n:,} | {mae:.2f} | {med:.2f} | {p95:.2f} | {ori:.2f} |")
    return "\n".join(lines)


def failures(records: list[dict]) -> list[str]:
    return [f"- {r['scenario']} seed {r['seed']}, {label(r['lower'])} / {label(r['upper'])}: {r['error']}" for r in records if "error" in r]


def run_table2(pairs: list[tuple[str, str]], scenarios: list[str], seeds: list[int], reset_noise: float, workers: int, fresh: bool) -> tuple[list[WristRow], list[dict]]:
    """Evaluate (reusing cached runs) and tabulate."""
    records = evaluate(jobs_for(pairs, scenarios, seeds, reset_noise), workers=workers, fresh=fresh)
    return wrist_rows(records, pairs, scenarios), records


def discussion(rows: list[WristRow], seeds: list[int], reset_noise: float) -> str:
    """What the figures say against the paper's, computed from the rows (so a rerun stays true)."""
    out = ["Reading it:", ""]
    sim = {w: PAPER_TABLE2[("simulation", w)] for w in ("left", "right")}
    pooled = "all" if any(r.scenario == "all" for r in rows) else rows[0].scenario
    for r in (r for r in rows if r.scenario == pooled and r.wrist == "left"):
        right = next(x for x in rows if (x.lower, x.upper, x.scenario, x.wrist) == (r.lower, r.upper, pooled, "right"))
        name = f"`{r.lower}` / `{r.upper}`"
        if r.n == 0:
            out.append(f"- {name}: no sample with hand targets was recorded ({r.falls} of {r.runs} runs fell before any).")
            continue
        ratio = [x.pos_mae_cm / sim[x.wrist][1] for x in (r, right) if x.pos_mae_cm is not None]
        verdict = "below" if max(ratio) < 1 else "above" if min(ratio) > 1 else "about"
        when = "" if not r.fall_s else f" at {r.fall_s[0]:.1f} s" if r.fall_s[0] == r.fall_s[1] else f" at {r.fall_s[0]:.1f}–{r.fall_s[1]:.1f} s"
        falls = f"{r.falls} of {r.runs} runs fell{when}" + (" (their samples up to the fall count)" if r.fall_s else "")
        if r.falls == r.runs:
            falls += "; every run fell, so these are the errors of its first seconds only, not of tracking through the tasks"
        out.append(
            f"- {name}: position MAE {r.pos_mae_cm:.2f} / {right.pos_mae_cm:.2f} cm (left / right), {verdict} the paper's simulation "
            f"({sim['left'][1]:.2f} / {sim['right'][1]:.2f} cm); P95 {r.pos_p95_cm:.2f} / {right.pos_p95_cm:.2f} cm against {sim['left'][3]:.2f} / {sim['right'][3]:.2f}; "
            f"orientation {r.ori_mae_deg:.1f} / {right.ori_mae_deg:.1f}° against {sim['left'][4]:.1f} / {sim['right'][4]:.1f}°; {falls}; n {r.n:,} a wrist."
        )
    for r in rows:
        if r.scenario != "all" and r.pos_mae_cm is not None and r.pos_mae_cm > 3 * sim[r.wrist][1]:
            out.append(f"- `{r.lower}` / `{r.upper}` on {r.scenario}, {r.wrist} wrist: MAE {r.pos_mae_cm:.1f} cm, median {r.pos_median_cm:.1f} cm — the hands do not follow these targets.")
    out += [
        "",
        f"Seeds {seeds[0]}–{seeds[-1]}, reset noise ×{reset_noise:g} (the runner's: joints ±0.02 rad, base ±0.02 m, ±0.05 rad yaw); "
        "no samples are recorded after a fall, so a controller that falls early is scored on its first seconds only — read `n` and the falls with the errors. "
        "The paper's rows are the TianGong Omni (its simulation in Isaac Gym on AMASS-retargeted hand targets, its real robot on three trials); "
        "these are the G1 in MuJoCo on the bundled scenarios' procedural clip (bullet_dodge) and a box carried up stairs (stairs_box), "
        "so the comparison is of magnitudes, not of the same motions.",
    ]
    return "\n".join(out)
