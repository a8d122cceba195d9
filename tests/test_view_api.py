"""`strider-plan view` without a browser: the session's checks and the HTTP API of the real server."""

from __future__ import annotations

import http.client
import json
import math
from pathlib import Path

import numpy as np
import pytest
import umsgpack
from meshcat.servers.tree import find_node

from strider_plan.draw.scene import SceneStyle
from strider_plan.scenario import FootstepsTask, load_scenario
from strider_plan.viz.cli import make_server
from strider_plan.viz.session import FootstepSession

from .conftest import ROOT, SCENARIOS

STAIRS = SCENARIOS / "stairs_box.yaml"

# stairs_box: first riser at x = 1.8, treads 0.30 deep, risers 0.12. The foot frame sits 0.035 m
# behind the sole's centre (l_r 0.055, l_f 0.125), so a sole centred on tread 1 has x = 1.915.
APPROACH = [(0.30, 0.12), (0.60, -0.12), (0.90, 0.12), (1.20, -0.12), (1.50, 0.12), (1.60, -0.12)]
TREAD1 = (1.915, 0.12)
NOSING2 = (2.10, -0.12)  # the edge between tread 1 (0.12) and tread 2 (0.24)
GOAL = (3.0, 0.0)  # pelvis goal on the landing (top 0.36), up the remaining treads


# ---------------------------------------------------------------- session (no server)


@pytest.fixture(scope="module")
def session() -> FootstepSession:
    return FootstepSession(load_scenario(STAIRS))


def test_start_stance_is_the_planners(session: FootstepSession) -> None:
    st = session.start
    assert st.left.y > 0.05 and st.right.y < -0.05 and st.left.z == 0.0
    assert st == session.planner.stance_at(session.scen.start)


def test_swing_preview_and_clearance(session: FootstepSession) -> None:
    v = session.evaluate(0.3, 0.12, 0.0, "left")
    h = session.model.swing_clearance
    assert v.accepted and v.swing.clearance == pytest.approx(h) and not v.swing.collision
    assert v.swing.points[:, 2].max() == pytest.approx(h, abs=1e-3)  # eq. 11: apex 4·½·½·h at s = ½
    assert v.swing.points[0] == pytest.approx([session.start.left.x, session.start.left.y, 0.0])
    assert v.swing.points[-1] == pytest.approx([0.3, 0.12, 0.0])


def test_verdicts_name_their_reasons() -> None:
    s = FootstepSession(load_scenario(STAIRS))
    m = s.model
    v = s.evaluate(m.max_forward + 0.1, 0.12, 0.0, "left")
    assert not v.accepted and v.reasons == ["reach"] and any("forward" in d for d in v.details)
    v = s.evaluate(0.2, -0.05, 0.0, "left")  # left foot to the right of the right foot
    assert v.reasons == ["reach"] and any("legs crossing" in d for d in v.details)
    for x, y in APPROACH:
        s.add(s.evaluate(x, y, 0.0))
    up = s.evaluate(*TREAD1, 0.0)
    assert up.accepted and up.z == pytest.approx(0.12)
    assert up.swing.clearance > m.swing_clearance  # the toe must clear the first nosing
    nose = s.evaluate(*NOSING2, 0.0, "right")
    assert {"c1", "c2"} <= set(nose.reasons) and not nose.c1 and not nose.c2 and nose.c3


# ---------------------------------------------------------------- HTTP API


class Client:
    def __init__(self, url: str) -> None:
        self.host, port = url.split("//")[1].split("/")[0].split(":")
        self.port = int(port)

    def request(self, method: str, path: str, body: object = None, raw: bytes | None = None, ctype: str = "application/json", headers: dict | None = None) -> tuple[int, dict]:
        conn = http.client.HTTPConnection(self.host, self.port, timeout=30)
        data = raw if raw is not None else (None if body is None else json.dumps(body).encode())
        conn.request(method, path, body=data, headers={**({"Content-Type": ctype} if data is not None else {}), **(headers or {})})
        r = conn.getresponse()
        payload = r.read()
        conn.close()
        return r.status, (json.loads(payload) if r.getheader("Content-Type", "").startswith("application/json") else {"_raw": payload})

    def post(self, action: str, body: object = None, **kw: object) -> tuple[int, dict]:
        return self.request("POST", f"/api/{action}", {} if body is None else body, **kw)


@pytest.fixture(scope="module")
def server(tmp_path_factory: pytest.TempPathFactory):
    out = tmp_path_factory.mktemp("view") / "clicked.yaml"
    srv = make_server(STAIRS, save=out, robot=False).start()
    yield srv, Client(srv.url), out
    srv.stop()


def _scene_object(srv, *path: str) -> dict | None:
    node = find_node(srv.bridge.tree, ["meshcat", "strider", *path])
    return None if node.object is None else umsgpack.unpackb(node.object)


def test_binds_loopback_and_serves_page(server) -> None:
    srv, c, _ = server
    assert srv.bridge.sockets[0].getsockname()[0] == "127.0.0.1"
    status, body = c.request("GET", "/strider")
    assert status == 200 and b"/static/main.min.js" in body["_raw"] and b"/strider/static/view.js" in body["_raw"]
    status, body = c.request("GET", "/static/main.min.js")
    assert status == 200 and len(body["_raw"]) > 100_000  # meshcat's viewer bundle, same origin
    status, st = c.request("GET", "/api/state")
    assert status == 200 and st["scenario"] == "stairs_box" and st["steps"] == []
    assert _scene_object(srv, "terrain") is not None  # the terrain mesh reached the bridge


def test_foothold_sequence_filter_and_errors(server) -> None:
    srv, c, out = server
    c.post("clear")
    for x, y in APPROACH:
        status, v = c.post("foothold", {"x": x, "y": y, "yaw": 0.0})
        assert status == 200 and v["accepted"], v
    assert v["side"] == "right" and v["next_side"] == "left"  # sides alternate

    status, v = c.post("foothold", {"x": TREAD1[0], "y": TREAD1[1], "yaw": 0.0, "side": "left"})
    assert status == 200
    assert set(v) >= {"accepted", "c1", "c2", "c3", "z", "reasons", "stance_relative"}
    assert v["accepted"] and v["reasons"] == [] and v["z"] == pytest.approx(0.12)
    rel = v["stance_relative"]  # in the right (stance) foot's frame at (1.60, -0.12, 0)
    assert rel["x"] == pytest.approx(TREAD1[0] - 1.60) and rel["y"] == pytest.approx(0.24) and rel["z"] == pytest.approx(0.12)
    assert v["swing"]["clearance"] >= srv.app.session.cfg.step_model.swing_clearance
    assert v["ik"]["feasible"] and 0.6 < v["ik"]["height"] < 0.85, v["ik"]  # placo posture on the new stance
    green = _scene_object(srv, "sequence", str(v["index"]), "foot")
    assert green["object"]["materials"][0]["color"] == SceneStyle().accepted

    status, v = c.post("foothold", {"x": NOSING2[0], "y": NOSING2[1], "yaw": 0.0})
    assert status == 200 and not v["accepted"] and {"c1", "c2"} <= set(v["reasons"])
    assert not v["c1"] and not v["c2"]
    red = _scene_object(srv, "candidate", "foot")
    assert red["object"]["materials"][0]["color"] == SceneStyle().rejected
    n_steps = v["sequence_length"]

    bad = [
        ({"x": "1.0", "y": 0.0}, "must be a number"),
        ({"x": True, "y": 0.0}, "must be a number"),
        ({"y": 0.0}, "'x' is required"),
        ({"x": 1e9, "y": 0.0}, "outside the map"),
        ({"x": 1.0, "y": 0.0, "yaw": 90.0}, "radians"),
        ({"x": 1.0, "y": 0.0, "side": "middle"}, "'side'"),
        ({"x": 1.0, "y": 0.0, "path": "/etc/passwd"}, "unknown field"),
        ([1, 2], "expected a JSON object"),
    ]
    for body, why in bad:
        status, r = c.post("foothold", body)
        assert status == 400 and why in r["error"], (body, r)
    for raw, why in [(b'{"x": NaN, "y": 0}', "not a finite number"), (b'{"x": 1,', "not valid JSON"), (b"\xff\xfe", "UTF-8")]:
        status, r = c.post("foothold", raw=raw)
        assert status == 400 and why in r["error"], (raw, r)
    status, r = c.post("foothold", {"x": 1.0, "y": 0.0}, ctype="text/plain")
    assert status == 415
    status, r = c.request("POST", "/api/foothold", {"x": 1.0, "y": 0.0}, headers={"Origin": "http://elsewhere.example"})
    assert status == 403 and "cross-origin" in r["error"]
    status, r = c.request("POST", "/api/nonsense", {})
    assert status == 400 and "unknown action" in r["error"]
    status, r = c.post("save", {"path": "/tmp/elsewhere.yaml"})
    assert status == 400 and "command line" in r["error"]

    # The server survived all of that: the next click still works and nothing was added by the bad ones.
    status, v = c.post("foothold", {"x": TREAD1[0], "y": -0.12, "yaw": 0.0})
    assert status == 200 and v["accepted"] and v["index"] == n_steps

    status, r = c.post("undo")
    assert status == 200 and r["sequence_length"] == n_steps and _scene_object(srv, "sequence", str(n_steps), "foot") is None
    status, r = c.post("save")
    assert status == 200 and r["steps"] == n_steps and Path(r["path"]) == out
    saved = load_scenario(out)
    task = saved.tasks[0]
    assert isinstance(task, FootstepsTask) and len(task.steps) == n_steps
    assert [s.side for s in task.steps] == ["left", "right"] * (n_steps // 2) + ["left"] * (n_steps % 2)
    assert task.steps[-1].xy == pytest.approx(TREAD1) and task.steps[-1].z == pytest.approx(0.12)
    assert saved.terrain == load_scenario(STAIRS).terrain
    from strider_plan.cli import main

    assert main(["plan", str(out), "--time-limit", "8"]) == 0  # `strider-plan plan` accepts the saved sequence

    status, r = c.post("clear")
    assert status == 200 and r["removed"] == n_steps
    status, r = c.post("save")
    assert status == 400 and "empty" in r["error"]


def test_yaw_is_judged_relative_to_the_stance_foot(server) -> None:
    _, c, _ = server
    c.post("clear")
    status, v = c.post("foothold", {"x": 0.25, "y": 0.12, "yaw": 0.3})
    assert status == 200 and v["accepted"] and v["stance_relative"]["yaw"] == pytest.approx(0.3)
    status, v = c.post("foothold", {"x": 0.45, "y": -0.12, "yaw": -0.3})  # 0.6 rad from the left foot
    assert not v["accepted"] and "reach" in v["reasons"]
    assert math.isclose(v["stance_relative"]["yaw"], -0.6, abs_tol=1e-9)
    c.post("clear")


def test_plan_to_here_draws_and_adopts(server) -> None:
    srv, c, _ = server
    c.post("clear")
    for x, y in APPROACH[:2]:
        assert c.post("foothold", {"x": x, "y": y})[1]["accepted"]
    status, p = c.post("plan", {"x": GOAL[0], "y": GOAL[1], "yaw": 0.0})
    assert status == 200 and p["status"] == "solved" and len(p["steps"]) > 5, p
    assert p["steps"][0]["side"] == "left"  # continues the alternation after the clicked right step
    assert _scene_object(srv, "plan", "steps", "0", "foot")["object"]["materials"][0]["color"] == SceneStyle().plan
    assert _scene_object(srv, "plan", "goal") is not None
    status, r = c.post("adopt")
    assert status == 200 and r["sequence_length"] == 2 + len(p["steps"])
    assert _scene_object(srv, "plan", "steps", "0", "foot") is None  # the plan became the sequence
    status, r = c.post("adopt")
    assert status == 400 and "no solved plan" in r["error"]
    status, r = c.post("plan", {"x": GOAL[0], "y": GOAL[1], "yaw": "east"})
    assert status == 400
    c.post("clear")


def test_execute_runs_the_sequence_in_mujoco(server) -> None:
    srv, c, _ = server
    c.post("clear")
    status, r = c.post("execute")
    assert status == 400 and "empty" in r["error"]
    for x, y in APPROACH[:4]:
        assert c.post("foothold", {"x": x, "y": y})[1]["accepted"]
    status, r = c.post("execute")
    assert status == 200 and not r["fell"], r
    assert len(r["executed"]) == len(r["commanded"]) == 4
    for e, cmd in zip(r["executed"], r["commanded"]):  # the default lower policy replays the IK posture kinematically
        assert abs(e["x"] - cmd["x"]) < 0.01 and abs(e["y"] - cmd["y"]) < 0.01
    assert "executed 4/4 steps" in r["summary"]
    assert r["frames"] > 4 / 0.02 * 0.9  # the recorded trajectory: every policy tick of ≥ 4 s
    assert _scene_object(srv, "executed", "feet", "0")["object"]["materials"][0]["color"] == SceneStyle().executed
    assert _scene_object(srv, "executed", "pelvis") is not None
    c.post("clear")


def test_cluster_mesh_keeps_shape_and_drops_collapsed_faces() -> None:
    from strider_plan.draw.robot import cluster_mesh

    # Two triangles of a unit square, plus a sliver whose vertices fall into one cell.
    tris = np.array([[[0, 0, 0], [1, 0, 0], [1, 1, 0]], [[0, 0, 0], [1, 1, 0], [0, 1, 0]], [[0.5, 0.5, 0.0], [0.5001, 0.5, 0.0], [0.5, 0.5001, 0.0]]], dtype=float)
    v, f = cluster_mesh(tris, 0.01)
    assert len(f) == 2 and len(v) == 5  # the sliver collapsed; the square's 4 corners shared
    assert np.allclose(np.sort(v[np.unique(f)], axis=0), np.sort(np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float), axis=0))
    # Orientation is kept: both faces still point +z.
    n = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    assert np.all(n[:, 2] > 0)


def test_cli_prints_the_url_serves_and_stops(tmp_path: Path) -> None:
    import re
    import signal
    import subprocess
    import sys

    exe = str(Path(sys.executable).parent / "strider-plan")  # the console script, as a person runs it
    cmd = [exe, "view", str(STAIRS), "--no-robot", "--save", str(tmp_path / "o.yaml")]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT)
    try:
        line = proc.stdout.readline()
        m = re.search(r"(http://127\.0\.0\.1:\d+)/strider", line)
        assert m, (line, proc.stderr.read() if proc.poll() is not None else "")
        status, st = Client(m.group(0)).request("GET", "/api/state")
        assert status == 200 and st["save_path"] == str(tmp_path / "o.yaml")
    finally:
        proc.send_signal(signal.SIGTERM)
        assert proc.wait(timeout=30) == 0


def test_cli_refuses_bad_arguments(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    from strider_plan.cli import main

    assert main(["view", str(STAIRS), "--save", str(tmp_path / "o.txt")]) == 2
    assert "--save must name a .yaml file" in capsys.readouterr().err
    assert main(["view", str(tmp_path / "nope.yaml")]) == 2
    assert "nope.yaml" in capsys.readouterr().err
    assert main(["view", str(STAIRS), "--lower", "no-such-policy"]) == 2
    assert "--lower 'no-such-policy'" in capsys.readouterr().err
