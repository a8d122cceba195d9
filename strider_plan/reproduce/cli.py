"""``strider-plan reproduce table3``: the paper's Table III (criteria by terrain), under docs/reproduction/."""

from __future__ import annotations

import argparse
from pathlib import Path

#: Where the regenerated tables are written (the repository's docs/reproduction/).
OUT_DIR = Path(__file__).resolve().parents[2] / "docs" / "reproduction"


def _table3(args: argparse.Namespace) -> int:
    from .table3 import write

    out = write(Path(args.out) if args.out else OUT_DIR / "table3.md", args.candidates, args.seed)
    print(out.read_text())
    print(f"written: {out}")
    return 0


def register(commands: argparse._SubParsersAction, bench: argparse._SubParsersAction) -> None:
    p = commands.add_parser("reproduce", help="regenerate one of the paper's tables or figures in simulation")
    sub = p.add_subparsers(dest="what", required=True, metavar="WHAT")
    t = sub.add_parser("table3", help="Table III: the fraction of footholds C1, C2, C3 pass on stairs, a slope and rough ground, with both C2 forms")
    t.add_argument("--candidates", type=int, default=20000, help="candidate footholds a terrain")
    t.add_argument("--seed", type=int, default=0)
    t.add_argument("--out", default=None, help="Markdown file to write (default docs/reproduction/table3.md)")
    t.set_defaults(func=_table3)
