import json

import pytest

from strider_plan.cli import main

from .conftest import SCENARIOS


def test_check_ok_and_bad(tmp_path, capsys):
    assert main(["check", str(SCENARIOS / "stairs_box.yaml")]) == 0
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: b\nterrain: {size: [1, 1], origin: [0, 0], features: [{type: box}]}\n")
    assert main(["check", str(bad)]) == 2
    err = capsys.readouterr().err
    assert str(bad) in err and "terrain.features.0.box.center" in err


def test_footholds_records(tmp_path):
    pts = tmp_path / "p.json"
    pts.write_text(
        json.dumps(
            [
                {"x": 1.95, "y": 0.0, "yaw": 0.0, "stance_height": 0.0},  # first tread
                {"x": 1.81, "y": 0.0},  # straddles the first nosing
                {"x": 3.0, "y": 1.0, "stance_height": 0.36},  # down beside the landing, 0.36 below the stance
                {"x": 2.55, "y": 0.0, "stance_height": 0.0},  # third tread, 0.36 above the stance
            ]
        )
    )
    out = tmp_path / "r.json"
    assert main(["footholds", str(SCENARIOS / "stairs_box.yaml"), "--points", str(pts), "--json", str(out)]) == 0
    recs = json.loads(out.read_text())
    assert [r["accepted"] for r in recs] == [True, False, False, False]
    assert recs[0]["z"] == pytest.approx(0.12)
    assert recs[1]["reasons"] == ["c1", "c2"]
    assert recs[2]["reasons"] == ["c3"] and recs[3]["reasons"] == ["c3"]
    assert set(recs[0]) == {"accepted", "c1", "c2", "c3", "z", "reasons"}
    # The literal paper C2 and a looser z_max change verdicts as they should.
    assert main(["footholds", str(SCENARIOS / "stairs_box.yaml"), "--points", str(pts), "--json", str(out), "--z-max", "0.4"]) == 0
    assert json.loads(out.read_text())[3]["accepted"] is True


def test_footholds_bad_points(tmp_path, capsys):
    pts = tmp_path / "p.json"
    pts.write_text(json.dumps([{"x": "one", "y": 0}]))
    assert main(["footholds", str(SCENARIOS / "stairs_box.yaml"), "--points", str(pts)]) == 2
    assert "[0].x: expected a finite number" in capsys.readouterr().err


def test_show_writes_png(tmp_path):
    out = tmp_path / "m.png"
    assert main(["show", str(SCENARIOS / "stepping_stones.yaml"), "--png", str(out)]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_bench_filter_json(tmp_path):
    out = tmp_path / "b.json"
    assert main(["bench", "filter", "--candidates", "20000", "--baseline-candidates", "500", "--json", str(out)]) == 0
    r = json.loads(out.read_text())
    assert {"candidates_per_s", "baseline_candidates_per_s", "ratio"} <= set(r)
    assert r["agreement"] == 1.0
