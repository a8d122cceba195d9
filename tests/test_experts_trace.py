"""`strider-plan run --trace`: one row of the lower expert's internals per 50 Hz tick, printable by
window; a lower policy without a trace is refused with a clear error."""

import json
from pathlib import Path

import pytest

from strider_plan.experts.trace import format_rows, main
from strider_plan.sim.card import CardError
from strider_plan.sim.runner import RunOptions, run

SCEN = Path(__file__).resolve().parents[1] / "scenarios" / "flat_walk.yaml"


def test_trace_rows(tmp_path: Path, capsys) -> None:
    out = tmp_path / "trace.json"
    res = run(SCEN, RunOptions(lower="expert", upper="expert", progress=False, duration=1.0, trace=out))
    rows = json.loads(out.read_text())
    assert res.files["trace"] == out and 45 <= len(rows) <= 55
    for key in ("t", "phase", "sole_fz", "xi", "xi_ref", "p_cmd", "qp_fz", "a_des", "a_qp", "qdd_base", "qp_cop"):
        assert key in rows[-1], key
    text = format_rows(rows, 0.5, 0.6)
    assert len(text.splitlines()) == sum(0.5 <= r["t"] <= 0.6 for r in rows)
    assert main([str(out), "--from", "0.5", "--to", "0.6", "--every", "2"]) == 0
    assert "dxi=" in capsys.readouterr().out


def test_trace_needs_the_expert(tmp_path: Path) -> None:
    with pytest.raises(CardError, match="records no trace"):
        run(SCEN, RunOptions(lower="hold", upper="hold", progress=False, duration=0.1, trace=tmp_path / "t.json"))
