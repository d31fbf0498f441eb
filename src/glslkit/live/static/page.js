// glslkit watch --serve: the latest frame, its errors and a control for every uniform.
// State arrives by server-sent events; changes go back as JSON POSTs to /command.
"use strict";

const $ = (id) => document.getElementById(id);
// the session's token: written into this page by the server, sent with every API request
const token = (document.querySelector('meta[name="glslkit-token"]') || {}).content || "";
const auth = { "X-Glslkit-Token": token };
const live = { state: null, frames: [], sent: 0 };  // read by the browser tests
window.glslkit = live;

let output = null;         // the output shown
let shown = 0;             // frame id on screen
let loading = false;       // a frame fetch in flight
let wanted = 0;            // the newest frame id announced
let controlsKey = "";
let outputsKey = "";
let dragging = null;       // the control being dragged: its value is not overwritten
let blobUrl = null;

// ---- commands, coalesced: one request in flight per key, the latest value wins
const pending = new Map();
const inflight = new Set();
function send(key, command) {
  pending.set(key, command);
  pump(key);
}
function pump(key) {
  if (inflight.has(key) || !pending.has(key)) return;
  const command = pending.get(key);
  pending.delete(key);
  inflight.add(key);
  live.sent += 1;
  fetch("/command", { method: "POST", headers: { "Content-Type": "application/json", ...auth }, body: JSON.stringify(command) })
    .catch(() => {})
    .finally(() => { inflight.delete(key); pump(key); });
}

// ---- frames: fetch the newest, never more than one at a time
function loadFrame() {
  if (loading || !output || wanted <= shown) return;
  loading = true;
  const id = wanted;
  fetch(`/frame/${encodeURIComponent(output)}.png?id=${id}`, { headers: auth })
    .then((r) => (r.ok ? r.blob() : Promise.reject(r.status)))
    .then((blob) => new Promise((resolve) => {
      const url = URL.createObjectURL(blob);
      const img = $("frame");
      img.onload = () => {
        if (blobUrl) URL.revokeObjectURL(blobUrl);
        blobUrl = url;
        shown = id;
        img.dataset.frame = String(id);
        img.dataset.output = output;
        live.frames.push({ id, shown: performance.timeOrigin + performance.now() });
        if (live.frames.length > 500) live.frames.shift();
        resolve();
      };
      img.onerror = () => resolve();
      img.src = url;
    }))
    .catch(() => {})
    .finally(() => { loading = false; $("empty").hidden = shown > 0; loadFrame(); });
}

// ---- state
function update(s) {
  $("effect").textContent = s.effect;
  if (s.starting) {  // the renderer is still drawing its first frame
    $("message").hidden = false;
    $("message").textContent = s.message;
    return;
  }
  live.state = s;
  document.title = `glslkit · ${s.effect}`;
  // outputs
  const key = s.outputs.join("\n");
  if (key !== outputsKey) {
    outputsKey = key;
    const sel = $("output");
    sel.replaceChildren(...s.outputs.map((o) => new Option(o, o)));
    if (!s.outputs.includes(output)) output = s.outputs[0] || null;
    sel.value = output || "";
  }
  // the frame
  if (s.frame) {
    wanted = Math.max(wanted, s.frame.id);
    if (s.frame.id < shown) { shown = 0; }  // the server restarted
    loadFrame();
    const f = s.frame;
    const gpu = f.gpu_ms === null ? "GPU time n/a (llvmpipe)" : `GPU ${f.gpu_ms.toFixed(3)} ms`;
    const prims = `${f.primitives.toLocaleString("en")} primitive${f.primitives === 1 ? "" : "s"}`;
    const how = (s.shown || {})[output];  // a float or depth output is stretched: say how
    $("stats").textContent = `frame ${f.id} · ${f.width}×${f.height} · ${prims} · ${gpu} · ` +
      `draw + read ${f.render_ms.toFixed(1)} ms · ${s.renderer}` + (how ? ` · ${output}: ${how}` : "");
  }
  // errors over the last good frame
  const err = $("error");
  err.hidden = !s.error;
  err.textContent = s.error ? s.error.text : "";
  const printed = $("printed");
  printed.hidden = s.printed === null || s.printed === undefined;
  printed.textContent = s.printed || "printf: nothing printed for the selection";
  const msg = $("message");
  msg.hidden = !s.message;
  msg.textContent = s.message || "";
  // buttons
  $("play").textContent = s.playing ? "❚❚ pause" : "▶ play";
  $("wireframe").setAttribute("aria-pressed", String(s.wireframe));
  if (document.activeElement !== $("time")) {
    const t = $("time");
    if (s.time > Number(t.max)) t.max = String(Math.ceil(s.time / 10) * 10);
    t.value = String(s.time);
  }
  $("time-value").textContent = `${s.time.toFixed(2)} s`;
  $("save").href = output ? `/frame/${encodeURIComponent(output)}.png?download=1&token=${encodeURIComponent(token)}` : "#";
  $("hint").textContent = {
    orbit: "drag the frame to orbit, wheel to zoom",
    mouse: "drag the frame: the effect's mouse uniform follows",
    none: "",
  }[s.camera.kind];
  $("defaulted").textContent = s.defaulted.length
    ? `no value given for ${s.defaulted.join(", ")}: starting from the values shown (set them with --set)` : "";
  $("files").replaceChildren(...s.files.map((f) => { const li = document.createElement("li"); li.textContent = f; return li; }));
  controls(s.controls);
}

// ---- controls
function controls(list) {
  const key = JSON.stringify(list.map((c) => [c.name, c.kind, c.glsl_type, c.minimum, c.maximum, c.step]));
  if (key !== controlsKey) {
    controlsKey = key;
    $("controls").replaceChildren(...list.map(makeControl));
    if (!list.length) $("controls").textContent = "no editable uniforms";
  }
  for (const c of list) {
    if (dragging === c.name) continue;
    const el = document.querySelector(`.control[data-name="${CSS.escape(c.name)}"]`);
    if (el) el.setValue(c.value);
  }
}

const hex = (v) => Math.round(Math.min(1, Math.max(0, v)) * 255).toString(16).padStart(2, "0");
const fmt = (c, v) => (c.integer ? String(Math.round(v)) : Number(v).toPrecision(4));

function makeControl(c) {
  const box = document.createElement("div");
  box.className = "control";
  box.dataset.name = c.name;
  box.dataset.kind = c.kind;
  const title = document.createElement("div");
  title.innerHTML = `<span class="name"></span><span class="type"></span>`;
  title.firstChild.textContent = c.name;
  title.lastChild.textContent = c.glsl_type + (c.annotated ? "" : "");
  box.append(title);
  const commit = (value) => send(`set:${c.name}`, { op: "set", name: c.name, value });
  if (c.kind === "toggle") {
    const cb = document.createElement("input");
    cb.type = "checkbox";
    cb.addEventListener("change", () => commit(cb.checked));
    box.append(cb);
    box.setValue = (v) => { cb.checked = Boolean(v); };
  } else if (c.kind === "color") {
    const row = document.createElement("div");
    row.className = "row";
    const pick = document.createElement("input");
    pick.type = "color";
    const alpha = document.createElement("input");
    alpha.type = "range"; alpha.min = "0"; alpha.max = "1"; alpha.step = "0.004";
    const value = () => {
      const h = pick.value;
      const rgb = [1, 3, 5].map((i) => parseInt(h.slice(i, i + 2), 16) / 255);
      return c.components === 4 ? [...rgb, Number(alpha.value)] : rgb;
    };
    pick.addEventListener("input", () => commit(value()));
    alpha.addEventListener("input", () => commit(value()));
    row.append(pick);
    if (c.components === 4) row.append(alpha);
    box.append(row);
    box.setValue = (v) => { pick.value = "#" + v.slice(0, 3).map(hex).join(""); if (v.length > 3) alpha.value = String(v[3]); };
  } else {
    const sliders = [];
    const labels = "xyzw";
    for (let i = 0; i < c.components; i++) {
      const row = document.createElement("div");
      row.className = "row";
      const label = document.createElement("label");
      label.textContent = c.components > 1 ? labels[i] : "";
      const r = document.createElement("input");
      r.type = "range";
      r.min = String(c.minimum); r.max = String(c.maximum); r.step = String(c.step);
      r.dataset.component = String(i);
      const out = document.createElement("span");
      out.className = "value";
      r.addEventListener("pointerdown", () => { dragging = c.name; });
      r.addEventListener("pointerup", () => { dragging = null; });
      r.addEventListener("input", () => {
        out.textContent = fmt(c, r.value);
        const vals = sliders.map((s) => (c.integer ? Math.round(Number(s.value)) : Number(s.value)));
        commit(c.components === 1 ? vals[0] : vals);
      });
      sliders.push(r);
      row.append(label, r, out);
      box.append(row);
      r.out = out;
    }
    box.setValue = (v) => {
      const vals = Array.isArray(v) ? v : [v];
      sliders.forEach((s, i) => {
        const x = Number(vals[i] ?? 0);
        if (x > Number(s.max)) s.max = String(x);
        if (x < Number(s.min)) s.min = String(x);
        s.value = String(x);
        s.out.textContent = fmt(c, x);
      });
    };
  }
  box.setValue(c.value);
  return box;
}

// ---- the camera (or the effect's mouse) by dragging the frame
function setupDrag() {
  const img = $("frame");
  let start = null;
  const pixel = (e) => {
    const r = img.getBoundingClientRect();
    const sx = img.naturalWidth / r.width, sy = img.naturalHeight / r.height;
    return [(e.clientX - r.left) * sx, (r.bottom - e.clientY) * sy];  // GL: origin bottom-left
  };
  img.addEventListener("pointerdown", (e) => {
    const s = live.state;
    if (!s) return;
    img.setPointerCapture(e.pointerId);
    img.classList.add("dragging");
    start = { x: e.clientX, y: e.clientY, az: s.camera.azimuth, el: s.camera.elevation, click: pixel(e) };
    if (s.camera.kind === "mouse") send("mouse", { op: "mouse", value: [...start.click, ...start.click] });
  });
  img.addEventListener("pointermove", (e) => {
    if (!start) return;
    const s = live.state;
    if (s.camera.kind === "mouse") {
      send("mouse", { op: "mouse", value: [...pixel(e), ...start.click] });
    } else {
      const az = start.az - (e.clientX - start.x) * 0.4;
      const el = Math.max(-89, Math.min(89, start.el + (e.clientY - start.y) * 0.4));
      send("camera", { op: "camera", azimuth: az, elevation: el });
    }
  });
  const end = (e) => {
    if (!start) return;
    if (live.state.camera.kind === "mouse") {
      send("mouse", { op: "mouse", value: [...pixel(e), -start.click[0], -start.click[1]] });
    }
    start = null;
    img.classList.remove("dragging");
  };
  img.addEventListener("pointerup", end);
  img.addEventListener("pointercancel", end);
  img.addEventListener("wheel", (e) => {
    const s = live.state;
    if (!s || s.camera.kind !== "orbit") return;
    e.preventDefault();
    send("camera", { op: "camera", zoom: s.camera.zoom * Math.exp(e.deltaY * 0.001) });
  }, { passive: false });
}

function setup() {
  $("output").addEventListener("change", (e) => { output = e.target.value; shown = 0; wanted = Math.max(wanted, 1); loadFrame(); });
  $("play").addEventListener("click", () => send("play", { op: "play", value: !live.state?.playing }));
  $("wireframe").addEventListener("click", () => send("wireframe", { op: "wireframe", value: !live.state?.wireframe }));
  $("reset").addEventListener("click", () => send("reset", { op: "reset" }));
  $("time").addEventListener("input", (e) => send("time", { op: "time", value: Number(e.target.value) }));
  document.addEventListener("keydown", (e) => {
    if (e.target instanceof HTMLInputElement || e.target instanceof HTMLSelectElement) return;
    if (e.key === " ") { e.preventDefault(); $("play").click(); }
    else if (e.key === "w") $("wireframe").click();
    else if (e.key === "r") $("reset").click();
    else if (e.key === "s") $("save").click();
  });
  setupDrag();
  const events = new EventSource(`/events?token=${encodeURIComponent(token)}`);
  events.addEventListener("state", (e) => { $("connection").textContent = "live"; update(JSON.parse(e.data)); });
  events.addEventListener("error", () => { $("connection").textContent = "disconnected: is glslkit watch still running?"; });
}

setup();
