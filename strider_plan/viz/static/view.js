// strider-plan view: click footholds on the terrain drawn by meshcat; the server judges them.
// Runs on the same origin as meshcat's websocket (/) and the JSON API (/api/...).
(function () {
  "use strict";
  const THREE = MeshCat.THREE;
  const pane = document.getElementById("meshcat-pane");
  const viewer = new MeshCat.Viewer(pane);
  viewer.connect();
  viewer.connection.addEventListener("close", () => message("lost the connection to the viewer's server (stopped?): reload the page once it runs again", "error"));

  const ui = { side: "auto", yawDeg: 0, mode: "foothold", state: null, last: null, busy: false, responses: 0 };
  const $ = (id) => document.getElementById(id);
  const CLICK_PX = 5; // a press that moves less than this is a click, not a camera drag
  const MIN_DRAG_M = 0.03; // shorter shift-drags keep the slider's yaw

  // ------------------------------------------------------------------ frames
  // meshcat's scene is z-up inside a three.js y-up world: convert through the scene's matrix.
  function toThree(x, y, z) {
    viewer.scene.updateMatrixWorld();
    return new THREE.Vector3(x, y, z).applyMatrix4(viewer.scene.matrixWorld);
  }
  function fromThree(v) {
    viewer.scene.updateMatrixWorld();
    return viewer.scene.worldToLocal(v.clone());
  }
  function setCamera(eye, target) {
    const e = toThree(eye[0], eye[1], eye[2]);
    const t = toThree(target[0], target[1], target[2]);
    // The default camera hangs under a node that undoes the scene's rotation: its local frame is three.js world.
    viewer.camera.position.copy(e);
    viewer.controls.target.copy(t);
    viewer.controls.update();
    viewer.set_dirty();
  }
  function worldToScreen(x, y, z) {
    viewer.camera.updateMatrixWorld();
    const v = toThree(x, y, z).project(viewer.camera);
    const r = viewer.renderer.domElement.getBoundingClientRect();
    return { x: r.left + ((v.x + 1) / 2) * r.width, y: r.top + ((1 - v.y) / 2) * r.height };
  }

  // ------------------------------------------------------------------ scene
  function terrainNode() {
    return viewer.scene_tree.find(["meshcat", "strider", "terrain"]);
  }
  function terrainReady() {
    const o = terrainNode().children["<object>"];
    return !!(o && o.object && o.object.isMesh);
  }
  function pick(clientX, clientY) {
    if (!terrainReady()) return null;
    const r = viewer.renderer.domElement.getBoundingClientRect();
    const ndc = new THREE.Vector2(((clientX - r.left) / r.width) * 2 - 1, -((clientY - r.top) / r.height) * 2 + 1);
    viewer.camera.updateMatrixWorld();
    const rc = new THREE.Raycaster();
    rc.setFromCamera(ndc, viewer.camera);
    const hits = rc.intersectObject(terrainNode().object, true);
    return hits.length ? fromThree(hits[0].point) : null;
  }
  function markerColor(path) {
    const n = viewer.scene_tree.find(["meshcat", "strider"].concat(path, ["<object>"]));
    return n.object && n.object.material ? n.object.material.color.getHex() : null;
  }
  function nodeExists(path) {
    let n = viewer.scene_tree.find(["meshcat", "strider"]);
    for (const p of path) {
      if (!(p in n.children)) return false;
      n = n.children[p];
    }
    return true;
  }

  // ------------------------------------------------------------------ API
  async function api(action, body) {
    const opts = body === undefined ? { method: "GET" }
      : { method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify(body) };
    const r = await fetch("/api/" + action, opts);
    let data;
    try { data = await r.json(); } catch (e) { data = { error: "HTTP " + r.status + " without a JSON body" }; }
    return { status: r.status, ok: r.ok, data: data };
  }
  function message(text, kind) {
    $("message").textContent = text || "";
    $("message").dataset.kind = kind || "info";
  }
  const REASON_LABEL = { c1: "C1", c2: "C2", c3: "C3", off_map: "off map", reach: "reach", crossing: "legs crossing", swing_collision: "swing collision" };
  const label = (r) => REASON_LABEL[r] || r;
  const fmt = (v, d) => (v === null || v === undefined ? "–" : Number(v).toFixed(d === undefined ? 3 : d));

  function showVerdict(v) {
    const box = $("verdict");
    box.dataset.state = v.accepted ? "accepted" : "rejected";
    const flags = `C1 ${v.c1 ? "✓" : "✗"}  C2 ${v.c2 ? "✓" : "✗"}  C3 ${v.c3 ? "✓" : "✗"}`;
    let text = v.accepted ? `${v.side} foothold #${v.index + 1} accepted` : `${v.side} foothold rejected: ${v.reasons.map(label).join(", ")}`;
    text += `\nat (${fmt(v.x)}, ${fmt(v.y)}) z=${fmt(v.z)} yaw=${fmt(v.yaw * 180 / Math.PI, 0)}°   ${flags}`;
    if (v.stance_relative) {
      const s = v.stance_relative;
      text += `\nstance-relative x=${fmt(s.x)} y=${fmt(s.y)} z=${fmt(s.z)} ψ=${fmt(s.yaw * 180 / Math.PI, 0)}°`;
    }
    if (v.swing) text += `\nswing apex ${fmt(v.swing.clearance)} m${v.swing.collision ? " (capped: the terrain needs more)" : ""}`;
    if (!v.accepted && v.details.length) text += "\n" + v.details.join("\n");
    if (v.ik) text += `\nIK posture (ghost): ${v.ik.feasible ? "feasible" : "infeasible: " + v.ik.reasons.join("; ")}, pelvis ${fmt(v.ik.height, 2)} m`;
    box.textContent = text;
  }
  function showSequence(steps) {
    const ol = $("sequence");
    ol.innerHTML = "";
    for (const s of steps) {
      const li = document.createElement("li");
      li.textContent = `${s.side.padEnd(5)} (${fmt(s.x, 2)}, ${fmt(s.y, 2)}, ${fmt(s.z, 2)}) ψ ${fmt(s.yaw * 180 / Math.PI, 0)}°`;
      ol.appendChild(li);
    }
  }
  function showNextSide(next) {
    $("next-side").textContent = ui.side === "auto" ? `next: ${next}` : "";
  }
  async function refresh() {
    const r = await api("state");
    if (!r.ok) { message(r.data.error, "error"); return; }
    ui.state = r.data;
    $("scenario").textContent = r.data.scenario;
    showSequence(r.data.steps);
    showNextSide(r.data.next_side);
    return r.data;
  }

  async function post(action, body) {
    ui.busy = true;
    try {
      const r = await api(action, body);
      ui.responses += 1;
      ui.lastResponse = r;
      return r;
    } finally {
      ui.busy = false;
    }
  }

  async function placeFoothold(p, yaw) {
    const body = { x: p.x, y: p.y, yaw: yaw, side: ui.side };
    const r = await post("foothold", body);
    if (!r.ok) { message(r.data.error, "error"); return r; }
    ui.last = r.data;
    showVerdict(r.data);
    if (r.data.accepted) $("adopt").disabled = true;
    if (ui.side !== "auto") setSide("auto"); // a picked side holds for one click
    await refresh();
    return r;
  }

  async function planTo(p, yaw) {
    message("planning …");
    const r = await post("plan", { x: p.x, y: p.y, yaw: yaw });
    setMode("foothold");
    if (!r.ok) { message(r.data.error, "error"); return r; }
    const d = r.data;
    message(`plan to (${fmt(p.x, 2)}, ${fmt(p.y, 2)}): ${d.status}, ${d.steps.length} steps in ${fmt(d.planning_time_s, 2)} s` +
      (d.message ? `\n${d.message}` : ""), d.status === "solved" ? "info" : "error");
    ui.plan = d;
    $("adopt").disabled = d.status !== "solved";
    return r;
  }

  // ------------------------------------------------------------------ controls
  function setSide(side) {
    ui.side = side;
    for (const b of document.querySelectorAll("button.side")) b.classList.toggle("on", b.dataset.side === side);
    if (ui.state) showNextSide(ui.state.next_side);
  }
  function setYaw(deg) {
    ui.yawDeg = Math.max(-90, Math.min(90, deg));
    $("yaw").value = ui.yawDeg;
    $("yaw-value").textContent = `${ui.yawDeg}°`;
  }
  function setMode(mode) {
    ui.mode = mode;
    $("plan").classList.toggle("on", mode === "goal");
    if (mode === "goal") message("click the goal for the planner (Esc cancels)");
  }
  async function simple(action) {
    if (action === "execute") message("executing in MuJoCo …");
    const r = await post(action, {});
    if (!r.ok) { message(r.data.error, "error"); return r; }
    if (action === "save") message(`saved ${r.data.steps} steps to ${r.data.path}`);
    else if (action === "undo") message(r.data.removed ? "removed the last step" : "nothing to undo");
    else if (action === "clear") message(`cleared ${r.data.removed} steps`);
    else if (action === "execute") message(`${r.data.summary}\ngreen: commanded, purple: measured touchdowns; replay: Open Controls → Animations → play`);
    else if (action === "adopt") message(`added ${r.data.added} planned steps to the sequence`);
    if (action !== "save") $("adopt").disabled = true;
    $("verdict").dataset.state = "none";
    await refresh();
    return r;
  }

  for (const b of document.querySelectorAll("button.side")) b.addEventListener("click", () => setSide(b.dataset.side));
  $("yaw").addEventListener("input", (e) => setYaw(Number(e.target.value)));
  $("undo").addEventListener("click", () => simple("undo"));
  $("clear").addEventListener("click", () => simple("clear"));
  $("save").addEventListener("click", () => simple("save"));
  $("execute").addEventListener("click", () => simple("execute"));
  $("adopt").addEventListener("click", () => simple("adopt"));
  $("plan").addEventListener("click", () => setMode(ui.mode === "goal" ? "foothold" : "goal"));
  document.addEventListener("keydown", (e) => {
    const k = e.key.toLowerCase();
    if ((e.ctrlKey || e.metaKey) && k === "z") { simple("undo"); e.preventDefault(); return; }
    if (e.ctrlKey || e.metaKey || e.altKey) return;
    if (k === "l") setSide("left");
    else if (k === "r") setSide("right");
    else if (k === "a") setSide("auto");
    else if (k === "q") setYaw(ui.yawDeg + 5);
    else if (k === "e") setYaw(ui.yawDeg - 5);
    else if (k === "u") simple("undo");
    else if (k === "c") simple("clear");
    else if (k === "p") setMode("goal");
    else if (k === "escape") { setMode("foothold"); message(""); }
  });

  // Click = press and release within CLICK_PX; shift+drag sets the yaw along the drag.
  const canvas = viewer.renderer.domElement;
  let press = null;
  canvas.addEventListener("pointerdown", (e) => {
    if (e.button !== 0) return;
    press = { x: e.clientX, y: e.clientY, shift: e.shiftKey, world: e.shiftKey ? pick(e.clientX, e.clientY) : null };
    if (e.shiftKey) viewer.controls.enabled = false;
  });
  window.addEventListener("pointerup", (e) => {
    if (press === null || e.button !== 0) return;
    const p0 = press;
    press = null;
    viewer.controls.enabled = true;
    let yaw = (ui.yawDeg * Math.PI) / 180;
    let target;
    if (p0.shift) {
      const end = pick(e.clientX, e.clientY);
      if (p0.world === null) return;
      target = p0.world;
      if (end !== null && Math.hypot(end.x - target.x, end.y - target.y) >= MIN_DRAG_M) {
        yaw = Math.atan2(end.y - target.y, end.x - target.x);
        setYaw(Math.round((yaw * 180) / Math.PI));
      }
    } else {
      if (Math.hypot(e.clientX - p0.x, e.clientY - p0.y) > CLICK_PX) return; // a camera drag
      target = pick(e.clientX, e.clientY);
      if (target === null) return;
    }
    if (ui.mode === "goal") planTo(target, yaw);
    else placeFoothold(target, yaw);
  });

  // ------------------------------------------------------------------ start
  async function start() {
    const s = await refresh();
    if (!s) return;
    const [x0, y0, x1, y1] = s.extent;
    const [sx, sy] = s.start;
    // Look across the start toward +x, the scene right of the panel.
    const tx = Math.min(x1, sx + 1.5), ty = sy;
    setCamera([tx - 0.9, ty - 3.0, 2.2], [tx, ty + 0.2, 0.15]);
    const missing = Object.values(s.capabilities).filter((c) => !c.available).map((c) => c.message);
    if (missing.length) message(missing.join("\n"), "info");
    ui.started = true;
  }
  start();

  // Hooks for people debugging in the console and for the browser test.
  window.strider = {
    viewer, ui, api, pick, worldToScreen, setCamera, terrainReady, markerColor, nodeExists, refresh,
    ready: () => !!ui.started && terrainReady() && !ui.busy,
  };
})();
