"""`strider-plan run --trace`: one row of the lower expert's internals per 50 Hz tick, printable by
window; a lower policy without a trace is refused with a clear error."""

import json
from pathlib import Path

import numpy as np
import pytest

from strider_plan.cli import main
from strider_plan.experts.trace import fidelity, format_rows
from strider_plan.sim.card import CardError
from strider_plan.sim.runner import RunOptions, run

SCEN = Path(__file__).resolve().parents[1] / "scenarios" / "flat_walk.yaml"


def test_trace_rows(tmp_path: Path, capsys) -> None:
    out = tmp_path / "trace.json"
    res = run(SCEN, RunOptions(lower="expert", upper="expert", progress=False, duration=1.0, trace=out))
    rows = json.loads(out.read_text())
    assert res.files["trace"] == out and 45 <= len(rows) <= 55
    for key in ("t", "phase", "sole_fz", "xi", "xi_ref", "p_cmd", "qp_fz", "a_des", "a_qp", "qdd_base", "qp_cop", "comv", "a_plan", "qd_arms", "qdd_arms"):
        assert key in rows[-1], key
    text = format_rows(rows, 0.5, 0.6)
    assert len(text.splitlines()) == sum(0.5 <= r["t"] <= 0.6 for r in rows)
    assert main(["trace", str(out), "--from", "0.5", "--to", "0.6", "--every", "2"]) == 0
    assert "dxi=" in capsys.readouterr().out
    assert main(["trace", str(out), "--fidelity"]) == 0
    assert "com_z" in capsys.readouterr().out


def test_fidelity_of_a_faithful_plan() -> None:
    """Realised = planned gives correlation and gain 1; a gap in the ticks is skipped."""
    rng = np.random.default_rng(0)
    a = rng.normal(size=(40, 3))
    qa = rng.normal(size=(40, 2))
    t = np.arange(40) * 0.02
    t[20:] += 0.5  # a gap: the tick before it has no realised acceleration
    v = np.vstack([np.zeros(3), np.cumsum(a[:-1] * np.diff(t)[:, None], axis=0)])
    qv = np.vstack([np.zeros(2), np.cumsum(qa[:-1] * np.diff(t)[:, None], axis=0)])
    a[19] = 100.0  # the plan of the tick before the gap: not compared
    rows = [{"t": float(t[k]), "comv": v[k].tolist(), "a_plan": a[k].tolist(), "qd_arms": qv[k].tolist(), "qdd_arms": qa[k].tolist()} for k in range(40)]
    st = fidelity(rows)
    assert set(st) == {"com_x", "com_y", "com_z", "arm_0", "arm_1"}
    for s in st.values():
        assert s["ticks"] == 38 and abs(s["corr"] - 1.0) < 1e-9 and abs(s["gain"] - 1.0) < 1e-9
    with pytest.raises(ValueError, match="at least 3"):
        fidelity(rows[:2])


def test_trace_needs_the_expert(tmp_path: Path) -> None:
    with pytest.raises(CardError, match="records no trace"):
        run(SCEN, RunOptions(lower="hold", upper="hold", progress=False, duration=0.1, trace=tmp_path / "t.json"))
