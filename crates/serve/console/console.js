// The TacStyle console: prompts go to the server over a websocket (JSON text frames), which
// decides a style, rolls the policy out in its simulator and streams every frame back. Nothing is
// fetched from anywhere else.
"use strict";

const state = { hello: null, turns: [], playing: null };
window.tacstyle = state;

const $ = (id) => document.getElementById(id);
const status = (text, error) => {
  const s = $("status");
  s.textContent = text;
  s.classList.toggle("error", !!error);
};

const COLORS = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"];

function canvas(id) {
  const c = $(id);
  const g = c.getContext("2d");
  g.clearRect(0, 0, c.width, c.height);
  g.font = "11px system-ui, sans-serif";
  return [c, g];
}

// Maps [lo, hi] onto [a, b] (a degenerate range maps to the middle).
function scale(lo, hi, a, b) {
  const span = hi - lo || 1;
  return (v) => a + ((v - lo) / span) * (b - a);
}

function extent(values, pad) {
  let lo = Math.min(...values), hi = Math.max(...values);
  if (!isFinite(lo) || !isFinite(hi)) { lo = 0; hi = 1; }
  if (hi - lo < 1e-9) { lo -= 0.5; hi += 0.5; }
  const p = (hi - lo) * (pad || 0.05);
  return [lo - p, hi + p];
}


// The named axes of a latent over several styles (empty for one style).
const axes = () => (state.hello && state.hello.axes) || [];
// A turn's z: a number (one style) or one value per axis.
const zOf = (d) => {
  if (!d) return null;
  if (typeof d.z === "number") return d.z;
  if (Array.isArray(d.axes)) return d.axes.map((a) => a.z);
  return null;
};

// Dots for the turns at canvas positions xs (null: none) on the line at height y; turns that land
// on the same pixel share one label ("1, 2").
function drawTurnDots(g, xs, y) {
  const labels = new Map();
  xs.forEach((x, i) => {
    if (x == null) return;
    g.fillStyle = COLORS[i % COLORS.length];
    g.beginPath(); g.arc(x, y, 6, 0, 2 * Math.PI); g.fill();
    const key = Math.round(x / 4);
    if (!labels.has(key)) labels.set(key, { x, turns: [] });
    labels.get(key).turns.push(i + 1);
  });
  g.fillStyle = "#222";
  for (const { x, turns } of labels.values()) {
    const text = turns.join(", ");
    g.fillText(text, x - g.measureText(text).width / 2, y - 10);
  }
}

// The table top at canvas height y, and what lies below it.
function drawTable(c, g, y) {
  g.fillStyle = "#c9b79c";
  g.fillRect(0, y, c.width, c.height - y);
  g.fillStyle = "#555";
  g.fillText("table", 6, y + 14);
}

// The scene from the side, to scale: across the task's side axis (wiping: x, along the sweep;
// folding: y, robot to partner) against height. The table, the arm from its base to the grasp
// (joints as dots), the cloth's edges (red where it touches: the pad or taxels feel a force), the
// partner's hand, and the grasp path so far.
function drawScene(frames) {
  const [c, g] = canvas("side");
  c.dataset.arm = "0"; c.dataset.cloth = "0"; c.dataset.partners = "0"; c.dataset.frames = "0";
  if (!frames.length) return;
  const a = state.hello.side_axis || 0, axisName = a === 1 ? "y" : "x";
  const last = frames[frames.length - 1];
  const arm = last.arm || [], cloth = last.cloth || [], partners = last.partners || [];
  const edges = state.hello.cloth_edges || [];
  const table = state.hello.table_top;
  // The title names what the scene has: a table where the task has one (wipe), a partner's hand
  // where one holds the cloth (fold).
  const title = document.getElementById("side-title");
  const shown = ["arm", "cloth"].concat(table != null ? ["table"] : [], partners.length ? ["partner's hand"] : []);
  if (title) title.textContent = `The scene from the side (${shown.join(", ")}; to scale)`;
  // Extents over what is drawn in the first and the latest frame, one scale for both axes.
  const pts = [frames[0], last].flatMap((f) => [f.grasp].concat(f.arm || [], f.cloth || [], f.partners || []));
  const hs = pts.map((p) => p[a]), vs = pts.map((p) => p[2]).concat(table != null ? [table] : []);
  let [h0, h1] = extent(hs, 0.08), [v0, v1] = extent(vs, 0.08);
  const left = 40, right = c.width - 10, top = 10, bottom = c.height - 25;
  const mpp = Math.max((h1 - h0) / (right - left), (v1 - v0) / (bottom - top));
  const hc = (h0 + h1) / 2, vc = (v0 + v1) / 2, xc = (left + right) / 2, yc = (top + bottom) / 2;
  const H = (h) => xc + (h - hc) / mpp, V = (v) => yc - (v - vc) / mpp;
  if (table != null) drawTable(c, g, V(table));
  // Grasp path so far.
  g.lineWidth = 1;
  g.strokeStyle = "#9ab";
  g.beginPath();
  frames.forEach((f, i) => { if (i === 0) g.moveTo(H(f.grasp[a]), V(f.grasp[2])); else g.lineTo(H(f.grasp[a]), V(f.grasp[2])); });
  g.stroke();
  // Cloth.
  // Contact with the table shows on the wiping cloth; the folding cloth is always gripped.
  const touching = table != null && last.normal > 0.02;
  g.strokeStyle = touching ? "#d62728" : "#6a8d73";
  g.lineWidth = 1;
  g.beginPath();
  for (const [i, j] of edges) {
    if (!cloth[i] || !cloth[j]) continue;
    g.moveTo(H(cloth[i][a]), V(cloth[i][2]));
    g.lineTo(H(cloth[j][a]), V(cloth[j][2]));
  }
  g.stroke();
  g.fillStyle = g.strokeStyle;
  for (const p of cloth) g.fillRect(H(p[a]) - 1, V(p[2]) - 1, 2, 2);
  // Arm.
  g.strokeStyle = "#3d4b55";
  g.lineWidth = 5;
  g.lineCap = "round";
  g.beginPath();
  arm.forEach((p, i) => { if (i === 0) g.moveTo(H(p[a]), V(p[2])); else g.lineTo(H(p[a]), V(p[2])); });
  g.stroke();
  g.lineCap = "butt";
  g.fillStyle = "#f2a541";
  for (const p of arm.slice(0, -1)) { g.beginPath(); g.arc(H(p[a]), V(p[2]), 3.5, 0, 2 * Math.PI); g.fill(); }
  // The grasp and the partner's hand.
  g.fillStyle = "#222";
  g.beginPath();
  g.arc(H(last.grasp[a]), V(last.grasp[2]), 5, 0, 2 * Math.PI);
  g.fill();
  g.fillStyle = "#7b2cbf";
  for (const p of partners) {
    g.beginPath(); g.arc(H(p[a]), V(p[2]), 6, 0, 2 * Math.PI); g.fill();
    g.fillText("partner", H(p[a]) + 8, V(p[2]) - 6);
  }
  g.fillStyle = "#222";
  g.fillText(`side view along ${axisName}, to scale; grasp ${axisName} ${last.grasp[a].toFixed(3)} m, z ${last.grasp[2].toFixed(3)} m; ${table != null ? (touching ? "cloth on the table (red)" : "cloth off the table") : "purple: the partner's hand"}`, 40, c.height - 6);
  c.dataset.arm = String(arm.length); c.dataset.cloth = String(cloth.length); c.dataset.partners = String(partners.length);
  c.dataset.frames = String(frames.length);
}

// Close-up of the grasp path: the side axis against height, the table for the wiping task; red
// where the pad or the taxels feel a force.
function drawPath(frames) {
  const [c, g] = canvas("path");
  if (!frames.length) return;
  const a = state.hello.side_axis || 0;
  const xs = frames.map((f) => f.grasp[a]), zs = frames.map((f) => f.grasp[2]);
  const table = state.hello.table_top;
  const [x0, x1] = extent(xs, 0.1);
  const [z0, z1] = extent(table != null ? zs.concat([table]) : zs, 0.1);
  const X = scale(x0, x1, 40, c.width - 10), Z = scale(z0, z1, c.height - 25, 10);
  if (table != null) drawTable(c, g, Z(table));
  g.lineWidth = 2;
  for (let i = 1; i < frames.length; i++) {
    const touching = frames[i].normal > 0.02;
    g.strokeStyle = touching ? "#d62728" : "#1f77b4";
    g.beginPath();
    g.moveTo(X(xs[i - 1]), Z(zs[i - 1]));
    g.lineTo(X(xs[i]), Z(zs[i]));
    g.stroke();
  }
  const last = frames[frames.length - 1];
  g.fillStyle = "#222";
  g.beginPath();
  g.arc(X(last.grasp[a]), Z(last.grasp[2]), 5, 0, 2 * Math.PI);
  g.fill();
  const n = a === 1 ? "y" : "x";
  g.fillText(`grasp ${n} ${last.grasp[a].toFixed(3)} m, z ${last.grasp[2].toFixed(3)} m (blue: free, red: touching)`, 40, c.height - 6);
}

// Touch over time: a line per channel, or a grid of taxels as a heat map (one row per taxel).
function drawTactile(frames) {
  const [c, g] = canvas("tactile");
  c.dataset.points = "0";
  if (!frames.length) return;
  const names = state.hello.tactile_names || [];
  const dims = frames[0].tactile.length;
  let points = 0;
  if (state.hello.tactile_grid) {
    const all = frames.flatMap((f) => f.tactile);
    const [lo, hi] = extent(all, 0);
    const w = (c.width - 40) / frames.length, h = (c.height - 30) / dims;
    frames.forEach((f, t) => f.tactile.forEach((v, k) => {
      const a = Math.max(0, Math.min(1, (v - lo) / (hi - lo || 1)));
      g.fillStyle = `rgb(${Math.round(255 * a)}, ${Math.round(80 + 100 * (1 - a))}, ${Math.round(255 * (1 - a))})`;
      g.fillRect(40 + t * w, 10 + k * h, Math.ceil(w), Math.ceil(h));
      points++;
    }));
    g.fillStyle = "#222";
    g.fillText(`${dims} taxels × ${frames.length} frames, ${lo.toFixed(2)}…${hi.toFixed(2)} N`, 40, c.height - 6);
  } else {
    const all = frames.flatMap((f) => f.tactile);
    const [lo, hi] = extent(all, 0.1);
    const T = scale(0, Math.max(1, frames.length - 1), 40, c.width - 10), V = scale(lo, hi, c.height - 25, 10);
    for (let k = 0; k < dims; k++) {
      g.strokeStyle = COLORS[k % COLORS.length];
      g.lineWidth = 1.5;
      g.beginPath();
      frames.forEach((f, t) => {
        const p = [T(t), V(f.tactile[k])];
        if (t === 0) g.moveTo(...p); else g.lineTo(...p);
        points++;
      });
      g.stroke();
      g.fillStyle = COLORS[k % COLORS.length];
      g.fillText(names[k] || `channel ${k}`, 44 + k * 120, 20);
    }
    g.fillStyle = "#222";
    g.fillText(`${lo.toFixed(2)} … ${hi.toFixed(2)} N over ${frames.length} frames`, 40, c.height - 6);
  }
  c.dataset.points = String(points);
}

// The z of every turn on the [z_min, z_max] axis with the labels of its two ends.
function drawAxis() {
  const [c, g] = canvas("axis");
  const h = state.hello;
  if (!h) return;
  if (h.conditioning === "text") {
    g.fillStyle = "#222";
    g.fillText("A text-conditioned baseline: each prompt's own embedding is the policy's input;", 20, c.height / 2 - 8);
    g.fillText("there is no latent axis for a reasoner to move along.", 20, c.height / 2 + 10);
    return;
  }
  if (axes().length) { drawAxes(c, g); return; }
  const X = scale(h.z_min, h.z_max, 30, c.width - 30);
  const y = c.height / 2;
  g.strokeStyle = "#444";
  g.lineWidth = 2;
  g.beginPath(); g.moveTo(X(h.z_min), y); g.lineTo(X(h.z_max), y); g.stroke();
  g.fillStyle = "#222";
  g.fillText(`z_min ${h.z_min.toFixed(3)}: ${h.label_min}`, 10, y + 40);
  const right = `z_max ${h.z_max.toFixed(3)}: ${h.label_max}`;
  g.fillText(right, c.width - 10 - g.measureText(right).width, y - 30);
  drawTurnDots(g, state.turns.map((t) => (t.decision && typeof t.decision.z === "number" ? X(t.decision.z) : null)), y);
}

// Several named axes: one line per axis, each with its range, its end labels and every turn's z
// on it.
function drawAxes(c, g) {
  const list = axes();
  const band = (c.height - 10) / list.length;
  list.forEach((ax, k) => {
    const X = scale(ax.z_min, ax.z_max, 30, c.width - 30);
    const y = 10 + band * k + band / 2;
    g.strokeStyle = "#444";
    g.lineWidth = 2;
    g.beginPath(); g.moveTo(X(ax.z_min), y); g.lineTo(X(ax.z_max), y); g.stroke();
    g.fillStyle = "#222";
    g.fillText(`${ax.name}${ax.calibrated ? " (calibrated)" : ""}`, 10, y - band / 2 + 14);
    g.fillText(`${ax.z_min.toFixed(3)}: ${ax.label_min}`, 10, y + 24);
    const right = `${ax.z_max.toFixed(3)}: ${ax.label_max}`;
    g.fillText(right, c.width - 10 - g.measureText(right).width, y + 24);
    drawTurnDots(g, state.turns.map((t) => {
      const z = zOf(t.decision);
      return Array.isArray(z) && typeof z[k] === "number" ? X(z[k]) : null;
    }), y);
  });
}

// Two named axes: each turn's achieved styles as a point of the plane (first axis across, second
// up), the demonstrated ranges dashed; more axes: each axis's achieved style as a fraction of its
// demonstrated range, one line per axis, in turn order.
function drawPlane(c, g) {
  const list = axes();
  const done = state.turns.map((t, i) => [i, t.done && t.done.achieved_axes]).filter((p) => Array.isArray(p[1]));
  c.dataset.points = String(done.length);
  if (!done.length) return;
  if (list.length === 2) {
    const value = (k) => done.map((p) => p[1][k]).filter((v) => v != null).concat(list[k].style_range || []);
    const [x0, x1] = extent(value(0), 0.1), [y0, y1] = extent(value(1), 0.1);
    const X = scale(x0, x1, 50, c.width - 20), Y = scale(y0, y1, c.height - 35, 15);
    const r0 = list[0].style_range, r1 = list[1].style_range;
    if (r0 && r1) {
      g.strokeStyle = "#bbb";
      g.setLineDash([4, 4]);
      g.strokeRect(X(r0[0]), Y(r1[1]), X(r0[1]) - X(r0[0]), Y(r1[0]) - Y(r1[1]));
      g.setLineDash([]);
    }
    const pts = done.filter((p) => p[1][0] != null && p[1][1] != null);
    g.strokeStyle = "#555";
    g.beginPath();
    pts.forEach(([, v], k) => { if (k === 0) g.moveTo(X(v[0]), Y(v[1])); else g.lineTo(X(v[0]), Y(v[1])); });
    g.stroke();
    pts.forEach(([i, v]) => {
      g.fillStyle = COLORS[i % COLORS.length];
      g.beginPath(); g.arc(X(v[0]), Y(v[1]), 5, 0, 2 * Math.PI); g.fill();
      g.fillStyle = "#222";
      g.fillText(String(i + 1), X(v[0]) + 7, Y(v[1]) - 6);
    });
    g.fillStyle = "#222";
    g.fillText(`across: ${list[0].name} (${list[0].unit}), up: ${list[1].name} (${list[1].unit}); dashed: the demonstrated ranges`, 40, c.height - 8);
    g.save();
    g.translate(12, c.height / 2);
    g.rotate(-Math.PI / 2);
    g.fillText(`${list[1].name} ${y0.toFixed(3)} … ${y1.toFixed(3)}`, -60, 0);
    g.restore();
    g.fillText(`${list[0].name} ${x0.toFixed(3)} … ${x1.toFixed(3)}`, 50, c.height - 22);
    return;
  }
  const T = scale(0, Math.max(1, state.turns.length - 1), 40, c.width - 20), V = scale(-0.1, 1.1, c.height - 30, 15);
  list.forEach((ax, k) => {
    const r = ax.style_range || [0, 1];
    const f = (v) => (v - r[0]) / (r[1] - r[0] || 1);
    g.strokeStyle = COLORS[k % COLORS.length];
    g.beginPath();
    done.filter((p) => p[1][k] != null).forEach(([i, v], n) => { if (n === 0) g.moveTo(T(i), V(f(v[k]))); else g.lineTo(T(i), V(f(v[k]))); });
    g.stroke();
    g.fillStyle = COLORS[k % COLORS.length];
    g.fillText(ax.name, 44 + k * 100, 12);
  });
  g.fillStyle = "#222";
  g.fillText("each axis as a fraction of its demonstrated range", 40, c.height - 8);
}

// The style each turn achieved, in the task's unit, in turn order.
function drawStyles() {
  const [c, g] = canvas("styles");
  if (axes().length) { drawPlane(c, g); return; }
  const done = state.turns.map((t, i) => [i, t.done && t.done.achieved_style]).filter((p) => p[1] != null);
  if (!done.length) return;
  // The demonstrated range is always in view, so that small differences look small.
  const [lo, hi] = extent(done.map((p) => p[1]).concat(state.hello.style_range || []), 0.1);
  const T = scale(0, Math.max(1, state.turns.length - 1), 40, c.width - 20), V = scale(lo, hi, c.height - 30, 15);
  g.strokeStyle = "#555";
  g.beginPath();
  done.forEach(([i, v], k) => { if (k === 0) g.moveTo(T(i), V(v)); else g.lineTo(T(i), V(v)); });
  g.stroke();
  done.forEach(([i, v]) => {
    g.fillStyle = COLORS[i % COLORS.length];
    g.beginPath(); g.arc(T(i), V(v), 5, 0, 2 * Math.PI); g.fill();
    g.fillStyle = "#222";
    const label = `${i + 1}: ${v.toFixed(4)}`;
    const w = g.measureText(label).width;
    g.fillText(label, T(i) + 7 + w > c.width ? T(i) - 7 - w : T(i) + 7, V(v) - 6);
  });
  const r = state.hello.style_range;
  if (r) {
    g.strokeStyle = "#bbb";
    g.setLineDash([4, 4]);
    for (const v of r) { g.beginPath(); g.moveTo(30, V(v)); g.lineTo(c.width - 10, V(v)); g.stroke(); }
    g.setLineDash([]);
  }
  g.fillText(`${state.hello.style_unit}; dashed: the demonstrated range`, 40, c.height - 8);
}

function renderTurns() {
  const list = $("turns");
  list.textContent = "";
  state.turns.forEach((t, i) => {
    const li = document.createElement("li");
    li.className = "turn";
    li.dataset.turn = String(i + 1);
    const p = document.createElement("div");
    p.className = "p";
    p.textContent = `${i + 1}. ${t.prompt}`;
    li.appendChild(p);
    if (t.decision) {
      const z = zOf(t.decision);
      const hasZ = z != null;
      // Several axes: z and each axis's kind, comma-separated in z's order.
      const kinds = Array.isArray(t.decision.axes) ? t.decision.axes.map((a) => a.kind) : [t.decision.kind];
      if (hasZ) li.dataset.z = Array.isArray(z) ? z.join(",") : String(z);
      li.dataset.kind = kinds.join(",");
      const d = document.createElement("div");
      const kind = document.createElement("span");
      kind.className = "kind";
      kind.textContent = Array.isArray(z) ? axes().map((a, k) => `${a.name}: ${kinds[k]}`).join(", ") : kinds[0];
      d.appendChild(kind);
      const zText = !hasZ ? "" : Array.isArray(z) ? ` z = (${z.map((v) => v.toFixed(4)).join(", ")}) —` : ` z = ${z.toFixed(4)} —`;
      d.appendChild(document.createTextNode(`${zText} ${t.decision.explanation}`));
      li.appendChild(d);
      const err = t.decision.error || (Array.isArray(t.decision.axes) && t.decision.axes.map((a) => a.error).find((e) => e));
      if (err) {
        const e = document.createElement("div");
        e.className = "err";
        e.textContent = err;
        li.appendChild(e);
      }
    }
    const a = document.createElement("div");
    if (t.done) {
      li.dataset.achieved = String(t.done.achieved_style);
      li.dataset.done = "1";
      const v = t.done.achieved_style;
      const per = t.done.achieved_axes;
      const what = Array.isArray(per)
        ? axes().map((ax, k) => `${ax.name} ${per[k] == null ? "not measured" : per[k].toFixed(4) + " " + ax.unit}`).join(", ")
        : v == null ? "no sweep" : v.toFixed(4) + " " + state.hello.style_unit;
      if (Array.isArray(per)) li.dataset.achievedAxes = per.map((x) => (x == null ? "null" : String(x))).join(",");
      a.textContent = `achieved ${what}, touch ${t.done.tactile_summary.toFixed(3)} N, ${t.done.steps} steps`;
    } else if (t.error) {
      a.className = "err";
      a.textContent = t.error;
    } else {
      a.textContent = `rolling out… ${t.frames.length} frames`;
    }
    li.appendChild(a);
    list.appendChild(li);
  });
}

function render(frames) {
  renderTurns();
  drawAxis();
  drawStyles();
  if (frames) { drawScene(frames); drawPath(frames); drawTactile(frames); }
}

// Plays a rollout's frames back at the control rate.
function play(turn) {
  if (state.playing) clearInterval(state.playing);
  const fps = (state.hello && state.hello.fps) || 20;
  let n = 1;
  state.playing = setInterval(() => {
    drawScene(turn.frames.slice(0, n));
    drawPath(turn.frames.slice(0, n));
    drawTactile(turn.frames.slice(0, n));
    if (n >= turn.frames.length) { clearInterval(state.playing); state.playing = null; }
    n++;
  }, 1000 / fps);
}

function sessionLines() {
  return state.turns.filter((t) => t.done).map((t, i) => JSON.stringify({
    turn: i, prompt: t.prompt, z_before: t.z_before, decision: t.decision, seed: t.done.seed,
    achieved_style: t.done.achieved_style, style_unit: state.hello.style_unit,
    ...(Array.isArray(t.done.achieved_axes) ? { achieved_axes: Object.fromEntries(axes().map((a, k) => [a.name, t.done.achieved_axes[k]])) } : {}),
    mean_tactile_normal: t.done.tactile_summary, reasoner: state.hello.reasoner,
    ...(Array.isArray(t.log) ? { turns: t.log } : {}),
  })).join("\n") + "\n";
}

const url = `${location.protocol === "https:" ? "wss" : "ws"}://${location.host}/console${location.search}`;
const ws = new WebSocket(url);
ws.onopen = () => status("connected, waiting for the policy…");
ws.onclose = () => { status("disconnected from the server", true); $("send").disabled = true; $("prompt").disabled = true; };
ws.onerror = () => status("cannot reach the server", true);
ws.onmessage = (event) => {
  let m;
  try { m = JSON.parse(event.data); } catch (e) { status(`the server sent something unreadable: ${e}`, true); return; }
  const turn = state.turns[state.turns.length - 1];
  switch (m.type) {
    case "hello":
      state.hello = m;
      $("task").textContent = `— ${m.task} (${m.checkpoint})`;
      status(m.conditioning === "text"
        ? `ready: text-conditioned baseline, ${m.reasoner}`
        : Array.isArray(m.axes) && m.axes.length
          ? `ready: ${m.axes.length} style axes (${m.axes.map((a) => a.name).join(", ")}), reasoner ${m.reasoner}`
          : `ready: z in [${m.z_min.toFixed(3)}, ${m.z_max.toFixed(3)}], reasoner ${m.reasoner}`);
      $("status").dataset.ready = "1";
      // An example in the task's own words.
      $("prompt").placeholder = Array.isArray(m.axes) && m.axes.length > 1
        ? (m.task === "wipe" ? "e.g. press firmly but move slowly, then: a bit faster" : "e.g. medium on both, then: a bit more")
        : ({ wipe: "e.g. wipe firmly, then: a bit more gently than before",
             fold: "e.g. fold it loosely, then: a bit tighter" })[m.task] || "e.g. the lightest style, then: a bit more";
      $("send").disabled = false;
      $("prompt").disabled = false;
      render();
      break;
    case "decision":
      if (turn) { turn.decision = m.decision; turn.z_before = m.z_before; turn.log = m.turns; }
      render();
      break;
    case "frame":
      if (turn) { turn.frames.push(m); if (turn.frames.length % 5 === 0) render(turn.frames); }
      break;
    case "done":
      if (turn) { turn.done = m; }
      $("send").disabled = false;
      render(turn ? turn.frames : null);
      if (turn) play(turn);
      break;
    case "reset":
      state.turns = [];
      render([]);
      status("conversation reset");
      break;
    case "error":
      if (turn && !turn.done) { turn.error = m.message; }
      $("send").disabled = false;
      status(`error: ${m.message}`, true);
      render();
      break;
    default:
      break;
  }
};

$("ask").addEventListener("submit", (e) => {
  e.preventDefault();
  const prompt = $("prompt").value.trim();
  if (!prompt || ws.readyState !== WebSocket.OPEN) return;
  state.turns.push({ prompt, decision: null, frames: [], done: null });
  $("prompt").value = "";
  $("send").disabled = true;
  render();
  ws.send(JSON.stringify({ prompt }));
});
$("reset").addEventListener("click", () => { if (ws.readyState === WebSocket.OPEN) ws.send(JSON.stringify({ reset: true })); });
$("replay").addEventListener("click", () => {
  const last = [...state.turns].reverse().find((t) => t.done);
  if (last) play(last);
});
$("download").addEventListener("click", () => {
  const blob = new Blob([sessionLines()], { type: "application/jsonl" });
  const a = document.createElement("a");
  a.href = URL.createObjectURL(blob);
  a.download = "tacstyle-session.jsonl";
  a.click();
  // Revoked once the browser has started the download, not before.
  setTimeout(() => URL.revokeObjectURL(a.href), 10000);
});
