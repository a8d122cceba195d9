"""Table III of the paper: how the three criteria behave on stairs, a slope and rough ground.

For each terrain, candidate footholds are drawn uniformly over the feature (world position, yaw
relative to the stance foot in ±0.4 rad), each with its stance foot 0.25 m behind it on the
terrain, and judged by the robot's foothold filter (``footholds.filter``). Reported per terrain:
the fraction of candidates passing C1, C2 and C3, the fraction accepted ((C1 ∨ C2) ∧ C3), and among
the accepted ones which criterion admits them — C1 (a level band) or C2 alone (a steady incline).
The paper's table is qualitative (Pass / Fail, "admitted by"); it is printed beside the figures.
Rough ground is given at two amplitudes: 2 cm bumps (within ε) and 4 cm bumps.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from strider_plan.footholds.filter import FilterParams, FootholdFilter
from strider_plan.robots import load_robot_config
from strider_plan.scenario import TerrainSpec
from strider_plan.terrain.terrain import Terrain

__all__ = ["TERRAINS", "PAPER_TABLE3", "TerrainRow", "criteria_by_terrain", "markdown"]

#: Each terrain: its features on a 4 m x 3 m map, and the x range (m) the candidates are drawn over.
TERRAINS: dict[str, tuple[list[dict], tuple[float, float]]] = {
    "stairs": ([{"type": "stairs", "start": [0.5, 0.0], "width": 3.0, "steps": 6, "tread": 0.30, "riser": 0.12}], (0.5, 2.3)),
    "slope": ([{"type": "slope", "start": [0.5, 0.0], "length": 2.5, "width": 3.0, "angle_deg": 10.0}], (0.8, 2.7)),
    "rough": ([{"type": "rough", "min": [0.5, -1.4], "max": [3.0, 1.4], "amplitude": 0.02, "seed": 3, "cell": 0.10}], (0.8, 2.7)),
    "rough_4cm": ([{"type": "rough", "min": [0.5, -1.4], "max": [3.0, 1.4], "amplitude": 0.04, "seed": 3, "cell": 0.10}], (0.8, 2.7)),
}
#: The paper's Table III: C1, C2, C3 and what admits the foothold.
PAPER_TABLE3 = {
    "stairs": ("Pass", "Pass", "Pass", "C1, level tread"),
    "slope": ("Fail", "Pass", "Pass", "C2, steady increment"),
    "rough": ("Pass", "Fail", "Pass", "C1, locally level"),
    "rough_4cm": ("Pass", "Fail", "Pass", "C1, locally level"),
}


@dataclass(frozen=True)
class TerrainRow:
    terrain: str
    c2_form: str
    candidates: int
    c1: float
    c2: float
    c3: float
    accepted: float
    by_c1: float  # share of the accepted ones that pass C1
    by_c2_only: float  # share of the accepted ones that C2 alone admits


def criteria_by_terrain(c2: str = "planar", n: int = 20000, seed: int = 0) -> list[TerrainRow]:
    """One row per terrain of :data:`TERRAINS` (see the module docstring)."""
    cfg = load_robot_config("g1")
    rng = np.random.default_rng(seed)
    rows = []
    for name, (features, (x0, x1)) in TERRAINS.items():
        spec = TerrainSpec.model_validate({"resolution": 0.02, "size": [4.0, 3.0], "origin": [-0.5, -1.5], "features": features})
        terrain = Terrain(spec)
        filt = FootholdFilter(terrain.heightmap(), FilterParams.from_robot(cfg, c2=c2))
        x, y = rng.uniform(x0, x1, n), rng.uniform(-1.0, 1.0, n)
        yaw = rng.uniform(-0.4, 0.4, n)
        stance_h = terrain.height(x - 0.25, y)
        r = filt.evaluate(x, y, yaw, 0.0, stance_h)
        acc = np.asarray(r.accepted)
        c1 = np.asarray(r.c1)
        c2v = np.asarray(r.c2)
        n_acc = max(int(acc.sum()), 1)
        rows.append(
            TerrainRow(name, c2, n, float(c1.mean()), float(c2v.mean()), float(np.asarray(r.c3).mean()), float(acc.mean()), float((acc & c1).sum() / n_acc), float((acc & ~c1 & c2v).sum() / n_acc))
        )
    return rows


def markdown(rows: list[TerrainRow]) -> str:
    """The rows as a Markdown table beside the paper's verdicts."""
    lines = [
        "| terrain | C2 form | C1 pass | C2 pass | C3 pass | accepted | admitted by C1 | by C2 alone | paper: C1 / C2 / C3, admitted by |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        p = PAPER_TABLE3[r.terrain]
        shares = " | ".join(f"{100 * v:.1f} %" for v in (r.c1, r.c2, r.c3, r.accepted, r.by_c1, r.by_c2_only))
        lines.append(f"| {r.terrain} | {r.c2_form} | {shares} | {p[0]} / {p[1]} / {p[2]}, {p[3]} |")
    return "\n".join(lines)


#: What the figures say against the paper's table (written under it).
DISCUSSION = """Where this agrees and where it does not:

- **Slope**: as in the paper — C1 rejects every foothold on the 10° incline, C2 admits them all.
- **Stairs**: C1 admits the footholds on a tread. The project's planar C2 (the default) admits no
  more than C1 does: a sole across a nosing is rejected. The paper's literal C2 (`--c2 paper`, the
  twist test of eq. 4 alone) also admits soles straddling a nosing (77 % of what it accepts are
  such), which is why the project does not use it by default.
- **Rough ground**: with bumps within ε (2 cm) both C1 and C2 pass everywhere; with 4 cm bumps C1
  admits 57 % (locally level patches) and C2 alone another third of the accepted ones: the
  bilinear bump lattice is close to planar at the sole's scale. The paper reports C2 failing on
  rough ground; that holds only where the ground is rough at the sole's own scale.
"""


def write(out: Path, n: int, seed: int, command: str = "strider-plan reproduce table3") -> Path:
    """Both C2 forms, printed and written to ``out`` (Markdown)."""
    import time

    from .machine import stamp

    t0 = time.perf_counter()
    rows = criteria_by_terrain("planar", n, seed) + criteria_by_terrain("paper", n, seed)
    text = (
        "# Table III: the criteria by terrain\n\n" + stamp(command, time.perf_counter() - t0) + "\n\n"
        "Regenerated by `strider-plan reproduce table3` "
        f"({n} candidates a terrain, seed {seed}; stairs 0.12 m x 0.30 m, a 10° slope, rough ground of 2 cm and 4 cm bumps on a 0.10 m lattice; "
        "each candidate's stance foot 0.25 m behind it; G1's sole, ε 0.02 m, z_max 0.25 m, κ 1.2).\n\n" + markdown(rows) + "\n\n" + DISCUSSION
    )
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(text)
    return out
