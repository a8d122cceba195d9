"""Table I and Fig. 3 of the paper: the five LD-PPO variants trained alike and evaluated alike.

* **Runs.** One training run per (variant, seed) of one base config with the same budget
  (iterations), curriculum and seeds; only ``variant`` and ``seed`` differ (``configs/train/``,
  :class:`strider_plan.learning.config.TrainConfig`). They live in
  ``runs/reproduce/<config>_<budget>it/<variant>_s<seed>/``; a finished run is reused, a stopped one
  resumed, a missing one trained (:func:`ensure_runs`), each in a fresh process through
  :func:`strider_plan.jobs.run_jobs` (a run that fails is recorded with its reason, the others go
  on). Before anything trains, the time it will take is printed from the samples/s measured in the
  runs' own ``metrics.jsonl`` (or, before any exists, in earlier runs of the same episode budget).
  Each finished run is exported to ``<run>/policy`` (:func:`strider_plan.learning.export.export_run`).
* **Protocol (Table I).** Each run's student (the lower body; the upper expert moves the arms) runs
  ``stepping_stones`` (e_2D, e_3D at first touchdown) and ``bullet_dodge`` (stepping with torso
  leans and arm swings: posture MAE of height, roll, pitch, yaw against the command) over the same
  evaluation seeds with the runner's reset noise (:mod:`strider_plan.reproduce.evaluate`); falls
  count over both. A figure per run is the mean over its evaluation runs; the table gives the mean
  and the spread (± one standard deviation, over training seeds) per variant.
* **Curves (Fig. 3).** Rollout reward per tick and the foothold errors at touchdown (e_2D as in the
  paper's figure, and e_3D) against samples, from each run's ``metrics.jsonl``
  (``rollout/reward_per_tick``, ``rollout/e2d_mm``, ``rollout/e3d_mm``). Runs trained before the
  trainer logged e_2D have no points in its panel.
"""

from __future__ import annotations

import json
import shutil
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from strider_plan.errors import UserError
from strider_plan.experts.sweep import SeedJob
from strider_plan.jobs import PoolConfig, run_jobs
from strider_plan.learning.config import TrainConfig, TrainConfigError, load_train_config
from strider_plan.learning.curves import read_metrics

from .evaluate import REPO, evaluate, scenario_file

__all__ = [
    "VARIANTS",
    "PAPER_TABLE1",
    "AblationPlan",
    "RunState",
    "run_state",
    "plan_runs",
    "measured_rate",
    "estimate_s",
    "ensure_runs",
    "eval_jobs",
    "variant_rows",
    "markdown",
    "plot_fig3",
]

#: The Table I variants (``TrainConfig.variant``), in the paper's order.
VARIANTS = ("ldppo", "no_latent", "no_encdec", "no_dagger", "no_ppo")
#: The paper's Table I (real robot): variant -> (E-D, latent, DAgger, PPO, e_2D mm, e_3D mm, height cm, roll, pitch, yaw deg).
PAPER_TABLE1 = {
    "ldppo": (True, True, True, True, 113.2, 136.6, 3.428, 0.998, 0.964, 4.582),
    "no_latent": (True, False, True, True, 144.1, 169.0, 4.909, 1.980, 1.697, 3.930),
    "no_encdec": (False, False, True, True, 125.8, 150.5, 3.846, 1.454, 2.010, 4.191),
    "no_dagger": (True, True, False, True, 445.9, 467.3, 7.566, 1.437, 2.231, 4.322),
    "no_ppo": (True, True, True, False, 160.3, 160.3, 3.766, 1.302, 1.567, 4.460),
}
#: The scenario each column is measured on: footholds on the stones, posture while stepping with leans.
FOOTHOLD_SCENARIO, POSTURE_SCENARIO = "stepping_stones", "bullet_dodge"
#: Table I's columns: (label, the run summary key it averages, the scenario it is measured on).
COLUMNS = (
    ("e_2D (mm)", "e2d_mm_mean", FOOTHOLD_SCENARIO),
    ("e_3D (mm)", "e3d_mm_mean", FOOTHOLD_SCENARIO),
    ("height (cm)", "height_mae_cm", POSTURE_SCENARIO),
    ("roll (deg)", "roll_mae_deg", POSTURE_SCENARIO),
    ("pitch (deg)", "pitch_mae_deg", POSTURE_SCENARIO),
    ("yaw (deg)", "yaw_mae_deg", POSTURE_SCENARIO),
)


@dataclass(frozen=True)
class AblationPlan:
    """What to train and how to evaluate it."""

    config: Path  #: the base training config (every run takes it with only variant and seed changed)
    budget: int  #: training iterations of every run
    seeds: tuple[int, ...]  #: training seeds (each variant is trained once per seed)
    variants: tuple[str, ...] = VARIANTS  #: the variants to train
    eval_seeds: tuple[int, ...] = (9000, 9001)  #: evaluation seeds of every scenario
    reset_noise: float = 1.0  #: the evaluation runs' reset-noise scale
    root: Path = field(default_factory=lambda: REPO / "runs" / "reproduce")  #: the runs live in root/<config stem>_<budget>it/

    def __post_init__(self) -> None:
        bad = [v for v in self.variants if v not in VARIANTS]
        if bad:
            raise UserError(f"unknown variant(s) {bad}: expected some of {', '.join(VARIANTS)}")
        if self.budget < 1:
            raise UserError(f"--budget must be >= 1 iteration, got {self.budget}")
        if not self.seeds:
            raise UserError("--seeds must be >= 1")

    @property
    def folder(self) -> Path:
        return self.root / f"{Path(self.config).stem}_{self.budget}it"

    def run_dir(self, variant: str, seed: int) -> Path:
        return self.folder / f"{variant}_s{seed}"

    def base(self) -> TrainConfig:
        try:
            return load_train_config(self.config)
        except TrainConfigError as e:
            raise UserError(str(e)) from None

    def run_config(self, variant: str, seed: int) -> TrainConfig:
        """The base config with this variant, seed and the budget (validated again)."""
        d = self.base().model_dump(mode="json")
        d.update(variant=variant, seed=seed, iterations=self.budget)
        return TrainConfig.model_validate(d)


@dataclass(frozen=True)
class RunState:
    variant: str
    seed: int
    path: Path
    status: str  #: done | partial (a checkpoint short of the budget: resumed) | missing
    iterations: int  #: training iterations logged so far
    samples: int
    wall_s: float


def _loop_rows(rows: list[dict]) -> list[dict]:
    """The metrics rows of training iterations (the final fit's row has no ``expert_prob``)."""
    return [r for r in rows if "expert_prob" in r]


def run_state(plan: AblationPlan, variant: str, seed: int) -> RunState:
    path = plan.run_dir(variant, seed)
    if not (path / "checkpoint.pt").is_file():
        return RunState(variant, seed, path, "missing", 0, 0, 0.0)
    rows = read_metrics(path) if (path / "metrics.jsonl").is_file() else []
    loop = _loop_rows(rows)
    its = max((r["iteration"] for r in loop), default=-1) + 1
    final_needed = plan.run_config(variant, seed).ld.final_steps > 0
    final_done = any("expert_prob" not in r and r.get("iteration", -1) >= plan.budget for r in rows)
    done = its >= plan.budget and (final_done or not final_needed)
    last = rows[-1] if rows else {}
    return RunState(variant, seed, path, "done" if done else "partial", its, int(last.get("samples", 0)), float(last.get("wall_s", 0.0)))


def plan_runs(plan: AblationPlan) -> list[RunState]:
    return [run_state(plan, v, s) for v in plan.variants for s in plan.seeds]


def _same_episodes(a: dict, b: TrainConfig) -> bool:
    c = a.get("curriculum", {})
    return (a.get("role"), a.get("workers"), a.get("episodes_per_worker"), c.get("episode_time")) == (b.role, b.workers, b.episodes_per_worker, b.curriculum.episode_time)


def measured_rate(plan: AblationPlan, extra_runs: list[Path] = ()) -> tuple[float, float, str] | None:
    """(samples per iteration, samples per second, where measured) from the plan's own runs, else
    from ``extra_runs`` (folders with config.yaml and metrics.jsonl) of the same episode budget."""
    base = plan.base()
    for source, dirs in (("this reproduction's runs", [s.path for s in plan_runs(plan) if s.iterations]), ("earlier runs", list(extra_runs))):
        its = samples = wall = 0.0
        used = []
        for d in dirs:
            cfg = Path(d) / "config.yaml"
            if not (Path(d) / "metrics.jsonl").is_file() or not cfg.is_file() or not _same_episodes(yaml.safe_load(cfg.read_text()) or {}, base):
                continue
            loop = _loop_rows(read_metrics(d))
            if not loop:
                continue
            its += len(loop)
            samples += loop[-1]["samples"]
            wall += loop[-1]["wall_s"]
            used.append(Path(d).name)
        if its and wall > 0:
            return samples / its, samples / wall, f"{source} ({', '.join(used)})"
    return None


def estimate_s(plan: AblationPlan, states: list[RunState], rate: tuple[float, float, str] | None) -> float | None:
    """Seconds of training the runs short of the budget still need (None: nothing measured yet)."""
    left = sum(plan.budget - s.iterations for s in states if s.status != "done")
    if left == 0:
        return 0.0
    if rate is None:
        return None
    per_it, per_s, _ = rate
    return left * per_it / per_s


@dataclass(frozen=True)
class TrainJob:
    config: str  #: the run's config file (base + variant + seed + budget)
    out: str  #: run folder
    resume: bool
    budget: int


def train_job(job: TrainJob) -> dict:
    """Train (or resume) one run to its budget and export its student (in a fresh process)."""
    from strider_plan.learning.export import export_run
    from strider_plan.learning.trainer import Trainer

    t = Trainer.create(None if job.resume else Path(job.config), Path(job.out), "local", job.resume, job.budget)
    t.train(progress=False)
    export_run(job.out, Path(job.out) / "policy")
    return {"iterations": t.iteration, "samples": t.samples, "wall_s": t.wall}


def _failure_log(plan: AblationPlan) -> dict[str, str]:
    """The last training failure of each run (``<folder>/failures.json``: run name -> reason)."""
    f = plan.folder / "failures.json"
    return json.loads(f.read_text()) if f.is_file() else {}


def _record_failure(plan: AblationPlan, s: RunState, why: str | None) -> None:
    log = _failure_log(plan)
    log.pop(f"{s.variant}_s{s.seed}", None)
    if why:
        log[f"{s.variant}_s{s.seed}"] = why
    plan.folder.mkdir(parents=True, exist_ok=True)
    (plan.folder / "failures.json").write_text(json.dumps(log, indent=1))


def _needs_export(path: Path) -> bool:
    pol = path / "policy" / "policy.yaml"
    return not pol.is_file() or pol.stat().st_mtime < (path / "checkpoint.pt").stat().st_mtime


def ensure_runs(plan: AblationPlan, train: bool = True, rate_from: list[Path] = (), progress=print) -> dict[tuple[str, int], str]:
    """Train what is missing (or stopped short) and export what is not exported; returns the
    failures, (variant, seed) -> reason. Prints the plan and its time estimate first."""
    states = plan_runs(plan)
    todo = [s for s in states if s.status != "done"]
    rate = measured_rate(plan, rate_from)
    est = estimate_s(plan, states, rate)
    progress(f"table1 runs in {plan.folder}: {len(states) - len(todo)} of {len(states)} finished ({plan.budget} iterations each)")
    for s in states:
        progress(f"  {s.variant:<10} seed {s.seed}: {s.status} ({s.iterations}/{plan.budget} iterations, {s.samples} samples, {s.wall_s / 60:.1f} min)")
    failures: dict[tuple[str, int], str] = {}
    if todo:
        if est is None:
            progress(f"to train: {sum(plan.budget - s.iterations for s in todo)} iterations over {len(todo)} run(s); no samples/s measured yet for these episodes — the first run will tell")
        else:
            per_it, per_s, where = rate
            its = sum(plan.budget - s.iterations for s in todo)
            progress(f"to train: {its} iterations over {len(todo)} run(s), about {est / 60:.1f} min ({per_it:.0f} samples an iteration at {per_s:.0f} samples/s, measured in {where})")
        if not train:
            earlier = _failure_log(plan)
            for s in todo:
                why = earlier.get(f"{s.variant}_s{s.seed}")
                failures[(s.variant, s.seed)] = f"not trained ({s.status}, {s.iterations}/{plan.budget} iterations; --no-train)" + (f"; its last training {why}" if why else "")
            todo = []
    jobs = []
    for s in todo:
        if s.status == "missing" and s.path.exists():
            shutil.rmtree(s.path)  # leftovers of a run that stopped before its first checkpoint
        cfg_file = plan.folder / "configs" / f"{s.variant}_s{s.seed}.yaml"
        cfg_file.parent.mkdir(parents=True, exist_ok=True)
        cfg_file.write_text(yaml.safe_dump(plan.run_config(s.variant, s.seed).model_dump(mode="json"), sort_keys=False))
        jobs.append((s, TrainJob(str(cfg_file), str(s.path), s.status == "partial", plan.budget)))
    for s, job in jobs:  # one at a time: the trainer's own rollout workers use the cores
        r = run_jobs(train_job, [job], PoolConfig(workers=1))[0]
        if r.ok:
            pending = [x for x in plan_runs(plan) if (x.variant, x.seed) not in failures]  # a failed run is not tried again in this invocation
            left = estimate_s(plan, pending, measured_rate(plan, rate_from))
            more = f"; the rest about {left / 60:.1f} min at the rate measured so far" if left else ""
            progress(f"  trained {s.variant} seed {s.seed}: {r.value['iterations']} iterations, {r.value['samples']} samples, {r.wall_s / 60:.1f} min{more}")
        else:
            failures[(s.variant, s.seed)] = f"training failed: {r.error}"
            progress(f"  {s.variant} seed {s.seed}: training failed: {r.error}")
        _record_failure(plan, s, None if r.ok else f"failed: {r.error}")
    for s in plan_runs(plan):
        if s.status == "done" and (s.variant, s.seed) not in failures and _needs_export(s.path):
            from strider_plan.learning.export import export_run

            try:
                export_run(s.path, s.path / "policy")
            except Exception as e:  # recorded, the other runs go on
                failures[(s.variant, s.seed)] = f"export failed: {type(e).__name__}: {e}"
    return failures


def eval_jobs(plan: AblationPlan, runs: list[tuple[str, int]]) -> list[SeedJob]:
    """The protocol's runs of each trained student: both scenarios, every evaluation seed, the upper expert."""
    files = [str(scenario_file(s)) for s in (FOOTHOLD_SCENARIO, POSTURE_SCENARIO)]
    return [SeedJob(f, k, plan.reset_noise, lower=str(plan.run_dir(v, s) / "policy"), upper="expert") for v, s in runs for f in files for k in plan.eval_seeds]


@dataclass(frozen=True)
class VariantRow:
    variant: str
    seeds: tuple[int, ...]  #: training seeds evaluated
    runs: int  #: evaluation runs counted
    falls: int
    mean: dict[str, float | None]  #: column key -> mean over training seeds
    spread: dict[str, float | None]  #: column key -> standard deviation over training seeds (None with one seed)
    failed: tuple[str, ...] = ()  #: why a seed or an evaluation run is missing


def variant_rows(plan: AblationPlan, records: list[dict], failures: dict[tuple[str, int], str]) -> list[VariantRow]:
    """Per variant: each training seed's mean over its evaluation runs, then mean and spread over seeds."""
    rows = []
    for v in plan.variants:
        per_seed: dict[str, list[float]] = {k: [] for _, k, _ in COLUMNS}
        seeds, runs, falls, failed = [], 0, 0, [f"seed {s}: {failures[(v, s)]}" for s in plan.seeds if (v, s) in failures]
        for s in plan.seeds:
            if (v, s) in failures:
                continue
            pol = str(plan.run_dir(v, s) / "policy")
            mine = [r for r in records if r["lower"] == pol]
            failed += [f"seed {s}: evaluation {r['scenario']} seed {r['seed']} failed: {r['error']}" for r in mine if "error" in r]
            ok = [r for r in mine if "error" not in r]
            if not ok:
                continue
            seeds.append(s)
            runs += len(ok)
            falls += sum(bool(r["fell"]) for r in ok)
            for _, key, scen in COLUMNS:
                vals = [r["summary"][key] for r in ok if r["scenario"] == scen and r["summary"].get(key) is not None]
                if vals:
                    per_seed[key].append(float(np.mean(vals)))
        mean = {k: (float(np.mean(x)) if x else None) for k, x in per_seed.items()}
        spread = {k: (float(np.std(x, ddof=1)) if len(x) > 1 else None) for k, x in per_seed.items()}
        rows.append(VariantRow(v, tuple(seeds), runs, falls, mean, spread, tuple(failed)))
    return rows


def _cell(m: float | None, s: float | None, fmt: str) -> str:
    if m is None:
        return "–"
    return f"{m:{fmt}} ± {s:{fmt}}" if s is not None else f"{m:{fmt}}"


def markdown(rows: list[VariantRow]) -> str:
    """This simulation's row and the paper's real-robot row for each variant."""
    fmts = {"e2d_mm_mean": ".1f", "e3d_mm_mean": ".1f", "height_mae_cm": ".2f"}
    head = "| variant | E–D | Lat. | DAg. | PPO | source | seeds | falls / runs | " + " | ".join(c for c, _, _ in COLUMNS) + " |"
    lines = [head, "|" + "---|" * (8 + len(COLUMNS))]
    for r in rows:
        p = PAPER_TABLE1[r.variant]
        marks = " | ".join("✓" if x else "✗" for x in p[:4])
        cells = " | ".join(_cell(r.mean[k], r.spread[k], fmts.get(k, ".2f")) for _, k, _ in COLUMNS)
        lines.append(f"| {r.variant} | {marks} | this simulation (G1, MuJoCo) | {', '.join(map(str, r.seeds)) or '–'} | {r.falls} / {r.runs} | {cells} |")
        lines.append("| | | | | | paper, real robot | – | – | " + " | ".join(f"{x:.1f}" if i < 2 else f"{x:.3f}" for i, x in enumerate(p[4:])) + " |")
    return "\n".join(lines)


#: Line styles of Fig. 3: the paper dashes the variants without DAgger or PPO.
_STYLE = {"ldppo": ("tab:red", "-"), "no_latent": ("tab:blue", "-"), "no_encdec": ("tab:green", "-"), "no_dagger": ("tab:purple", "--"), "no_ppo": ("tab:orange", "--")}


#: The metrics Fig. 3 plots against samples, a panel each.
_FIG3_KEYS = ("rollout/reward_per_tick", "rollout/e2d_mm", "rollout/e3d_mm")


def plot_fig3(plan: AblationPlan, png: Path) -> tuple[Path, list[str]]:
    """Reward per tick, e_2D and e_3D at touchdown against samples, a line per run (colour per
    variant); the runs it found no metrics for are returned."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(14, 3.6))
    missing = []
    for s in plan_runs(plan):
        if not (s.path / "metrics.jsonl").is_file():
            missing.append(f"{s.variant} seed {s.seed}")
            continue
        loop = _loop_rows(read_metrics(s.path))
        color, ls = _STYLE[s.variant]
        for ax, key in zip(axes, _FIG3_KEYS, strict=True):
            pts = [(r["samples"], r[key]) for r in loop if r.get(key) is not None]
            if pts:
                ax.plot(*zip(*pts, strict=True), ls, color=color, lw=1.2, marker="." if len(pts) < 10 else None, label=f"{s.variant} s{s.seed}")
    for ax, title in zip(axes, ("reward per tick (rollouts)", "foothold e_2D at touchdown (mm, rollouts)", "foothold e_3D at touchdown (mm, rollouts)"), strict=True):
        if not ax.lines:
            ax.text(0.5, 0.5, "no data in these runs' metrics\n(no commanded step touched down)", ha="center", va="center", transform=ax.transAxes, fontsize=9, color="0.4")
        ax.set_title(title, fontsize=9)
        ax.set_xlabel("samples")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.suptitle(f"{Path(plan.config).name}, {plan.budget} iterations a run", fontsize=10)
    fig.tight_layout()
    png.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(png, dpi=100)
    plt.close(fig)
    return png, missing


def run_table1(plan: AblationPlan, train: bool, workers: int, rate_from: list[Path], fresh: bool = False) -> tuple[list[VariantRow], list[dict]]:
    """Ensure the runs, evaluate the finished ones (reusing cached evaluations), tabulate."""
    failures = ensure_runs(plan, train, rate_from)
    runs = [(v, s) for v in plan.variants for s in plan.seeds if (v, s) not in failures and (plan.run_dir(v, s) / "policy" / "policy.yaml").is_file()]
    for v in plan.variants:
        for s in plan.seeds:
            if (v, s) not in failures and (v, s) not in runs:
                failures[(v, s)] = "no exported policy"
    records = evaluate(eval_jobs(plan, runs), workers=workers, fresh=fresh)
    return variant_rows(plan, records, failures), records


def earlier_runs() -> list[Path]:
    """Training runs of the repository outside the reproduction (runs/*/), for a first estimate."""
    d = REPO / "runs"
    return sorted(p for p in d.iterdir() if p.is_dir() and (p / "metrics.jsonl").is_file()) if d.is_dir() else []
