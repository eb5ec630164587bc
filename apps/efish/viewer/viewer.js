// The page of `efish view` (docs/viewer.md): a run's top view (tank, objects, field map, the
// robot's outline with its electrodes, the nose path, contact marks), a 3-D view of 3-D runs
// (three.js) and the traces (uPlot) with a cursor at the shown tick. A finished run comes whole
// from /api/run; a live run arrives as Server-Sent Events from /api/live.
//
// window.efishView is the page's state for tests and scripts: ready, mode, tick, ticks, t,
// setTick(k), worldToPixel(x, y), lastTraces() (the series' last row), plotLast() (the last point
// of each plotted line, in the plot's units), frames (live events received), ended, errors.

const COLORS = {
  tank: '#1f3b57', object: '#9aa5ae', objectEdge: '#4d5962', path: '#2a6fdb', contact: '#d62728',
  robot: '#e07b00', robotEdge: '#7a4300', nose: '#000000',
  // Index 1..5: e1..e5, on the outline and in the current traces alike.
  electrodes: ['#7a4300', '#1b9e77', '#7570b3', '#e7298a', '#66a61e', '#1f78b4'],
};
const TRACE_COLORS = COLORS.electrodes.slice(1);

const view = {
  ready: false, mode: 'none', tick: 0, ticks: 0, t: 0, frames: 0, ended: false, errors: [],
  setTick: (k) => { showTick(k); },
  worldToPixel: (x, y) => toPixel(x, y),
  lastTraces: () => lastTraces(),
  plotLast: () => plotLast(),
};
window.efishView = view;
window.addEventListener('error', (e) => view.errors.push(String(e.message)));

const $ = (id) => document.getElementById(id);
const params = new URLSearchParams(location.search);

// The run: header (scene, traces' names), series (column arrays), outlines per tick.
let run = null;
let series = {};       // column name -> array
let outlines = [];     // per tick: flat [x0, y0, ...]
let tags = [];         // per tick: string of digits
let contact = [];      // per tick: 0 / 1
let field = null;
let playing = false, speed = 1, lastWall = null;
let plots = [];
let three = null;      // the 3-D view once made
let lastPlotRefresh = -Infinity;  // live: when the plots last took the new rows

// ---------------------------------------------------------------------------------------------
// Top view: world [m] to canvas pixels, the tank (or the path) fitted with a margin.

let xform = { s: 1, ox: 0, oy: 0 };
let bounds = null;

function sceneBounds() {
  let x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
  const add = (x, y) => { x0 = Math.min(x0, x); x1 = Math.max(x1, x); y0 = Math.min(y0, y); y1 = Math.max(y1, y); };
  for (const b of run.scene) for (let i = 0; i < b.vertices_m.length; i += 2) add(b.vertices_m[i], b.vertices_m[i + 1]);
  const xs = series.x_m || [], ys = series.y_m || [];
  for (let i = 0; i < xs.length; i++) add(xs[i], ys[i]);
  for (const o of outlines) if (o) for (let i = 0; i < o.length; i += 2) add(o[i], o[i + 1]);
  if (!isFinite(x0)) { x0 = -1; x1 = 1; y0 = -1; y1 = 1; }
  const pad = 0.05 * Math.max(x1 - x0, y1 - y0, 0.2);
  return { x0: x0 - pad, x1: x1 + pad, y0: y0 - pad, y1: y1 + pad };
}

function fitView(canvas) {
  const w = canvas.clientWidth, h = canvas.clientHeight;
  const dpr = window.devicePixelRatio || 1;
  canvas.width = Math.round(w * dpr); canvas.height = Math.round(h * dpr);
  const b = bounds;
  const s = Math.min(w / (b.x1 - b.x0), h / (b.y1 - b.y0));
  xform = { s, ox: (w - s * (b.x1 - b.x0)) / 2 - s * b.x0, oy: (h + s * (b.y1 - b.y0)) / 2 + s * b.y0, dpr };
}

function toPixel(x, y) { return [xform.ox + xform.s * x, xform.oy - xform.s * y]; }

function polygon(ctx, flat) {
  ctx.beginPath();
  for (let i = 0; i < flat.length; i += 2) {
    const [px, py] = toPixel(flat[i], flat[i + 1]);
    if (i === 0) ctx.moveTo(px, py); else ctx.lineTo(px, py);
  }
  ctx.closePath();
}

// The field map as an image under the scene: phi (diverging) or |E| (log scale).
let fieldImage = { kind: null, canvas: null };
function fieldLayer(kind) {
  if (fieldImage.kind === kind) return fieldImage.canvas;
  const values = kind === 'phi' ? field.phi_V : field.E_V_m;
  const c = document.createElement('canvas');
  c.width = field.nx; c.height = field.ny;
  const ctx = c.getContext('2d');
  const img = ctx.createImageData(field.nx, field.ny);
  const finite = values.filter((v) => v !== null);
  let lo, hi, f;
  if (kind === 'phi') {
    const m = Math.max(...finite.map(Math.abs)) || 1;
    lo = -m; hi = m; f = (v) => (v - lo) / (hi - lo);
  } else {
    const logs = finite.filter((v) => v > 0).map(Math.log10).sort((a, b) => a - b);
    lo = logs[Math.floor(0.02 * logs.length)] ?? 0; hi = logs[Math.floor(0.98 * (logs.length - 1))] ?? 1;
    f = (v) => (v > 0 ? (Math.log10(v) - lo) / (hi - lo || 1) : 0);
  }
  for (let j = 0; j < field.ny; j++) {
    for (let i = 0; i < field.nx; i++) {
      const v = values[j * field.nx + i];
      const p = 4 * ((field.ny - 1 - j) * field.nx + i);  // image rows top-down, y up
      if (v === null) { img.data[p + 3] = 0; continue; }
      const u = Math.min(1, Math.max(0, f(v)));
      const [r, g, b] = kind === 'phi' ? diverging(u) : sequential(u);
      img.data[p] = r; img.data[p + 1] = g; img.data[p + 2] = b; img.data[p + 3] = 170;
    }
  }
  ctx.putImageData(img, 0, 0);
  fieldImage = { kind, canvas: c, lo, hi };
  return c;
}
function diverging(u) {  // blue - white - red
  return u < 0.5 ? [Math.round(255 * 2 * u), Math.round(255 * 2 * u), 255]
                 : [255, Math.round(255 * 2 * (1 - u)), Math.round(255 * 2 * (1 - u))];
}
function sequential(u) {  // dark blue - teal - yellow
  const a = [[13, 8, 135], [33, 145, 140], [253, 231, 37]];
  const k = u < 0.5 ? 0 : 1, w = u < 0.5 ? 2 * u : 2 * u - 1;
  return a[k].map((c, i) => Math.round(c + w * (a[k + 1][i] - c)));
}

function drawTop() {
  const canvas = $('top');
  if (canvas.width !== Math.round(canvas.clientWidth * (window.devicePixelRatio || 1))) fitView(canvas);
  const ctx = canvas.getContext('2d');
  ctx.setTransform(xform.dpr, 0, 0, xform.dpr, 0, 0);
  ctx.clearRect(0, 0, canvas.width, canvas.height);
  ctx.fillStyle = '#ffffff';
  ctx.fillRect(0, 0, canvas.clientWidth, canvas.clientHeight);
  const k = view.tick;

  const kind = $('field').value;
  if (field && kind !== 'none') {
    const img = fieldLayer(kind);
    const [px0, py1] = toPixel(field.x0, field.y1), [px1, py0] = toPixel(field.x1, field.y0);
    ctx.imageSmoothingEnabled = false;  // one block per grid cell, no halo at bodies
    ctx.drawImage(img, px0, py1, px1 - px0, py0 - py1);
  }
  for (const b of run.scene) {
    polygon(ctx, b.vertices_m);
    if (b.tank) {
      ctx.lineWidth = 2; ctx.strokeStyle = COLORS.tank; ctx.stroke();
    } else {
      ctx.fillStyle = COLORS.object; ctx.fill();
      ctx.lineWidth = 1; ctx.strokeStyle = COLORS.objectEdge; ctx.stroke();
    }
  }
  ctx.font = '12px system-ui, sans-serif'; ctx.fillStyle = '#333'; ctx.textAlign = 'center';
  for (const b of run.scene) {
    if (b.tank) continue;
    let x = 0, y = 0, n = b.vertices_m.length / 2, top = -Infinity;
    for (let i = 0; i < b.vertices_m.length; i += 2) { x += b.vertices_m[i]; y += b.vertices_m[i + 1]; top = Math.max(top, b.vertices_m[i + 1]); }
    const [px, py] = toPixel(x / n, top);
    ctx.fillText(b.name, px, py - 6);
  }
  // The nose path up to the tick, contact marks on it.
  const xs = series.x_m, ys = series.y_m;
  ctx.beginPath();
  for (let i = 0; i <= k && i < xs.length; i++) {
    const [px, py] = toPixel(xs[i], ys[i]);
    if (i === 0) ctx.moveTo(px, py); else ctx.lineTo(px, py);
  }
  ctx.lineWidth = 1.5; ctx.strokeStyle = COLORS.path; ctx.stroke();
  ctx.fillStyle = COLORS.contact;
  for (let i = 0; i <= k && i < contact.length; i++) {
    if (!contact[i]) continue;
    const [px, py] = toPixel(xs[i], ys[i]);
    ctx.beginPath(); ctx.arc(px, py, 3, 0, 2 * Math.PI); ctx.fill();
  }
  // The robot at the tick: body, electrodes (tagged segments), heading.
  const o = outlines[k], tg = tags[k];
  if (o) {
    polygon(ctx, o);
    ctx.fillStyle = COLORS.robot; ctx.fill();
    ctx.lineWidth = 1.5; ctx.strokeStyle = COLORS.robotEdge; ctx.stroke();  // the fin stays visible
    const n = o.length / 2;
    ctx.lineWidth = 3;
    for (let i = 0; i < n; i++) {
      const t = tg.charCodeAt(i) - 48;
      if (t <= 0) continue;
      const j = (i + 1) % n;
      const [ax, ay] = toPixel(o[2 * i], o[2 * i + 1]), [bx, by] = toPixel(o[2 * j], o[2 * j + 1]);
      ctx.strokeStyle = COLORS.electrodes[t] || '#000';
      ctx.beginPath(); ctx.moveTo(ax, ay); ctx.lineTo(bx, by); ctx.stroke();
    }
    const h = series.heading_deg[k] * Math.PI / 180;
    const [nx, ny] = toPixel(xs[k], ys[k]), [hx, hy] = toPixel(xs[k] + 0.06 * Math.cos(h), ys[k] + 0.06 * Math.sin(h));
    ctx.lineWidth = 1.5; ctx.strokeStyle = COLORS.nose;
    ctx.beginPath(); ctx.moveTo(nx, ny); ctx.lineTo(hx, hy); ctx.stroke();
  }
  // Scale bar: 10 cm.
  const [sx, sy] = [16, canvas.clientHeight - 36];
  ctx.lineWidth = 2; ctx.strokeStyle = '#333';
  ctx.beginPath(); ctx.moveTo(sx, sy); ctx.lineTo(sx + 0.1 * xform.s, sy); ctx.stroke();
  ctx.textAlign = 'left'; ctx.fillStyle = '#333'; ctx.fillText('10 cm', sx + 0.1 * xform.s + 6, sy + 4);
}

// ---------------------------------------------------------------------------------------------
// Traces: the five currents [mA], c_f and c_h, the curvature command [deg], a cursor at the tick.

function cursorPlugin() {
  return {
    hooks: {
      draw: (u) => {
        const t = series.t_s[view.tick];
        if (t === undefined) return;
        const x = u.valToPos(t, 'x', true);
        const c = u.ctx;
        c.save(); c.strokeStyle = '#d62728'; c.lineWidth = 1.5 * devicePixelRatio;
        c.beginPath(); c.moveTo(x, u.bbox.top); c.lineTo(x, u.bbox.top + u.bbox.height); c.stroke();
        c.restore();
      },
    },
  };
}

function makePlots() {
  for (const p of plots) p.destroy();
  plots = [];
  const holder = (id) => $(id);
  // Title, uPlot's legend and the x axis take ~90 px of each panel.
  const size = (el) => ({ width: el.clientWidth, height: Math.max(100, el.clientHeight - 45) });
  const specs = [
    { id: 'plot-currents', title: 'Electrode currents', axis: 'I [mA]', scale: 1e3,
      cols: ['I1_A', 'I2_A', 'I3_A', 'I4_A', 'I5_A'], labels: ['I1', 'I2', 'I3', 'I4', 'I5'],
      colors: TRACE_COLORS },
    { id: 'plot-control', title: 'Sensed changes (period-mean, curvature-corrected)', axis: 'c_f, c_h',
      scale: 1, cols: ['c_f', 'c_h'], labels: ['c_f', 'c_h'], colors: ['#d95f02', '#1b9e77'] },
    { id: 'plot-alpha', title: 'Curvature command', axis: 'alpha [deg]', scale: 1,
      cols: ['alpha_cmd_deg'], labels: ['alpha'], colors: ['#444444'] },
  ];
  for (const sp of specs) {
    const el = holder(sp.id);
    el.innerHTML = '';
    const opts = {
      title: sp.title, ...size(el), plugins: [cursorPlugin()],
      scales: { x: { time: false } },
      axes: [{ label: 't [s]', size: 36, labelSize: 18 }, { label: sp.axis, size: 46, labelSize: 18 }],
      series: [{ label: 't [s]' }, ...sp.labels.map((l, i) => ({ label: l, stroke: sp.colors[i], width: 1.2 }))],
      legend: { live: false },
      cursor: { drag: { x: false, y: false } },
    };
    const p = new uPlot(opts, traceData(sp), el);
    p.spec = sp;
    plots.push(p);
    p.over.addEventListener('click', (e) => {  // click a trace: go to that time
      const t = p.posToVal(e.offsetX, 'x');
      showTick(tickAt(t));
    });
  }
}

function traceData(sp) {
  return [series.t_s, ...sp.cols.map((c) => series[c].map((v) => v * sp.scale))];
}

function refreshPlots() { for (const p of plots) p.setData(traceData(p.spec), true); }
function redrawCursors() { for (const p of plots) p.redraw(false, false); }

function plotLast() {
  const out = {};
  for (const p of plots) {
    p.spec.labels.forEach((l, i) => { const d = p.data[i + 1]; out[l] = d[d.length - 1]; });
  }
  return out;
}

function lastTraces() {
  const n = series.t_s.length, out = {};
  for (const c of Object.keys(series)) out[c] = series[c][n - 1];
  return out;
}

// ---------------------------------------------------------------------------------------------
// The 3-D view (3-D runs): the tank to the water depth, prisms, spheres, the robot extruded at its
// axis height; an orbit camera.

async function make3d() {
  const THREE = await import('three');
  const { OrbitControls } = await import('three/addons/controls/OrbitControls.js');
  const el = $('three'), area = $('scene');
  const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  renderer.setSize(area.clientWidth, area.clientHeight);
  el.appendChild(renderer.domElement);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0xf4f7fa);
  const v3 = run.view3d, depth = v3.water_depth_m;
  const b = bounds, cx = (b.x0 + b.x1) / 2, cy = (b.y0 + b.y1) / 2, span = Math.max(b.x1 - b.x0, b.y1 - b.y0);
  const camera = new THREE.PerspectiveCamera(45, area.clientWidth / area.clientHeight, 0.01, 50);
  window.addEventListener('resize', () => {
    renderer.setSize(area.clientWidth, area.clientHeight);
    camera.aspect = area.clientWidth / area.clientHeight;
    camera.updateProjectionMatrix();
    three.draw();
  });
  camera.up.set(0, 0, 1);
  camera.position.set(cx - 0.3 * span, cy - 1.45 * span, 1.1 * span);
  const controls = new OrbitControls(camera, renderer.domElement);
  controls.target.set(cx, cy, depth / 2);
  controls.update();
  scene.add(new THREE.AmbientLight(0xffffff, 0.6));
  const sun = new THREE.DirectionalLight(0xffffff, 0.9);
  sun.position.set(cx + span, cy - span, 2 * span);
  scene.add(sun);
  const shapeOf = (flat) => {
    const s = new THREE.Shape();
    for (let i = 0; i < flat.length; i += 2) (i ? s.lineTo : s.moveTo).call(s, flat[i], flat[i + 1]);
    return s;
  };
  const sphereNames = new Set(v3.spheres.map((s) => s.name));
  for (const o of run.scene) {
    if (o.tank) {
      const pts = [];
      for (let i = 0; i < o.vertices_m.length; i += 2) pts.push(new THREE.Vector3(o.vertices_m[i], o.vertices_m[i + 1], 0));
      pts.push(pts[0].clone());
      const mat = new THREE.LineBasicMaterial({ color: COLORS.tank });
      for (const z of [0, depth]) {
        const g = new THREE.BufferGeometry().setFromPoints(pts.map((p) => new THREE.Vector3(p.x, p.y, z)));
        scene.add(new THREE.Line(g, mat));
      }
      const floor = new THREE.Mesh(new THREE.ShapeGeometry(shapeOf(o.vertices_m)),
        new THREE.MeshLambertMaterial({ color: 0xdde3e8, side: THREE.DoubleSide }));
      scene.add(floor);
      const water = new THREE.Mesh(new THREE.ShapeGeometry(shapeOf(o.vertices_m)),
        new THREE.MeshLambertMaterial({ color: 0x6fa8dc, transparent: true, opacity: 0.15, side: THREE.DoubleSide, depthWrite: false }));
      water.position.z = depth;
      scene.add(water);
      continue;
    }
    if ([...sphereNames].some((n) => o.name.includes(`'${n}'`))) continue;  // drawn as a sphere
    const g = new THREE.ExtrudeGeometry(shapeOf(o.vertices_m), { depth, bevelEnabled: false });
    scene.add(new THREE.Mesh(g, new THREE.MeshLambertMaterial({ color: COLORS.object })));
  }
  for (const s of v3.spheres) {
    const m = new THREE.Mesh(new THREE.SphereGeometry(s.radius_m, 32, 16),
      new THREE.MeshLambertMaterial({ color: s.electrode ? 0xc49a00 : COLORS.object }));
    m.position.set(...s.center_m);
    scene.add(m);
  }
  const robotMat = new THREE.MeshLambertMaterial({ color: COLORS.robot });
  const robot = new THREE.Mesh(new THREE.BufferGeometry(), robotMat);
  robot.position.z = v3.robot_axis_m - v3.robot_height_m / 2;
  scene.add(robot);
  // The electrodes (a marker at each tagged stretch of skin, at the axis) and the nose path.
  const electrodes = COLORS.electrodes.slice(1).map((c) => {
    const m = new THREE.Mesh(new THREE.SphereGeometry(0.008, 12, 8), new THREE.MeshLambertMaterial({ color: c }));
    scene.add(m);
    return m;
  });
  const pathLine = new THREE.Line(new THREE.BufferGeometry(), new THREE.LineBasicMaterial({ color: COLORS.path }));
  scene.add(pathLine);
  three = {
    THREE, renderer, scene, camera, controls, robot, shownTick: -1,
    draw() {
      const k = view.tick;
      if (this.shownTick !== k && outlines[k]) {
        this.robot.geometry.dispose();
        this.robot.geometry = new THREE.ExtrudeGeometry(shapeOf(outlines[k]), { depth: v3.robot_height_m, bevelEnabled: false });
        const o = outlines[k], tg = tags[k], n = o.length / 2, sum = electrodes.map(() => [0, 0, 0]);
        for (let i = 0; i < n; i++) {
          const t = tg.charCodeAt(i) - 48, j = (i + 1) % n;
          if (t <= 0 || t > electrodes.length) continue;
          sum[t - 1][0] += o[2 * i] + o[2 * j]; sum[t - 1][1] += o[2 * i + 1] + o[2 * j + 1]; sum[t - 1][2] += 2;
        }
        electrodes.forEach((m, e) => {
          m.visible = sum[e][2] > 0;
          if (m.visible) m.position.set(sum[e][0] / sum[e][2], sum[e][1] / sum[e][2], v3.robot_axis_m);
        });
        const pts = [];
        for (let i = 0; i <= k; i++) pts.push(new THREE.Vector3(series.x_m[i], series.y_m[i], v3.robot_axis_m));
        pathLine.geometry.dispose();
        pathLine.geometry = new THREE.BufferGeometry().setFromPoints(pts);
        this.shownTick = k;
      }
      renderer.render(scene, camera);
    },
  };
  controls.addEventListener('change', () => three.draw());
  three.draw();
}

// ---------------------------------------------------------------------------------------------
// Time: play / pause / speed / scrub.

function tickAt(t) {  // the last tick at or before t
  const ts = series.t_s;
  let lo = 0, hi = ts.length - 1;
  if (hi < 0) return 0;
  if (t <= ts[0]) return 0;
  while (lo < hi) { const mid = (lo + hi + 1) >> 1; if (ts[mid] <= t + 1e-9) lo = mid; else hi = mid - 1; }
  return lo;
}

function showTick(k, { plots = true } = {}) {
  const n = series.t_s ? series.t_s.length : 0;
  if (!n) return;
  view.tick = Math.max(0, Math.min(n - 1, Math.round(k)));
  view.t = series.t_s[view.tick];
  $('scrub').value = String(view.tick);
  $('clock').textContent = `t = ${view.t.toFixed(2)} s`;
  drawTop();
  if (plots) redrawCursors();
  if (three && !$('three').hidden) three.draw();
}

function frame(wall) {
  if (playing && view.mode === 'replay') {
    if (lastWall !== null) {
      const t = view.t + speed * (wall - lastWall) / 1000;
      const last = series.t_s[series.t_s.length - 1];
      showTick(tickAt(Math.min(t, last)));
      view.t = Math.min(t, last);
      if (t >= last) setPlaying(false);
    }
    lastWall = wall;
  }
  if (playing) requestAnimationFrame(frame);  // no frames asked for while paused or live
}

function setPlaying(p) {
  const was = playing;
  playing = p; lastWall = null;
  if (p && !was) requestAnimationFrame(frame);
  $('play').innerHTML = p ? '&#10074;&#10074;' : '&#9654;';
}

function wireControls() {
  $('play').onclick = () => {
    if (!playing && view.tick >= series.t_s.length - 1) showTick(0);
    setPlaying(!playing);
  };
  $('speed').onchange = (e) => { speed = Number(e.target.value); };
  $('scrub').oninput = (e) => { setPlaying(false); showTick(Number(e.target.value)); };
  $('field').onchange = () => drawTop();
  $('view3d').onchange = async (e) => {
    $('three').hidden = !e.target.checked;
    $('top').hidden = e.target.checked;
    if (e.target.checked && !three) await make3d();
    if (three) three.draw();
  };
  window.addEventListener('keydown', (e) => { if (e.code === 'Space' && e.target.tagName !== 'INPUT') { e.preventDefault(); $('play').click(); } });
  window.addEventListener('resize', () => { fitView($('top')); makePlots(); showTick(view.tick); });
}

function legend() {
  const e = run.electrodes.map((el, i) => `<span class="key" style="background:${COLORS.electrodes[i + 1]}"></span>${el.name} (${el.potential_V} V)`);
  $('legend').innerHTML = `<span class="key" style="background:${COLORS.robot}"></span>robot` +
    `<span class="key" style="background:${COLORS.path}"></span>nose path` +
    `<span class="key" style="background:${COLORS.contact}"></span>contact` + e.join('');
}

function setup(header) {
  run = header;
  $('title').textContent = `${header.name} (${header.model === '3d' ? '3-D' : '2-D'} electric model)`;
  document.title = `efish view: ${header.name}`;
  $('view3d-choice').hidden = header.model !== '3d';
  legend();
}

function summaryText(s) {
  if (!s || !s.end_reason) return '';
  const c = s.first_contact_s == null ? 'no contact' : `first contact ${s.first_contact_s.toFixed(2)} s`;
  return `${s.end_reason} after ${Number(s.sim_time_s).toFixed(1)} s, ${c}`;
}

// ---------------------------------------------------------------------------------------------
// Replay and live.

async function replay() {
  const r = await fetch('api/run');
  if (!r.ok) throw new Error(`api/run: HTTP ${r.status}`);
  const data = await r.json();
  setup(data);
  series = data.series; outlines = data.outlines; tags = data.tags; contact = data.contact;
  field = data.field;
  $('field-choice').hidden = !field;
  if (field && params.get('field')) $('field').value = params.get('field');
  view.ticks = series.t_s.length;
  $('scrub').max = String(view.ticks - 1);
  $('status').textContent = summaryText(data.summary);
  bounds = sceneBounds();
  fitView($('top'));
  makePlots();
  const t = params.has('t') ? Number(params.get('t')) : 0;
  showTick(tickAt(t));
  if (params.get('view') === '3d' && data.model === '3d') { $('view3d').checked = true; await $('view3d').onchange({ target: $('view3d') }); }
  view.ready = true;
  if (!params.has('snapshot') && !params.has('t')) setPlaying(true);
}

// A live page stays open across runs: after a run's end it closes its stream and opens a new
// one every 0.5 s (the server gone: refused, a network error in the console, nothing else) until
// a run it has not seen answers, the next `--view` run on the same port, drawn from its header on.
let liveRunId = null;
function live() {
  const source = new EventSource('api/live');
  let follow = true;
  $('scrub').addEventListener('input', () => { follow = Number($('scrub').value) >= view.ticks - 1; });
  const again = () => { source.close(); setTimeout(live, 500); };
  source.addEventListener('header', (e) => {
    const h = JSON.parse(e.data);
    if (h.run_id === liveRunId) { again(); return; }  // the run that just ended, still serving
    liveRunId = h.run_id;
    setup(h);
    series = {}; for (const c of h.traces) series[c] = [];
    outlines = []; tags = []; contact = [];
    bounds = null; fieldImage = { kind: null, canvas: null };
    view.ended = false; view.runs = (view.runs || 0) + 1;
    $('status').textContent = 'live';
  });
  source.addEventListener('frame', (e) => {
    const f = JSON.parse(e.data);
    const names = run.traces;
    for (const row of f.rows) {
      names.forEach((c, i) => series[c].push(row[i]));
      outlines.push(null); tags.push(''); contact.push(0);
    }
    const k = series.t_s.length - 1;
    outlines[k] = f.outline; tags[k] = f.tags; contact[k] = f.contact ? 1 : 0;
    // Ticks between events keep the last outline received (drawn until the next).
    for (let i = k - 1; i >= 0 && outlines[i] === null; i--) { outlines[i] = f.outline; tags[i] = f.tags; }
    view.frames++;
    view.ticks = series.t_s.length;
    $('scrub').max = String(view.ticks - 1);
    if (!bounds) {
      bounds = sceneBounds(); fitView($('top'));
      // A page left open keeps its three plots from run to run (the same panels): new data, not
      // new plots; making them is most of a page's cost at a run's start.
      if (plots.length) { refreshPlots(); lastPlotRefresh = performance.now(); } else makePlots();
    }
    if (f.dropped) $('status').textContent = `live (${f.dropped} rows dropped by a slow page)`;
    // The scene follows each event; the plots (every point redrawn) once a second: a page on
    // the run's machine takes its cores from the run.
    if (follow) showTick(k, { plots: false });
    const now = performance.now();
    if (!(now - lastPlotRefresh < 1000)) { refreshPlots(); lastPlotRefresh = now; }
    view.ready = true;
  });
  source.addEventListener('end', (e) => {
    view.ended = true;
    refreshPlots();
    $('status').textContent = `ended: ${summaryText(JSON.parse(e.data))}; waiting for the next run on this port`;
    // The server closes the stream after this event; the error that follows reconnects.
  });
  source.onerror = () => {
    if (!view.ended) $('status').textContent = 'live: connection lost (the run ended or stopped); waiting for the next';
    again();
  };
}

async function main() {
  wireControls();
  for (;;) {  // a live run publishes its page before its first tick
    const mode = (await (await fetch('api/mode')).json()).mode;
    if (mode !== 'none') { view.mode = mode; break; }
    await new Promise((r) => setTimeout(r, 200));
  }
  if (view.mode === 'replay') await replay(); else live();
}

main().catch((e) => { view.errors.push(String(e)); $('status').textContent = `error: ${e.message}`; });
