"""`strider-plan view` in a real headless Chromium, driven over the DevTools protocol.

The test clicks with real mouse events at the screen position of world points (the page projects
them with its camera), so each click goes through the page's raycast against the meshcat terrain
and its POST to the API, exactly as a person's would. Skipped only where no chromium is installed.

Set STRIDER_VIEW_SCREENSHOT=docs/view.png to write the page's screenshot there as well.
"""

from __future__ import annotations

import base64
import contextlib
import json
import math
import os
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import pytest

from strider_plan.draw.scene import SceneStyle
from strider_plan.scenario import FootstepsTask, load_scenario
from strider_plan.viz.cli import make_server

from .test_view_api import APPROACH, GOAL, NOSING2, STAIRS, TREAD1

CHROMIUM = os.environ.get("CHROMIUM") or shutil.which("chromium") or shutil.which("chromium-browser")
# The README screenshot is taken at 1280×800; the test itself runs smaller (software WebGL is slow).
WIDTH, HEIGHT = (1280, 800) if os.environ.get("STRIDER_VIEW_SCREENSHOT") else (1024, 640)

pytestmark = [
    pytest.mark.browser,
    pytest.mark.skipif(CHROMIUM is None, reason="chromium is not installed (Debian: apt-get install chromium)"),
]


class DevTools:
    """Headless Chromium with one page, commanded over the DevTools protocol (CDP) websocket."""

    def __init__(self, exe: str, timeout: float = 30.0) -> None:
        from websockets.sync.client import connect

        self.profile = tempfile.mkdtemp(prefix="strider-chromium-")
        args = [
            exe,
            "--headless",
            "--no-sandbox",
            "--no-first-run",
            "--no-default-browser-check",
            "--disable-gpu-sandbox",
            "--use-angle=swiftshader",
            "--enable-unsafe-swiftshader",
            "--hide-scrollbars",
            f"--window-size={WIDTH},{HEIGHT}",
            "--remote-debugging-address=127.0.0.1",
            "--remote-debugging-port=0",
            f"--user-data-dir={self.profile}",
            "about:blank",
        ]
        self.proc = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        port_file = Path(self.profile) / "DevToolsActivePort"
        t0 = time.monotonic()
        while not (port_file.is_file() and len(port_file.read_text().split()) >= 2):
            if self.proc.poll() is not None or time.monotonic() - t0 > timeout:
                self.close()
                raise RuntimeError(f"{exe} did not open its DevTools port")
            time.sleep(0.05)
        port = int(port_file.read_text().split()[0])
        import urllib.request

        targets = json.loads(urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list", timeout=timeout).read())
        page = next(t for t in targets if t["type"] == "page")
        self._stack = contextlib.ExitStack()
        self.ws = self._stack.enter_context(connect(page["webSocketDebuggerUrl"], max_size=None, open_timeout=timeout))
        self.next_id = 0
        self.console: list[str] = []
        self.call("Runtime.enable")
        self.call("Page.enable")
        self.call("Emulation.setDeviceMetricsOverride", width=WIDTH, height=HEIGHT, deviceScaleFactor=1, mobile=False)

    def call(self, method: str, timeout: float = 60.0, **params: object) -> dict:
        self.next_id += 1
        self.ws.send(json.dumps({"id": self.next_id, "method": method, "params": params}))
        t_end = time.monotonic() + timeout
        while True:
            msg = json.loads(self.ws.recv(timeout=max(0.1, t_end - time.monotonic())))
            if msg.get("method") == "Runtime.exceptionThrown":
                self.console.append(json.dumps(msg["params"]["exceptionDetails"])[:500])
            if msg.get("id") == self.next_id:
                if "error" in msg:
                    raise RuntimeError(f"{method}: {msg['error']}")
                return msg["result"]

    def js(self, expression: str) -> object:
        r = self.call("Runtime.evaluate", expression=expression, awaitPromise=True, returnByValue=True)
        if "exceptionDetails" in r:
            raise RuntimeError(f"{expression}: {r['exceptionDetails'].get('exception', {}).get('description', r['exceptionDetails'])}")
        return r["result"].get("value")

    def wait(self, expression: str, timeout: float = 60.0) -> object:
        t_end = time.monotonic() + timeout
        while time.monotonic() < t_end:
            v = self.js(expression)
            if v:
                return v
            time.sleep(0.1)
        raise AssertionError(f"timed out waiting for {expression}; page errors: {self.console}")

    def click(self, x: float, y: float, shift: bool = False) -> None:
        mods = 8 if shift else 0
        self.call("Input.dispatchMouseEvent", type="mousePressed", x=x, y=y, button="left", clickCount=1, modifiers=mods)
        self.call("Input.dispatchMouseEvent", type="mouseReleased", x=x, y=y, button="left", clickCount=1, modifiers=mods)

    def drag(self, a: dict, b: dict, shift: bool = True, steps: int = 5) -> None:
        mods = 8 if shift else 0
        self.call("Input.dispatchMouseEvent", type="mouseMoved", x=a["x"], y=a["y"], modifiers=mods)
        self.call("Input.dispatchMouseEvent", type="mousePressed", x=a["x"], y=a["y"], button="left", clickCount=1, modifiers=mods)
        for k in range(1, steps + 1):
            x, y = a["x"] + (b["x"] - a["x"]) * k / steps, a["y"] + (b["y"] - a["y"]) * k / steps
            self.call("Input.dispatchMouseEvent", type="mouseMoved", x=x, y=y, button="left", buttons=1, modifiers=mods)
        self.call("Input.dispatchMouseEvent", type="mouseReleased", x=b["x"], y=b["y"], button="left", clickCount=1, modifiers=mods)

    def key(self, key: str) -> None:
        for kind in ("keyDown", "keyUp"):
            self.call("Input.dispatchKeyEvent", type=kind, key=key, text=key if kind == "keyDown" else "")

    def screenshot(self) -> bytes:
        return base64.b64decode(self.call("Page.captureScreenshot", format="png")["data"])

    def close(self) -> None:
        if getattr(self, "_stack", None) is not None:
            self._stack.close()
        self.proc.terminate()
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
        shutil.rmtree(self.profile, ignore_errors=True)


def click_world(b: DevTools, x: float, y: float, z: float) -> dict:
    """Click the screen point of world (x, y, z) and return the API's answer the page received."""
    n = b.js("strider.ui.responses")
    p = b.js(f"strider.worldToScreen({x}, {y}, {z})")
    assert 0 < p["x"] < WIDTH and 0 < p["y"] < HEIGHT, f"world point ({x}, {y}, {z}) is off screen at {p}"
    b.click(p["x"], p["y"])
    b.wait(f"strider.ui.responses > {n} && !strider.ui.busy")
    return b.js("strider.ui.lastResponse")


def click_button(b: DevTools, element_id: str) -> None:
    r = b.js(f"(() => {{ const r = document.getElementById('{element_id}').getBoundingClientRect(); return {{x: r.x + r.width / 2, y: r.y + r.height / 2}}; }})()")
    b.click(r["x"], r["y"])


@pytest.fixture(scope="module")
def page(tmp_path_factory: pytest.TempPathFactory):
    out = tmp_path_factory.mktemp("view-browser") / "clicked.yaml"
    srv = make_server(STAIRS, save=out).start()
    b = DevTools(CHROMIUM)
    try:
        b.call("Page.navigate", url=srv.url)
        b.wait("window.strider !== undefined && strider.ready()", timeout=90)
        b.wait("strider.nodeExists(['robot', 'visuals'])", timeout=60)
        yield b, srv, out
    finally:
        b.close()
        srv.stop()


def test_click_footholds_plan_and_save(page, tmp_path: Path) -> None:
    b, _srv, out = page
    style = SceneStyle()
    ground = 0.0
    # The walk to the stairs through the page's API client (the clicks that matter come next).
    for x, y in APPROACH[:-1]:
        r = b.js(f"strider.api('foothold', {{x: {x}, y: {y}}})")
        assert r["status"] == 200 and r["data"]["accepted"], r
    b.js("strider.refresh()")
    r = click_world(b, *APPROACH[-1], ground)  # a real click on flat ground
    assert r["status"] == 200 and r["data"]["accepted"], r

    # Centre of the first tread: accepted, a green marker in the scene, and the page says so.
    r = click_world(b, TREAD1[0], TREAD1[1], 0.12)
    v = r["data"]
    assert r["status"] == 200 and v["accepted"], v
    assert abs(v["x"] - TREAD1[0]) < 0.02 and abs(v["y"] - TREAD1[1]) < 0.02 and abs(v["z"] - 0.12) < 1e-6
    assert b.js(f"strider.markerColor(['sequence', '{v['index']}', 'foot'])") == style.accepted
    assert b.js("document.getElementById('verdict').dataset.state") == "accepted"
    assert b.js("strider.viewer.scene_tree.find(['meshcat', 'strider', 'ghost']).object.visible") is True  # IK ghost
    assert "IK posture (ghost): feasible" in b.js("document.getElementById('verdict').textContent")

    # A malformed POST from the page gets a 400 with the reason; the next click still works.
    bad_body = json.dumps(json.dumps({"x": "two", "y": 0}))  # a JS string literal of the JSON text
    status, err = b.js(f"fetch('/api/foothold', {{method: 'POST', headers: {{'Content-Type': 'application/json'}}, body: {bad_body}}}).then(async r => [r.status, (await r.json()).error])")
    assert status == 400 and "'x' must be a number" in err
    r = click_world(b, TREAD1[0], -0.12, 0.12)
    assert r["status"] == 200 and r["data"]["accepted"], r
    n_steps = r["data"]["sequence_length"]
    # The page redraws its sequence list after the answer arrives: wait for it (it raced under load).
    assert b.wait(f"document.querySelectorAll('#sequence li').length === {n_steps}", timeout=10.0)

    # A stair nosing: rejected, a red marker, and the page names C1 and C2.
    r = click_world(b, NOSING2[0], 0.12, 0.18)
    v = r["data"]
    assert r["status"] == 200 and not v["accepted"] and {"c1", "c2"} <= set(v["reasons"]), v
    assert b.js("strider.markerColor(['candidate', 'foot'])") == style.rejected
    text = b.js("document.getElementById('verdict').textContent")
    assert "rejected" in text and "C1" in text and "C2" in text
    assert b.js("document.querySelectorAll('#sequence li').length") == n_steps  # not added

    # Plan to here: the button, then a click on the goal; the plan is drawn in the scene.
    click_button(b, "plan")
    assert b.js("strider.ui.mode") == "goal"
    r = click_world(b, GOAL[0], GOAL[1], 0.36)
    assert r["status"] == 200 and r["data"]["status"] == "solved", r
    assert abs(r["data"]["goal"][0] - GOAL[0]) < 0.03 and abs(r["data"]["goal"][1] - GOAL[1]) < 0.03
    b.wait("strider.nodeExists(['plan', 'steps', '0', 'foot'])", timeout=20)
    assert b.js("strider.markerColor(['plan', 'steps', '0', 'foot'])") == style.plan
    assert "solved" in b.js("document.getElementById('message').textContent")
    assert b.js("strider.ui.mode") == "foothold"

    shot = b.screenshot()
    assert shot[:8] == b"\x89PNG\r\n\x1a\n" and len(shot) > 20_000
    (tmp_path / "view.png").write_bytes(shot)
    if os.environ.get("STRIDER_VIEW_SCREENSHOT"):
        Path(os.environ["STRIDER_VIEW_SCREENSHOT"]).write_bytes(shot)

    # Save: the page's button; the file is the one named on the command line and it validates.
    n = b.js("strider.ui.responses")
    click_button(b, "save")
    b.wait(f"strider.ui.responses > {n} && !strider.ui.busy")
    assert f"saved {n_steps} steps" in b.js("document.getElementById('message').textContent")
    saved = load_scenario(out)
    task = saved.tasks[0]
    assert isinstance(task, FootstepsTask) and len(task.steps) == n_steps
    assert task.steps[n_steps - 2].xy == pytest.approx(TREAD1, abs=0.02)
    from strider_plan.cli import main

    assert main(["plan", str(out), "--time-limit", "8"]) == 0  # `strider-plan plan` plans through every clicked step


def test_keys_pick_side_and_shift_drag_sets_yaw(page) -> None:
    b, srv, _ = page
    click_button(b, "clear")
    b.wait("document.querySelectorAll('#sequence li').length === 0 && !strider.ui.busy")
    r = click_world(b, 0.25, -0.12, 0.0)
    assert r["data"]["side"] == "right" and r["data"]["accepted"], r  # auto: the nearer foot starts
    b.key("r")  # the next click is the right foot's again, not the alternating left
    assert b.js("strider.ui.side") == "right"
    r = click_world(b, 0.35, -0.12, 0.0)
    assert r["data"]["side"] == "right" and r["data"]["accepted"], r
    assert b.js("strider.ui.side") == "auto"  # a picked side holds for one click

    # Shift+drag: the foothold at the press, its yaw along the drag (0.3 rad here).
    n = b.js("strider.ui.responses")
    a = b.js("strider.worldToScreen(0.55, 0.12, 0.0)")
    e = b.js(f"strider.worldToScreen({0.55 + 0.3 * math.cos(0.3)}, {0.12 + 0.3 * math.sin(0.3)}, 0.0)")
    b.drag(a, e)
    b.wait(f"strider.ui.responses > {n} && !strider.ui.busy")
    v = b.js("strider.ui.lastResponse")["data"]
    assert v["side"] == "left" and v["accepted"], v
    assert abs(v["x"] - 0.55) < 0.02 and abs(v["y"] - 0.12) < 0.02 and abs(v["yaw"] - 0.3) < 0.05, v
    assert abs(v["stance_relative"]["yaw"] - 0.3) < 0.05

    b.key("u")  # undo
    b.wait("document.querySelectorAll('#sequence li').length === 2 && !strider.ui.busy")
    assert [st.side for st in srv.app.session.steps] == ["right", "right"]


def test_execute_plays_back_in_the_viewer(page) -> None:
    b, srv, _ = page
    n_steps = b.js("document.querySelectorAll('#sequence li').length")
    assert n_steps >= 2, "runs after the tests above, on the sequence they leave"
    n = b.js("strider.ui.responses")
    click_button(b, "execute")
    b.wait(f"strider.ui.responses > {n} && !strider.ui.busy", timeout=120)
    r = b.js("strider.ui.lastResponse")
    assert r["status"] == 200 and not r["data"]["fell"], r
    assert f"executed {n_steps}/{n_steps} steps" in b.js("document.getElementById('message').textContent")
    assert srv.bridge.tree.animation is not None  # the executed motion, sent to the viewer as an animation
    assert b.js("strider.nodeExists(['executed', 'feet', '0'])")
    assert b.js("strider.markerColor(['executed', 'feet', '0'])") == SceneStyle().executed
