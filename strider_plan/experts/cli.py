"""Commands: ``trace`` (print an expert trace written by ``run --trace``, ``.trace``), ``bench experts``
(closed-loop expert benchmark, ``.bench``) and ``bench robustness`` (a lower and an upper policy,
the experts by default, over seeds of scenarios with reset noise, ``.sweep``)."""

from __future__ import annotations

import argparse


def register(commands: argparse._SubParsersAction, bench: argparse._SubParsersAction) -> None:
    from . import sweep, trace
    from .bench import add_arguments, run_from_args

    p = commands.add_parser("trace", help="print a window of an expert trace (strider-plan run --trace): DCM, ZMP, QP forces, swing; or the QP's fidelity")
    trace.add_arguments(p)
    p.set_defaults(func=trace.run_from_args)

    b = bench.add_parser("experts", help="expert closed loop: pushes, step touchdown errors, walking, per-tick cost")
    add_arguments(b)
    b.set_defaults(func=run_from_args)

    b = bench.add_parser(
        "robustness",
        aliases=["seeds"],
        help="a lower and an upper policy (default: the experts) over seeded runs of scenarios with reset noise: falls/N, e_2D/e_3D, wrist MAE, velocity error, CPU per tick",
    )
    sweep.add_arguments(b)
    b.set_defaults(func=sweep.run_from_args)
