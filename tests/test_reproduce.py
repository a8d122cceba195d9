"""`strider-plan reproduce table3`: the criteria by terrain on a small sample."""

from __future__ import annotations

from strider_plan.reproduce.table3 import criteria_by_terrain, markdown


def test_table3_slope_is_admitted_by_c2_and_stairs_by_c1() -> None:
    rows = {r.terrain: r for r in criteria_by_terrain("planar", n=2000, seed=1)}
    assert rows["slope"].c1 == 0.0 and rows["slope"].accepted > 0.95 and rows["slope"].by_c2_only > 0.95
    assert rows["stairs"].by_c1 == 1.0 and 0.0 < rows["stairs"].accepted < 0.5
    paper = {r.terrain: r for r in criteria_by_terrain("paper", n=2000, seed=1)}
    assert paper["stairs"].accepted > rows["stairs"].accepted  # the literal C2 admits soles across a nosing
    assert "| slope | planar |" in markdown(list(rows.values()))
