"""``strider-plan reproduce table1|fig3|table2|table3|fig5``: the paper's tables and figures, under docs/reproduction/."""

from __future__ import annotations

import argparse
import shlex
import sys
import time
from pathlib import Path

from strider_plan.errors import UserError

#: Where the regenerated tables are written (the repository's docs/reproduction/).
OUT_DIR = Path(__file__).resolve().parents[2] / "docs" / "reproduction"


def _command() -> str:
    """The command line as typed (``strider-plan reproduce …``), for the page's provenance."""
    argv = ["…" if k > 0 and sys.argv[k] == "--note" else a for k, a in enumerate(sys.argv[1:])]  # the note is on the page itself
    return "strider-plan " + " ".join(shlex.quote(a) for a in argv) if argv[:1] == ["reproduce"] else "strider-plan reproduce …"


def _seeds(args: argparse.Namespace) -> list[int]:
    if args.seeds < 1:
        raise UserError(f"--seeds must be >= 1, got {args.seeds}")
    return list(range(args.seed0, args.seed0 + args.seeds))


def _names(text: str, what: str) -> list[str]:
    names = [s.strip() for s in text.split(",") if s.strip()]
    if not names:
        raise UserError(f"{what} is empty")
    return names


def _write_page(text: str, out: Path, table: str, fails: list[str]) -> int:
    """Write a table's page to ``out``, print the table and what failed; the command's exit code."""
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(text)
    print(table)
    print("\n".join(fails))
    print(f"written: {out}")
    return 0


def _table3(args: argparse.Namespace) -> int:
    from .table3 import write

    out = write(Path(args.out) if args.out else OUT_DIR / "table3.md", args.candidates, args.seed, _command())
    print(out.read_text())
    print(f"written: {out}")
    return 0


def _table2(args: argparse.Namespace) -> int:
    from .evaluate import provenance
    from .machine import revision, stamp
    from .table2 import DEFAULT_PAIRS, discussion, failures, markdown, run_table2

    pairs = [tuple(p) for p in args.pair] if args.pair else list(DEFAULT_PAIRS)
    scenarios = _names(args.scenarios, "--scenarios")
    seeds = _seeds(args)
    if args.workers < 1:
        raise UserError(f"--workers must be >= 1, got {args.workers}")
    t0, code = time.perf_counter(), revision()
    rows, records = run_table2(pairs, scenarios, seeds, args.reset_noise, args.workers, args.fresh)
    table = markdown(rows)
    fails = failures(records)
    text = (
        "# Table II: wrist tracking\n\n"
        + stamp(_command(), time.perf_counter() - t0, code)
        + f"  \nRuns: {provenance(records)} (a run reused from the cache is not re-made and its time is not in the wall time above)\n\n{table}\n\n"
        + ("Failed runs (not counted):\n\n" + "\n".join(fails) + "\n\n" if fails else "")
        + discussion(rows, seeds, args.reset_noise)
        + "\n"
    )
    return _write_page(text, Path(args.out) if args.out else OUT_DIR / "table2.md", table, fails)


def _fig5(args: argparse.Namespace) -> int:
    from .fig5 import DEFAULT_PAIRS, markdown, run_fig5
    from .machine import revision, stamp

    pairs = [(lo, up, f"{Path(lo).name}_{Path(up).name}") for lo, up in args.pair] if args.pair else list(DEFAULT_PAIRS)
    out_dir = Path(args.out_dir) if args.out_dir else OUT_DIR
    t0, code = time.perf_counter(), revision()
    results = run_fig5(pairs, out_dir, args.scenario, video=not args.no_video)
    body = markdown(results, pairs)
    text = (
        "# Fig. 5: footholds on the stepping stones, commanded against executed\n\n"
        + stamp(_command(), time.perf_counter() - t0, code)
        + "\n\n"
        + f"One run a controller pair of `scenarios/{Path(args.scenario).stem}.yaml` from the deterministic reset (seed 0, no reset noise), as "
        + "`strider-plan run … --plot … --video …` runs it. Red: the commanded footholds (pose and yaw); green: the executed first touchdowns "
        + "(solid) and every other touchdown (faint); dashed red / green: the commanded and executed pelvis paths. A run that falls ends at the fall.\n\n"
        + body
        + "\n"
    )
    (out_dir / "fig5.md").write_text(text)
    print(body)
    print(f"written: {out_dir / 'fig5.md'}")
    return 0


def _plan(args: argparse.Namespace):
    """The ablation plan of table1 / fig3's arguments (fig3 has no evaluation arguments: the defaults)."""
    from .ablation import VARIANTS, AblationPlan
    from .evaluate import REPO

    config = Path(args.config)
    if not config.is_file() and (REPO / config).is_file():
        config = REPO / config
    if not config.is_file():
        raise UserError(f"--config: no training config {args.config}")
    budget = args.budget
    if budget is None:
        from strider_plan.learning.config import TrainConfigError, load_train_config

        try:
            budget = load_train_config(config).iterations
        except TrainConfigError as e:
            raise UserError(str(e)) from None
    if args.seeds < 1:
        raise UserError(f"--seeds must be >= 1, got {args.seeds}")
    n_eval = getattr(args, "eval_seeds", 2)
    if n_eval < 1:
        raise UserError(f"--eval-seeds must be >= 1, got {n_eval}")
    eval_seeds = tuple(range(getattr(args, "eval_seed0", 9000), getattr(args, "eval_seed0", 9000) + n_eval))
    variants = tuple(_names(args.variants, "--variants")) if args.variants else VARIANTS
    return AblationPlan(config, budget, tuple(range(args.seed0, args.seed0 + args.seeds)), variants, eval_seeds, getattr(args, "reset_noise", 1.0))


def _budget_note(plan) -> str:
    from .evaluate import REPO

    folder = plan.folder.relative_to(REPO) if plan.folder.is_relative_to(REPO) else plan.folder
    return f"Budget: `{Path(plan.config).name}`, {plan.budget} iteration(s) a run, training seeds {', '.join(map(str, plan.seeds))}; runs in `{folder}/`."


def _table1(args: argparse.Namespace) -> int:
    from .ablation import earlier_runs, markdown, run_table1
    from .evaluate import provenance
    from .machine import revision, stamp

    plan = _plan(args)
    t0, code = time.perf_counter(), revision()
    rows, records = run_table1(plan, train=not args.no_train, workers=args.workers, rate_from=earlier_runs(), fresh=args.fresh)
    table = markdown(rows)
    fails = [f"- {r.variant} {x}" for r in rows for x in r.failed]
    text = (
        "# Table I: the LD-PPO ablation\n\n"
        + stamp(_command(), time.perf_counter() - t0, code)
        + "  \n"
        + _budget_note(plan)
        + f"  \nEvaluation runs: {provenance(records)}\n\n"
        + args.note
        + f"Protocol: each run's student is the lower body (the upper expert moves the arms) on `{'stepping_stones'}` (e_2D, e_3D at first touchdown, in the "
        + "stance-foot command frame) and `bullet_dodge` (stepping over stones with torso leans and arm swings: posture MAE of pelvis height, torso roll, "
        + f"pitch and yaw against the command), evaluation seeds {', '.join(map(str, plan.eval_seeds))} with reset noise ×{plan.reset_noise:g}; falls over both. "
        + "A figure is the mean over a run's evaluation runs (only the samples before a fall are recorded), then mean ± standard deviation over training seeds "
        + "(no spread with one seed). The paper's rows are its real-robot figures (TianGong Omni, 20 trials an experiment).\n\n"
        + table
        + "\n"
        + ("\nMissing or failed:\n\n" + "\n".join(fails) + "\n" if fails else "")
    )
    return _write_page(text, Path(args.out) if args.out else OUT_DIR / "table1.md", table, fails)


def _fig3(args: argparse.Namespace) -> int:
    from .ablation import earlier_runs, ensure_runs, plot_fig3

    plan = _plan(args)
    failures = ensure_runs(plan, train=not args.no_train, rate_from=earlier_runs())
    png, missing = plot_fig3(plan, Path(args.out) if args.out else OUT_DIR / "fig3.png")
    for (v, s), why in failures.items():
        print(f"{v} seed {s}: {why}")
    if missing:
        print(f"no metrics for: {', '.join(missing)}")
    print(f"written: {png}")
    return 0


def _ablation_arguments(t: argparse.ArgumentParser, evaluation: bool) -> None:
    t.add_argument("--config", default="configs/train/student_g1.yaml", help="the base training config (every run: this with only variant and seed changed)")
    t.add_argument("--budget", type=int, default=None, metavar="ITER", help="training iterations a run (default: the config's)")
    t.add_argument("--seeds", type=int, default=2, help="training seeds a variant")
    t.add_argument("--seed0", type=int, default=0, help="first training seed")
    t.add_argument("--variants", default=None, help="comma-separated subset of ldppo,no_latent,no_encdec,no_dagger,no_ppo (default all five)")
    t.add_argument("--no-train", action="store_true", help="use the finished runs only (say what is missing, train nothing)")
    if evaluation:
        t.add_argument("--eval-seeds", type=int, default=2, help="evaluation seeds a scenario and run")
        t.add_argument("--eval-seed0", type=int, default=9000, help="first evaluation seed")
        t.add_argument("--reset-noise", type=float, default=1.0, help="scale of the evaluation runs' reset noise")
        t.add_argument("--workers", type=int, default=1, help="worker processes for the evaluation runs")
        t.add_argument("--fresh", action="store_true", help="rerun every evaluation (default: reuse the cached ones)")
        t.add_argument("--note", default="", help="a paragraph written above the table (e.g. what the budget means)")


def register(commands: argparse._SubParsersAction, bench: argparse._SubParsersAction) -> None:
    p = commands.add_parser("reproduce", help="regenerate one of the paper's tables or figures in simulation")
    sub = p.add_subparsers(dest="what", required=True, metavar="WHAT")
    t = sub.add_parser("table3", help="Table III: the fraction of footholds C1, C2, C3 pass on stairs, a slope and rough ground, with both C2 forms")
    t.add_argument("--candidates", type=int, default=20000, help="candidate footholds a terrain")
    t.add_argument("--seed", type=int, default=0)
    t.add_argument("--out", default=None, help="Markdown file to write (default docs/reproduction/table3.md)")
    t.set_defaults(func=_table3)

    t = sub.add_parser("table2", help="Table II: left and right wrist position MAE, median, P95 and orientation MAE, per controller pair, over seeds")
    t.add_argument("--pair", nargs=2, action="append", metavar=("LOWER", "UPPER"), help="a lower and an upper policy (name or folder), repeatable (default: the pairs of table2.DEFAULT_PAIRS)")
    t.add_argument("--scenarios", default="bullet_dodge,stairs_box", help="comma-separated scenarios with hand targets (names under scenarios/ or .yaml paths)")
    t.add_argument("--seeds", type=int, default=10, help="seeds a scenario and pair")
    t.add_argument("--seed0", type=int, default=9000, help="first seed")
    t.add_argument("--reset-noise", type=float, default=1.0, help="scale of the runner's reset noise")
    t.add_argument("--workers", type=int, default=1, help="worker processes for the runs")
    t.add_argument("--fresh", action="store_true", help="rerun every run (default: reuse the cached runs under runs/reproduce/eval/)")
    t.add_argument("--out", default=None, help="Markdown file to write (default docs/reproduction/table2.md)")
    t.set_defaults(func=_table2)

    t = sub.add_parser("fig5", help="Fig. 5: the stepping-stone overhead view (commanded vs executed footholds) and a short video, per controller pair")
    t.add_argument("--pair", nargs=2, action="append", metavar=("LOWER", "UPPER"), help="a lower and an upper policy, repeatable (default: policies/student_g1 + policies/upper_g1, and the experts)")
    t.add_argument("--scenario", default="stepping_stones", help="scenario name or .yaml path")
    t.add_argument("--no-video", action="store_true", help="the plots only (the video renders offscreen: EGL or OSMesa)")
    t.add_argument("--out-dir", default=None, help="folder for fig5.md and its files (default docs/reproduction/)")
    t.set_defaults(func=_fig5)

    t = sub.add_parser("table1", help="Table I: the five LD-PPO variants trained alike (reusing finished runs), evaluated alike, beside the paper's real-robot rows")
    _ablation_arguments(t, evaluation=True)
    t.add_argument("--out", default=None, help="Markdown file to write (default docs/reproduction/table1.md)")
    t.set_defaults(func=_table1)

    t = sub.add_parser("fig3", help="Fig. 3: reward and foothold error against samples for the five variants (training what is missing)")
    _ablation_arguments(t, evaluation=False)
    t.add_argument("--out", default=None, help="PNG to write (default docs/reproduction/fig3.png)")
    t.set_defaults(func=_fig3)
