// coopnav replay viewer: draws a recorded run (served by `deploy/fleet view DIR`) on a canvas.
// Data: /api/replay.json (config, summary, decimated trace, per-vehicle protocol events) and
// the map GeoJSON (lon/lat, converted back to the run's local metres with the map's origin, the
// inverse of common/map/src/projection.cpp). URL parameters: t=SECONDS (start paused there),
// play=1, speed=X, select=ID, zoom=PX_PER_M (centred on the selected car). #status carries what was drawn, for tests.
"use strict";

(function () {
  const EARTH_R = 6371008.8; // as LocalProjection
  const STYLE = {
    free: { color: "#2f80ed", label: "Free" },
    crossing: { color: "#f2994a", label: "Crossing coordination" },
    platooning: { color: "#9b51e0", label: "Platooning" },
    dodge: { color: "#eb3b5a", label: "Dodge" },
    dynamic: { color: "#4f5b66", label: "Dynamic obstacle" },
    static: { color: "#111111", label: "Static obstacle" },
  };
  const CATEGORIES = ["free", "crossing", "platooning", "dodge", "dynamic", "static"];
  const OWNER_COLORS = ["#27ae60", "#00a8b5", "#c0392b", "#8e6c00", "#d35400", "#2c3e91",
                        "#b83280", "#3d9970", "#7f8c00", "#6c5ce7", "#e17055", "#0984e3"];
  const MIN_CAR_PX = 11;
  const FRAME_MS = 33; // ~30 frames a second while playing // footprints are enlarged when the map is zoomed out this far

  const $ = (id) => document.getElementById(id);
  const canvas = $("map");
  const ctx = canvas.getContext("2d");
  const params = new URLSearchParams(location.search);

  const S = {
    replay: null, lanes: [], connectors: [], zones: [], crossroads: [], deadEnds: [], laneByEdge: new Map(),
    bbox: null, owners: 1, approach: 45, carL: 4, carW: 1.8,
    tMin: 0, tMax: 1, t: 0, playing: false, speed: 1, selected: null,
    view: { cx: 0, cy: 0, scale: 1 }, // scale: px per metre; cx, cy: map point at canvas centre
    drawn: [], dpr: 1, w: 0, h: 0, lastFrame: 0, timer: 0, staticObstacles: [],
  };

  function ownerColor(i) {
    if (i < OWNER_COLORS.length) return OWNER_COLORS[i];
    return `hsl(${(i * 137.5) % 360}, 55%, 42%)`;
  }

  // ---------- loading ----------
  async function load() {
    $("message").textContent = "Loading the run…";
    try {
      const r = await fetch("/api/replay.json");
      if (!r.ok) throw new Error(`replay data: HTTP ${r.status}`);
      const replay = await r.json();
      const m = await fetch(replay.map_url);
      if (!m.ok) throw new Error(`map: HTTP ${m.status}`);
      const geo = await m.json();
      setup(replay, geo);
      $("message").textContent = "";
    } catch (e) {
      const msg = $("message");
      msg.textContent = "Could not load the run: " + e.message;
      msg.className = "error";
      $("status").dataset.error = e.message;
      $("status").dataset.ready = "error";
    }
  }

  function setup(replay, geo) {
    S.replay = replay;
    const cfg = replay.config;
    S.owners = Math.max(1, cfg["fleet.infrastructure"] || 1);
    S.approach = cfg["infrastructure.approach_distance_m"] || 45;
    S.carL = cfg["vehicle.length_m"] || 4;
    S.carW = cfg["vehicle.width_m"] || 1.8;
    const lat0 = geo.origin.lat_deg, lon0 = geo.origin.lon_deg;
    const kx = EARTH_R * Math.cos(lat0 * Math.PI / 180) * Math.PI / 180, ky = EARTH_R * Math.PI / 180;
    const local = (c) => [(c[0] - lon0) * kx, (c[1] - lat0) * ky];
    let x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity;
    const grow = (p) => { x0 = Math.min(x0, p[0]); y0 = Math.min(y0, p[1]); x1 = Math.max(x1, p[0]); y1 = Math.max(y1, p[1]); };
    for (const f of geo.features) {
      const p = f.properties || {};
      if (p.kind === "lane") {
        const pts = f.geometry.coordinates.map(local);
        pts.forEach(grow);
        const lane = { pts, width: p.width_m || 3.5, edge: p.tg_edge, to: p.to };
        S.lanes.push(lane);
        S.laneByEdge.set(p.tg_edge, lane);
      } else if (p.kind === "connector") {
        S.connectors.push({ pts: f.geometry.coordinates.map(local) });
      } else if (p.kind === "crossroad" || p.kind === "dead_end") {
        const xy = p.x_m !== undefined ? [p.x_m, p.y_m] : local(f.geometry.coordinates);
        grow(xy);
        const node = { id: p.id, x: xy[0], y: xy[1], r: Math.max(p.radius_m || 6, 3) };
        if (p.kind === "crossroad") {
          node.owner = S.owners <= 1 ? 0 : node.id % S.owners; // scenario::crossroad_owner
          S.crossroads.push(node);
        } else {
          S.deadEnds.push(node);
        }
      }
    }
    S.bbox = { x0, y0, x1, y1 };
    const ownerOf = new Map(S.crossroads.map((c) => [c.id, c.owner]));
    S.zones = [];
    for (const l of S.lanes) {
      if (ownerOf.has(l.to)) S.zones.push({ pts: tail(l.pts, S.approach), width: l.width, owner: ownerOf.get(l.to) });
    }
    S.staticObstacles = Array.isArray(replay.static_obstacles) ? replay.static_obstacles : [];
    // Vehicles: the trace in columns; states by index into trace.states.
    S.vehicles = [];
    const names = replay.trace.states;
    for (const [id, v] of Object.entries(replay.trace.vehicles)) {
      if (!v.t.length) continue;
      v.id = Number(id);
      v.stName = v.st.map((i) => names[i]);
      S.vehicles.push(v);
    }
    S.vehicles.sort((a, b) => a.id - b.id);
    S.tMin = Math.min(...S.vehicles.map((v) => v.t[0]), 0);
    S.tMax = Math.max(...S.vehicles.map((v) => v.t[v.t.length - 1]), S.tMin + 1);
    const slider = $("slider");
    slider.min = S.tMin.toFixed(1);
    slider.max = S.tMax.toFixed(1);

    header(replay, cfg);
    legendOwners();
    $("approach").textContent = String(S.approach);
    $("credit").textContent = replay.osm ? "Map data © OpenStreetMap contributors (ODbL)" : "";

    const qt = params.get("t");
    S.t = qt !== null && isFinite(Number(qt)) ? clamp(Number(qt), S.tMin, S.tMax) : S.tMin;
    S.playing = params.get("play") === "1" || (qt === null && params.get("play") !== "0");
    const qs = params.get("speed");
    if (qs && [...$("speed").options].some((o) => o.value === qs)) $("speed").value = qs;
    S.speed = Number($("speed").value);
    if (params.get("select") !== null) S.selected = Number(params.get("select"));
    resize();
    fit();
    const qz = Number(params.get("zoom")); // px per metre; centred on the selected car if any
    if (qz > 0) {
      S.view.scale = clamp(qz, 0.02, 80);
      const v = S.vehicles.find((x) => x.id === S.selected);
      const s = v && vehicleAt(v, S.t);
      if (s) { S.view.cx = s.x; S.view.cy = s.y; }
    }
    render();
    $("status").dataset.ready = "1";
    if (S.playing) startPlay();
  }

  // The last `len` metres of a polyline.
  function tail(pts, len) {
    const out = [pts[pts.length - 1]];
    let left = len;
    for (let i = pts.length - 1; i > 0 && left > 0; i--) {
      const a = pts[i - 1], b = pts[i];
      const d = Math.hypot(b[0] - a[0], b[1] - a[1]);
      if (d >= left) {
        const u = left / d;
        out.push([b[0] + u * (a[0] - b[0]), b[1] + u * (a[1] - b[1])]);
        left = 0;
      } else {
        out.push(a);
        left -= d;
      }
    }
    return out.reverse();
  }

  function header(replay, cfg) {
    const s = replay.summary || {};
    const n = cfg["fleet.vehicles"];
    const parts = [replay.name, `map ${cfg.map}`];
    if (s.agents !== undefined) parts.push(`${n} vehicles (${s.agents} agents + ${s.dynamic_obstacles} dynamic)`);
    else parts.push(`${n} vehicles`);
    parts.push(`${S.owners} owner${S.owners > 1 ? "s" : ""}`);
    parts.push(`vendor ${cfg["dds.vendor"]}`);
    $("run-info").textContent = parts.join("  ·  ");
    const res = $("run-result");
    if (s.success !== undefined) {
      res.textContent = s.success ? `OK · ${s.arrived}/${s.agents} arrived · ${s.collisions} collisions`
                                  : `FAILED · ${s.arrived}/${s.agents} arrived · ${s.collisions} collisions`;
      res.className = s.success ? "ok" : "bad";
    }
    document.title = `coopnav replay · ${replay.name}`;
  }

  function legendOwners() {
    const counts = new Array(S.owners).fill(0);
    S.crossroads.forEach((c) => counts[c.owner]++);
    const ul = $("owners");
    ul.innerHTML = "";
    const shown = Math.min(S.owners, 16);
    for (let i = 0; i < shown; i++) {
      const li = document.createElement("li");
      li.innerHTML = `<span class="swatch disc" style="background:${ownerColor(i)}"></span>` +
                     `owner ${i}<span class="n">${counts[i]} crossroads</span>`;
      ul.appendChild(li);
    }
    if (S.owners > shown) {
      const li = document.createElement("li");
      li.textContent = `… and ${S.owners - shown} more owners`;
      ul.appendChild(li);
    }
  }

  // ---------- state at time t ----------
  function upperIndex(arr, t) { // last i with arr[i] <= t, or -1
    let lo = 0, hi = arr.length - 1, ans = -1;
    while (lo <= hi) {
      const mid = (lo + hi) >> 1;
      if (arr[mid] <= t) { ans = mid; lo = mid + 1; } else hi = mid - 1;
    }
    return ans;
  }

  function vehicleAt(v, t) {
    const i = upperIndex(v.t, t);
    if (i < 0) return null;
    const st = v.stName[i];
    if (st === "end") return null;
    const last = i === v.t.length - 1;
    if (last && t - v.t[i] > 1.0) return null; // the car stopped being heard
    let x = v.x[i], y = v.y[i], th = v.th[i], sp = v.v[i];
    if (!last && v.t[i + 1] - v.t[i] < 2.0 && v.t[i + 1] > v.t[i]) {
      const a = (t - v.t[i]) / (v.t[i + 1] - v.t[i]);
      x += a * (v.x[i + 1] - x);
      y += a * (v.y[i + 1] - y);
      let d = v.th[i + 1] - th;
      d = Math.atan2(Math.sin(d), Math.cos(d));
      th += a * d;
      sp += a * (v.v[i + 1] - sp);
    }
    const cat = v.kind === "dynamic" ? "dynamic" : v.kind === "static" ? "static" : st;
    return { id: v.id, kind: v.kind, state: st, cat, x, y, th, v: sp, s: v.s[i], cr: v.cr[i] };
  }

  function latestEvent(id, t, pred) {
    const ev = (S.replay.events || {})[String(id)];
    if (!ev) return null;
    let best = null;
    for (const e of ev) {
      if (e.t > t) break;
      if (pred(e)) best = e;
    }
    return best;
  }

  // ---------- drawing ----------
  function resize() {
    const r = canvas.getBoundingClientRect();
    S.dpr = window.devicePixelRatio || 1;
    S.w = Math.max(1, r.width);
    S.h = Math.max(1, r.height);
    canvas.width = Math.round(S.w * S.dpr);
    canvas.height = Math.round(S.h * S.dpr);
  }

  function fit() {
    const b = S.bbox;
    if (!b || !isFinite(b.x0)) return;
    const pad = 30;
    const sx = (S.w - 2 * pad) / Math.max(1, b.x1 - b.x0), sy = (S.h - 2 * pad) / Math.max(1, b.y1 - b.y0);
    S.view.scale = Math.max(0.01, Math.min(sx, sy));
    S.view.cx = (b.x0 + b.x1) / 2;
    S.view.cy = (b.y0 + b.y1) / 2;
  }

  const toPx = (x, y) => [S.w / 2 + (x - S.view.cx) * S.view.scale, S.h / 2 - (y - S.view.cy) * S.view.scale];
  const toMap = (px, py) => [S.view.cx + (px - S.w / 2) / S.view.scale, S.view.cy - (py - S.h / 2) / S.view.scale];

  function pathOf(pts) {
    ctx.beginPath();
    pts.forEach((p, i) => {
      const q = toPx(p[0], p[1]);
      if (i === 0) ctx.moveTo(q[0], q[1]); else ctx.lineTo(q[0], q[1]);
    });
  }

  function drawMap() {
    const k = S.view.scale;
    ctx.lineCap = "round";
    ctx.lineJoin = "round";
    // Owner zones: the last approach_distance_m of every lane into an owned crossroad, which
    // its owner watches (infrastructure.approach_distance_m), under the paving.
    for (const z of S.zones) {
      ctx.lineWidth = Math.max((z.width + 5) * k, 7);
      ctx.strokeStyle = ownerColor(z.owner);
      ctx.globalAlpha = 0.33;
      pathOf(z.pts);
      ctx.stroke();
      ctx.globalAlpha = 1;
    }
    // Streets: a casing, then the paving, lanes and turn connectors alike.
    const roads = S.lanes.concat(S.connectors);
    for (const pass of [0, 1]) {
      for (const l of roads) {
        const w = (l.width || 3.5) * k;
        ctx.lineWidth = pass === 0 ? Math.max(w + 2.5, 3.5) : Math.max(w, 1.8);
        ctx.strokeStyle = pass === 0 ? "#b9bec6" : "#ffffff";
        pathOf(l.pts);
        ctx.stroke();
      }
    }
    // Crossroads, in their owner's colour.
    ctx.font = "11px DejaVu Sans, sans-serif";
    ctx.textAlign = "center";
    ctx.textBaseline = "middle";
    for (const c of S.crossroads) {
      const [px, py] = toPx(c.x, c.y);
      const r = Math.max(c.r * k, k < 0.5 ? 2.5 : 4);
      ctx.beginPath();
      ctx.arc(px, py, r, 0, 2 * Math.PI);
      ctx.fillStyle = ownerColor(c.owner);
      ctx.globalAlpha = 0.45;
      ctx.fill();
      ctx.globalAlpha = 0.9;
      ctx.lineWidth = 1.5;
      ctx.strokeStyle = ownerColor(c.owner);
      ctx.stroke();
      ctx.globalAlpha = 1;
      if (r > 9) {
        ctx.fillStyle = "#33404d";
        ctx.fillText(String(c.id), px, py - r - 7);
      }
    }
    // Selected vehicle's route.
    const sel = S.selected !== null ? latestEvent(S.selected, S.t, (e) => e.k === "route") : null;
    if (sel) {
      ctx.lineWidth = Math.max(4, 1.2 * k);
      ctx.strokeStyle = "rgba(255, 184, 0, 0.75)"; // the halo's gold
      for (const e of sel.edges) {
        const l = S.laneByEdge.get(e);
        if (l) { pathOf(l.pts); ctx.stroke(); }
      }
    }
    for (const d of S.deadEnds) {
      const [px, py] = toPx(d.x, d.y);
      ctx.beginPath();
      ctx.arc(px, py, 2.5, 0, 2 * Math.PI);
      ctx.fillStyle = "#9aa3ad";
      ctx.fill();
    }
  }

  function carScale() {
    const px = S.carL * S.view.scale;
    return px < MIN_CAR_PX ? MIN_CAR_PX / px : 1;
  }

  function drawBox(x, y, th, L, W, fill, opts) {
    const [px, py] = toPx(x, y);
    const k = S.view.scale;
    ctx.save();
    ctx.translate(px, py);
    ctx.rotate(-th);
    const l = L * k, w = W * k;
    if (opts.halo) {
      ctx.fillStyle = "rgba(255, 204, 0, 0.55)";
      ctx.fillRect(-l / 2 - 5, -w / 2 - 5, l + 10, w + 10);
    }
    ctx.fillStyle = fill;
    ctx.fillRect(-l / 2, -w / 2, l, w);
    ctx.lineWidth = 1;
    ctx.strokeStyle = "rgba(0, 0, 0, 0.7)";
    ctx.strokeRect(-l / 2, -w / 2, l, w);
    if (opts.nose) { // windscreen: the heading
      ctx.fillStyle = "rgba(255, 255, 255, 0.8)";
      ctx.fillRect(l / 2 - Math.max(l * 0.22, 1.5), -w / 2 + w * 0.18, Math.max(l * 0.12, 1), w * 0.64);
    }
    ctx.restore();
  }

  function drawVehicles() {
    const f = carScale();
    S.drawn = [];
    const counts = Object.fromEntries(CATEGORIES.map((c) => [c, 0]));
    for (const o of S.staticObstacles) {
      drawBox(o.x, o.y, o.theta || 0, (o.length_m || 2) * f, (o.width_m || 2) * f, STYLE.static.color, {});
      counts.static++;
    }
    let selectedState = null;
    for (const v of S.vehicles) {
      const s = vehicleAt(v, S.t);
      if (!s) continue;
      S.drawn.push(s);
      counts[s.cat] = (counts[s.cat] || 0) + 1;
      if (s.id === S.selected) { selectedState = s; continue; }
      drawBox(s.x, s.y, s.th, S.carL * f, S.carW * f, (STYLE[s.cat] || STYLE.free).color, { nose: true });
    }
    if (selectedState) {
      const s = selectedState;
      drawBox(s.x, s.y, s.th, S.carL * f, S.carW * f, (STYLE[s.cat] || STYLE.free).color, { nose: true, halo: true });
    }
    if (S.view.scale > 2.5) {
      ctx.font = "11px DejaVu Sans, sans-serif";
      ctx.textAlign = "center";
      ctx.fillStyle = "#1f2933";
      for (const s of S.drawn) {
        const [px, py] = toPx(s.x, s.y);
        ctx.fillText(String(s.id), px, py - (S.carL * f * S.view.scale) / 2 - 6);
      }
    }
    return counts;
  }

  function legend(counts) {
    const ul = $("legend");
    ul.innerHTML = "";
    for (const c of CATEGORIES) {
      const li = document.createElement("li");
      if (!counts[c]) li.className = "zero";
      const extra = c === "static" && !S.staticObstacles.length ? " (none in this run)" : "";
      li.innerHTML = `<span class="swatch" style="background:${STYLE[c].color}"></span>` +
                     `${STYLE[c].label}${extra}<span class="n">${counts[c] || 0}</span>`;
      ul.appendChild(li);
    }
    const arrived = S.vehicles.filter((v) => { const i = upperIndex(v.t, S.t); return i >= 0 && v.stName[i] === "end"; }).length;
    $("count-total").textContent = `${S.drawn.length} on the road · ${arrived} ended`;
    const f = carScale();
    $("enlarged").textContent = f > 1 ? `Footprints drawn ×${f.toFixed(1)} at this zoom (zoom in for true size, ` +
                                        `${S.carL} × ${S.carW} m).` : "";
  }

  function scaleBar() {
    const target = 110 / S.view.scale; // metres in ~110 px
    const pow = Math.pow(10, Math.floor(Math.log10(target)));
    const nice = [1, 2, 5, 10].map((m) => m * pow).filter((m) => m <= target).pop() || pow;
    const el = $("scale");
    el.style.width = `${nice * S.view.scale}px`;
    el.innerHTML = `<span>${nice >= 1000 ? nice / 1000 + " km" : nice + " m"}</span>`;
  }

  function render() {
    if (!S.replay) return;
    ctx.setTransform(S.dpr, 0, 0, S.dpr, 0, 0);
    ctx.fillStyle = "#f4f2ee";
    ctx.fillRect(0, 0, S.w, S.h);
    drawMap();
    const counts = drawVehicles();
    legend(counts);
    scaleBar();
    info();
    $("slider").value = S.t.toFixed(1);
    $("clock").textContent = `t = ${S.t.toFixed(1)} s / ${S.tMax.toFixed(1)} s`;
    $("play").textContent = S.playing ? "❚❚" : "▶";
    const st = $("status");
    st.dataset.t = S.t.toFixed(2);
    st.dataset.roads = String(S.lanes.length);
    st.dataset.connectors = String(S.connectors.length);
    st.dataset.crossroads = String(S.crossroads.length);
    st.dataset.owners = String(S.owners);
    st.dataset.vehicles = String(S.drawn.length);
    st.dataset.tracked = String(S.vehicles.length);
    st.dataset.byCategory = JSON.stringify(counts);
    st.dataset.positions = JSON.stringify(Object.fromEntries(
      S.drawn.map((s) => [s.id, [Number(s.x.toFixed(2)), Number(s.y.toFixed(2))]])));
    st.dataset.selected = S.selected === null ? "" : String(S.selected);
  }

  // ---------- selection panel ----------
  function esc(s) { return String(s).replace(/[&<>"]/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;" })[c]); }

  function info() {
    const box = $("info");
    if (S.selected === null) { box.innerHTML = '<p class="muted">Click a car on the map.</p>'; return; }
    const id = S.selected;
    const s = S.drawn.find((d) => d.id === id);
    const v = S.vehicles.find((x) => x.id === id);
    const rows = [];
    const row = (k, val) => rows.push(`<tr><td>${esc(k)}</td><td>${val}</td></tr>`);
    if (!s) {
      const ended = v && upperIndex(v.t, S.t) >= 0;
      row("state", ended ? "not on the road (arrived or stopped)" : "not departed yet");
    } else {
      const col = (STYLE[s.cat] || STYLE.free).color;
      const label = s.kind === "dynamic" ? `dynamic obstacle (${s.state})` : (STYLE[s.state] || { label: s.state }).label;
      row("state", `<span class="pill" style="background:${col}">${esc(label)}</span>`);
      row("speed", `${s.v.toFixed(1)} m/s (${(s.v * 3.6).toFixed(0)} km/h)`);
      row("along route", `${s.s.toFixed(0)} m`);
      row("position", `${s.x.toFixed(1)}, ${s.y.toFixed(1)} m`);
      if (s.cr >= 0) row("coordinating at", `crossroad ${s.cr}`);
    }
    const t = S.t;
    const order = latestEvent(id, t, (e) => e.k === "order");
    const slot = latestEvent(id, t, (e) => e.k === "slot");
    const ack = latestEvent(id, t, (e) => e.k === "ack");
    const rel = latestEvent(id, t, (e) => e.k === "release");
    if (order) {
      row("order", `#${order.seq} at crossroad ${order.cr} (owner ${order.owner}), ` +
                   `${order.pos + 1} of ${order.of} vehicles <span class="muted">@ ${order.t.toFixed(1)} s</span>`);
    } else row("order", '<span class="muted">none yet</span>');
    if (ack && order && ack.seq === order.seq && ack.cr === order.cr) {
      row("ACK", `${ack.ok ? "accepted" : "refused"} <span class="muted">@ ${ack.t.toFixed(1)} s</span>`);
    }
    if (slot) {
      const released = rel && rel.cr === slot.cr && rel.seq === slot.seq && rel.t >= slot.t;
      const when = slot.entry > t ? `enters in ${(slot.entry - t).toFixed(1)} s` :
                   slot.exit > t ? "inside its slot" : "slot over";
      row("slot", `rank ${slot.rank} at crossroad ${slot.cr}: ${slot.entry.toFixed(1)}–${slot.exit.toFixed(1)} s ` +
                  `<span class="muted">(${released ? "released" : when})</span>`);
    } else row("slot", '<span class="muted">none yet</span>');
    box.innerHTML = `<p class="big">vehicle ${id} <span class="muted">${esc(v ? v.kind : "")}</span></p>` +
                    `<table>${rows.join("")}</table>`;
  }

  // ---------- time ----------
  function clamp(x, a, b) { return Math.min(b, Math.max(a, x)); }

  function startPlay() {
    if (S.t >= S.tMax) S.t = S.tMin;
    S.playing = true;
    S.lastFrame = performance.now();
    clearTimeout(S.timer);
    S.timer = setTimeout(frame, FRAME_MS);
  }

  // A timer rather than requestAnimationFrame: it also runs under headless chromium's virtual
  // time (the browser test plays the replay).
  function frame() {
    if (!S.playing) return;
    const now = performance.now();
    const dt = Math.min(0.25, (now - S.lastFrame) / 1000);
    S.lastFrame = now;
    S.t = Math.min(S.tMax, S.t + dt * S.speed);
    if (S.t >= S.tMax) S.playing = false;
    render();
    if (S.playing) S.timer = setTimeout(frame, FRAME_MS);
  }

  function setTime(t) { S.t = clamp(t, S.tMin, S.tMax); render(); }

  // ---------- input ----------
  $("play").addEventListener("click", () => { if (S.playing) { S.playing = false; render(); } else startPlay(); });
  $("speed").addEventListener("change", (e) => { S.speed = Number(e.target.value); });
  $("slider").addEventListener("input", (e) => setTime(Number(e.target.value)));
  $("fit").addEventListener("click", () => { fit(); render(); });
  window.addEventListener("resize", () => { resize(); render(); });
  window.addEventListener("keydown", (e) => {
    if (e.target.tagName === "SELECT") return;
    if (e.code === "Space") { e.preventDefault(); $("play").click(); }
    if (e.code === "ArrowRight") setTime(S.t + 1);
    if (e.code === "ArrowLeft") setTime(S.t - 1);
  });
  canvas.addEventListener("wheel", (e) => {
    e.preventDefault();
    const r = canvas.getBoundingClientRect();
    const px = e.clientX - r.left, py = e.clientY - r.top;
    const before = toMap(px, py);
    S.view.scale = clamp(S.view.scale * Math.exp(-e.deltaY * 0.0015), 0.02, 80);
    const after = toMap(px, py);
    S.view.cx += before[0] - after[0];
    S.view.cy += before[1] - after[1];
    render();
  }, { passive: false });
  let drag = null;
  canvas.addEventListener("mousedown", (e) => { drag = { x: e.clientX, y: e.clientY, moved: false }; });
  window.addEventListener("mousemove", (e) => {
    if (!drag) return;
    const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
    if (!drag.moved && Math.hypot(dx, dy) < 4) return;
    drag.moved = true;
    canvas.classList.add("dragging");
    S.view.cx -= dx / S.view.scale;
    S.view.cy += dy / S.view.scale;
    drag.x = e.clientX;
    drag.y = e.clientY;
    render();
  });
  window.addEventListener("mouseup", (e) => {
    if (drag && !drag.moved && e.target === canvas) pick(e);
    drag = null;
    canvas.classList.remove("dragging");
  });
  canvas.addEventListener("dblclick", () => { fit(); render(); });

  function pick(e) {
    const r = canvas.getBoundingClientRect();
    const [mx, my] = toMap(e.clientX - r.left, e.clientY - r.top);
    const f = carScale();
    let best = null, bestD = Infinity;
    for (const s of S.drawn) {
      // In the car's frame: inside the (drawn) rectangle, with a few pixels of slack.
      const dx = mx - s.x, dy = my - s.y;
      const a = dx * Math.cos(s.th) + dy * Math.sin(s.th), b = -dx * Math.sin(s.th) + dy * Math.cos(s.th);
      const slack = 4 / S.view.scale;
      if (Math.abs(a) <= S.carL * f / 2 + slack && Math.abs(b) <= S.carW * f / 2 + slack) {
        const d = Math.hypot(dx, dy);
        if (d < bestD) { bestD = d; best = s; }
      }
    }
    S.selected = best ? best.id : null;
    render();
  }

  load();
})();
