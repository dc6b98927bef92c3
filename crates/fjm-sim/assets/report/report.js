// fjm report.html: the replay (three.js) and the plots (uPlot) from the embedded data.
// The page state is window.fjmReport (see docs/report.md): ready, seek(t), frame, time,
// bodyPoses(run), play(), pause().
const D = JSON.parse(document.getElementById('fjm-data').textContent);
const src = id => document.getElementById(id).textContent;
const blobUrl = s => URL.createObjectURL(new Blob([s], { type: 'text/javascript' }));
const coreUrl = blobUrl(src('three-core'));
const moduleUrl = blobUrl(src('three-module').replaceAll('"./three.core.min.js"', JSON.stringify(coreUrl)));
const orbitUrl = blobUrl(src('three-orbit').replaceAll("from 'three'", 'from ' + JSON.stringify(moduleUrl)));
const THREE = await import(moduleUrl);
const { OrbitControls } = await import(orbitUrl);

const bytes = b => Uint8Array.from(atob(b), c => c.charCodeAt(0)).buffer;
const f64 = b => new Float64Array(bytes(b));
const f32 = b => new Float32Array(bytes(b));
const PALETTE = ['#1f77b4', '#d62728', '#2ca02c', '#ff7f0e', '#9467bd', '#8c564b', '#e377c2', '#17becf', '#7f7f7f', '#bcbd22'];
const color = i => PALETTE[i % PALETTE.length];
const nv = D.joints.length, nb = D.scene.bodies.length;

// ---- replay state ----
const runs = D.runs.map(r => ({
  label: r.label, status: r.status, divergedAt: r.diverged_at, samples: r.samples,
  t: f64(r.t), q: f64(r.q), poses: f64(r.poses), posesDes: f64(r.poses_des), defl: f64(r.deflection),
}));
const tEnd = D.t_end;
const state = { time: 0, playing: false, speed: 1, views: [] };

// ---- scene ----
const meshGeoms = D.scene.meshes.map(m => {
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(f32(m), 3));
  g.computeVertexNormals();
  return g;
});
function geometryOf(kind, dims, mesh) {
  let g;
  if (kind === 'box') g = new THREE.BoxGeometry(dims[0], dims[1], dims[2]);
  else if (kind === 'sphere') g = new THREE.SphereGeometry(dims[0], 24, 16);
  else if (kind === 'cylinder') { g = new THREE.CylinderGeometry(dims[0], dims[0], dims[1], 24); g.rotateX(Math.PI / 2); }
  else if (kind === 'mesh') { g = meshGeoms[mesh].clone(); g.scale(dims[0], dims[1], dims[2]); }
  return g;
}
const extent = new THREE.Box3();
function buildRobot(scene, ghost) {
  const base = new THREE.Group();
  scene.add(base);
  const bodies = D.scene.bodies.map(name => { const g = new THREE.Group(); g.name = name; g.matrixAutoUpdate = false; scene.add(g); return g; });
  const mats = [];
  for (const s of D.scene.shapes) {
    const c = new THREE.Color(s.rgba[0], s.rgba[1], s.rgba[2]);
    const m = ghost
      ? new THREE.MeshStandardMaterial({ color: 0x4488ff, transparent: true, opacity: 0.22, depthWrite: false })
      : new THREE.MeshStandardMaterial({ color: c, transparent: s.rgba[3] < 1, opacity: s.rgba[3], metalness: 0.1, roughness: 0.6 });
    const mesh = new THREE.Mesh(geometryOf(s.kind, s.dims, s.mesh), m);
    mesh.position.fromArray(s.pos);
    mesh.quaternion.fromArray(s.quat);
    (s.body === null ? base : bodies[s.body]).add(mesh);
    if (!ghost && s.body !== null) mats.push({ body: s.body, mat: m, base: c.clone() });
  }
  return { bodies, mats };
}
const RED = new THREE.Color(0xff1a1a);
function setPose(robot, poses, f) {
  const m = new THREE.Matrix4(), p = new THREE.Vector3(), q = new THREE.Quaternion(), one = new THREE.Vector3(1, 1, 1);
  robot.bodies.forEach((g, i) => {
    const o = (f * nb + i) * 7;
    p.set(poses[o], poses[o + 1], poses[o + 2]);
    q.set(poses[o + 3], poses[o + 4], poses[o + 5], poses[o + 6]);
    g.matrix.copy(m.compose(p, q, one));
    g.matrixWorldNeedsUpdate = true;
  });
}
function makeView(run, container) {
  const box = document.createElement('div');
  box.className = 'view';
  box.innerHTML = `<div class="view-title">${run.label} <span class="status ${run.status === 'ok' ? 'ok' : 'bad'}">${run.status}</span></div>`;
  container.appendChild(box);
  const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
  box.appendChild(renderer.domElement);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0xf4f5f7);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x8899aa, 2.2));
  const sun = new THREE.DirectionalLight(0xffffff, 1.8);
  sun.position.set(2, -3, 4);
  scene.add(sun);
  const grid = new THREE.GridHelper(2, 20, 0xb8bcc4, 0xdde0e5);
  grid.rotateX(Math.PI / 2);
  scene.add(grid);
  scene.add(new THREE.AxesHelper(0.15));
  const robot = buildRobot(scene, false);
  const ghost = buildRobot(scene, true);
  for (const o of D.scene.obstacles) {
    const mat = new THREE.MeshStandardMaterial({ color: 0xb07030, transparent: true, opacity: 0.55 });
    let mesh;
    if (o.kind === 'plane') {
      mesh = new THREE.Mesh(new THREE.PlaneGeometry(4, 4), mat);
      mat.side = THREE.DoubleSide;
      mesh.quaternion.setFromUnitVectors(new THREE.Vector3(0, 0, 1), new THREE.Vector3(...o.dims).normalize());
    } else {
      mesh = new THREE.Mesh(geometryOf(o.kind, o.dims), mat);
      mesh.quaternion.fromArray(o.quat);
    }
    mesh.position.fromArray(o.pos);
    mesh.name = 'obstacle ' + o.name;
    scene.add(mesh);
  }
  const camera = new THREE.PerspectiveCamera(40, 1, 0.01, 100);
  camera.up.set(0, 0, 1);
  const controls = new OrbitControls(camera, renderer.domElement);
  const v = { run, renderer, scene, robot, ghost, camera, controls, box, frame: 0 };
  controls.addEventListener('change', () => { syncCameras(v); renderAll(); });
  return v;
}
function frameAt(run, t) {
  // The last frame at or before t (binary search).
  let lo = 0, hi = run.t.length - 1;
  if (hi < 0) return -1;
  if (t >= run.t[hi]) return hi;
  while (lo < hi) { const mid = (lo + hi + 1) >> 1; if (run.t[mid] <= t) lo = mid; else hi = mid - 1; }
  return lo;
}
function applyFrame(v) {
  const f = frameAt(v.run, state.time);
  if (f < 0) return;
  v.frame = f;
  setPose(v.robot, v.run.poses, f);
  setPose(v.ghost, v.run.posesDes, f);
  for (const m of v.robot.mats) {
    const j = D.scene.body_dof[m.body];
    const d = Math.abs(v.run.defl[f * nv + j]);
    const max = D.deflection_max[j];
    m.mat.color.copy(m.base).lerp(RED, max > 0 ? Math.min(1, d / max) : 0);
  }
}
function renderAll() { for (const v of state.views) v.renderer.render(v.scene, v.camera); }
let syncing = false;
function syncCameras(src) {
  if (syncing) return;
  syncing = true;
  for (const v of state.views) if (v !== src) { v.camera.position.copy(src.camera.position); v.controls.target.copy(src.controls.target); v.controls.update(); }
  syncing = false;
}
function layout() {
  const views = document.getElementById('views');
  const w = Math.max(200, views.clientWidth);
  const per = state.views.length > 1 ? Math.floor((w - 12 * (state.views.length - 1)) / Math.min(state.views.length, 2)) : w;
  for (const v of state.views) {
    const h = Math.round(Math.min(per * 0.62, 520));
    v.renderer.setSize(per, h);
    v.camera.aspect = per / h;
    v.camera.updateProjectionMatrix();
  }
  renderAll();
}

// ---- controls ----
const ui = document.getElementById('replay-ui');
ui.innerHTML = `<button id="play" type="button">▶ play</button>
<input id="slider" type="range" min="0" max="${tEnd}" step="${tEnd / 1000 || 0.001}" value="0">
<span id="time">t = 0.000 s</span>
<label>speed <select id="speed"><option>0.1</option><option>0.25</option><option>0.5</option><option selected>1</option><option>2</option><option>4</option></select>×</label>
<label><input id="ghost" type="checkbox" checked> desired motion (ghost)</label>`;
const $ = id => document.getElementById(id);
function updateDeflection() {
  const el = $('deflection');
  let html = '<table class="defl"><tr><th>deflection r·θm − q [rad]</th>' + D.joints.map(j => `<th>${j}</th>`).join('') + '</tr>';
  for (const v of state.views) {
    html += `<tr><th>${v.run.label}</th>` + D.joints.map((_, i) => {
      const d = v.run.defl[v.frame * nv + i], max = D.deflection_max[i];
      const a = max > 0 ? Math.min(1, Math.abs(d) / max) : 0;
      return `<td style="background: rgba(255,26,26,${(0.75 * a).toFixed(3)})">${d.toExponential(2)}</td>`;
    }).join('') + '</tr>';
  }
  el.innerHTML = html + `</table><p class="hint">Links turn red with |deflection| (full red: the largest |deflection| of that joint in the run${D.runs.length > 1 ? 's' : ''}). Replay: ${runs[0].t.length} frames (at most ${D.replay.fps} per simulated second), no interpolation.</p>`;
}
function seek(t) {
  state.time = Math.min(Math.max(0, t), tEnd);
  for (const v of state.views) applyFrame(v);
  $('slider').value = state.time;
  $('time').textContent = `t = ${state.time.toFixed(3)} s`;
  updateDeflection();
  renderAll();
  markCharts();
}
let last = null;
function tick(now) {
  if (!state.playing) { last = null; return; }
  if (last !== null) {
    let t = state.time + (now - last) / 1000 * state.speed;
    if (t >= tEnd) { t = tEnd; pause(); }
    seek(t);
  }
  last = now;
  if (state.playing) requestAnimationFrame(tick);
}
function play() { if (state.time >= tEnd) seek(0); state.playing = true; $('play').textContent = '❚❚ pause'; requestAnimationFrame(tick); }
function pause() { state.playing = false; $('play').textContent = '▶ play'; }
$('play').onclick = () => (state.playing ? pause() : play());
$('slider').oninput = e => { pause(); seek(parseFloat(e.target.value)); };
$('speed').onchange = e => { state.speed = parseFloat(e.target.value); };
$('ghost').onchange = e => { for (const v of state.views) v.ghost.bodies.forEach(b => (b.visible = e.target.checked)); renderAll(); };

// ---- views ----
const viewsEl = document.getElementById('views');
if (runs.length > 1) viewsEl.classList.add('grid');
for (const r of runs) state.views.push(makeView(r, viewsEl));
// Camera: look at the centre of everything the robot sweeps.
for (const v of state.views) {
  for (let f = 0; f < v.run.t.length; f += Math.max(1, Math.floor(v.run.t.length / 20))) {
    state.time = v.run.t[f]; applyFrame(v); v.scene.updateMatrixWorld(true);
    for (const b of v.robot.bodies.concat(v.ghost.bodies)) extent.expandByObject(b);
  }
}
state.time = 0;
{
  const c = new THREE.Vector3(), s = new THREE.Vector3();
  extent.getCenter(c); extent.getSize(s);
  const r = Math.max(0.2, s.length() / 2);
  for (const v of state.views) {
    v.controls.target.copy(c);
    v.camera.position.set(c.x + 2.1 * r, c.y - 0.9 * r, c.z + 0.7 * r);
    v.camera.near = r / 100; v.camera.far = r * 100; v.camera.updateProjectionMatrix();
    v.controls.update();
  }
}
window.addEventListener('resize', layout);

// ---- plots ----
const charts = [];
function markCharts() { for (const u of charts) u.redraw(false, false); }
function wheelZoomPan() {
  return {
    hooks: {
      ready: u => {
        const over = u.over;
        over.addEventListener('wheel', e => {
          e.preventDefault();
          const { left } = u.cursor, x = u.posToVal(left, 'x');
          const [a, b] = [u.scales.x.min, u.scales.x.max], k = e.deltaY < 0 ? 0.8 : 1.25;
          u.setScale('x', { min: x - (x - a) * k, max: x + (b - x) * k });
        }, { passive: false });
        over.addEventListener('mousedown', e => {
          if (!e.shiftKey) return;
          e.stopPropagation(); e.preventDefault();
          const x0 = e.clientX, a = u.scales.x.min, b = u.scales.x.max, pxPer = (b - a) / u.bbox.width * (window.devicePixelRatio || 1);
          const move = ev => { const dx = (ev.clientX - x0) * pxPer; u.setScale('x', { min: a - dx, max: b - dx }); };
          const up = () => { document.removeEventListener('mousemove', move); document.removeEventListener('mouseup', up); };
          document.addEventListener('mousemove', move); document.addEventListener('mouseup', up);
        }, true);
        over.addEventListener('click', e => { if (!e.shiftKey && u.select.width === 0) { pause(); seek(u.posToVal(u.cursor.left, 'x')); } });
      },
      draw: u => {
        const x = Math.round(u.valToPos(state.time, 'x', true));
        const ctx = u.ctx;
        ctx.save(); ctx.strokeStyle = '#000a'; ctx.lineWidth = 1; ctx.setLineDash([4, 3]);
        ctx.beginPath(); ctx.moveTo(x, u.bbox.top); ctx.lineTo(x, u.bbox.top + u.bbox.height); ctx.stroke(); ctx.restore();
      },
    },
  };
}
const chartsEl = document.getElementById('charts');
for (const p of D.plots) {
  const x = Array.from(f64(p.x));
  const data = [x];
  const series = [{ label: 't [s]', value: (u, v) => (v == null ? '–' : v.toFixed(4)) }];
  const bands = [];
  const fix = a => Array.from(a, v => (Number.isFinite(v) && (!p.log || v > 0) ? v : null));
  const owner = [];
  p.series.forEach((s, si) => {
    const col = color(s.color);
    data.push(fix(f32(s.mid)));
    series.push({ label: s.label, stroke: col, width: s.dash ? 1 : 1.5, dash: s.dash ? [5, 4] : undefined, value: (u, v) => (v == null ? '–' : v.toExponential(3)) });
    const mid = data.length - 1;
    owner.push(si);
    if (s.lo && s.hi) {
      data.push(fix(f32(s.hi))); series.push({ label: s.label + ' max', stroke: col + '00', width: 0, band: true });
      data.push(fix(f32(s.lo))); series.push({ label: s.label + ' min', stroke: col + '00', width: 0, band: true });
      bands.push({ series: [mid + 1, mid + 2], fill: col + '33' });
      series[mid].bandOf = [mid + 1, mid + 2];
    }
  });
  const box = document.createElement('div');
  box.className = 'chart';
  chartsEl.appendChild(box);
  const width = Math.max(320, Math.min(chartsEl.clientWidth, 1100));
  const opts = {
    title: p.title + (p.per_bucket > 1 ? ` (${p.per_bucket} samples per point: mean, band min/max)` : ''),
    width, height: 240,
    scales: { x: { time: false }, y: p.log ? { distr: 3 } : {} },
    axes: [{ label: 't [s]' }, { label: p.ylabel, size: 70 }],
    series, bands,
    cursor: { drag: { x: true, y: false } },
    plugins: [wheelZoomPan()],
    hooks: {
      setSeries: [(u, i, o) => {
        const b = u.series[i] && u.series[i].bandOf;
        if (b && o && 'show' in o) for (const j of b) if (u.series[j].show !== o.show) u.setSeries(j, { show: o.show });
      }],
    },
  };
  const u = new uPlot(opts, data, box);
  // The band edges have no legend entry of their own (the line's entry toggles them).
  u.root.querySelectorAll('.u-legend .u-series').forEach((el, i) => { if (series[i] && series[i].band) el.style.display = 'none'; });
  charts.push(u);
}

layout();
seek(0);
function bodyPoses(k = 0) {
  // What the page draws: each body's world matrix (column-major, 16 numbers).
  const v = state.views[k];
  v.scene.updateMatrixWorld(true);
  return v.robot.bodies.map(g => ({ name: g.name, matrix: Array.from(g.matrixWorld.elements) }));
}
window.fjmReport = {
  ready: true, data: D, seek, play, pause,
  get time() { return state.time; },
  frames: () => state.views.map(v => ({ run: v.run.label, frame: v.frame, sample: v.run.samples[v.frame], t: v.run.t[v.frame] })),
  bodyPoses,
  charts: () => charts.length,
  canvases: () => state.views.length,
};
// Test hook: report.html#selftest=FRACTION seeks to FRACTION·T and writes the state into
// <pre id="fjm-selftest"> (for a headless browser's --dump-dom); #t=SECONDS just seeks.
const h = new URLSearchParams(location.hash.slice(1));
if (h.has('t')) seek(parseFloat(h.get('t')));
function canvasStats(c) {
  // Pixels that differ from the corner's (the background), and a hash of all of them.
  const cv = document.createElement('canvas');
  cv.width = c.width; cv.height = c.height;
  const ctx = cv.getContext('2d');
  ctx.drawImage(c, 0, 0);
  const d = ctx.getImageData(0, 0, c.width, c.height).data;
  let nonBackground = 0, hash = 0;
  for (let i = 0; i < d.length; i += 4) {
    if (Math.abs(d[i] - d[0]) + Math.abs(d[i + 1] - d[1]) + Math.abs(d[i + 2] - d[2]) > 24) nonBackground++;
    hash = (Math.imul(hash, 31) + d[i] + 7 * d[i + 1] + 13 * d[i + 2]) >>> 0;
  }
  return { width: c.width, height: c.height, non_background: nonBackground, hash };
}
if (h.has('selftest')) {
  const out = { charts: charts.length, canvases: document.querySelectorAll('#views canvas').length, ready_ms: performance.now(), errors: null, steps: [] };
  for (const frac of [0, parseFloat(h.get('selftest'))]) {
    seek(frac * tEnd);
    out.steps.push({
      time: state.time, frames: window.fjmReport.frames(), poses: state.views.map((_, k) => bodyPoses(k)),
      pixels: state.views.map(v => canvasStats(v.renderer.domElement)),
    });
  }
  out.errors = window.fjmErrors;
  const pre = document.createElement('pre');
  pre.id = 'fjm-selftest';
  pre.textContent = JSON.stringify(out);
  document.body.appendChild(pre);
}
document.body.dataset.ready = '1';
