// The ViRep 3D view: the scene's objects (composed objects grouped by colour), the DLO, the
// gripper, the device ghost, contacts coloured by contact class, the force on the device, the
// composite state, the runs as a timeline and the force over time. One page for a review
// (the document "virep-review/1" embedded in the page) and for the live station ("virep-live/1":
// the scene embedded, frames and status pushed by the station as server-sent events).
// window.virep is the page's read-out for tests and tools.
import * as THREE from 'three';

const CLASS_COLOURS = {
  'V/F': 0xd0312d, 'E/F': 0x1b9e3b, 'V/E': 0x1f5fd6, 'E/E-1': 0xb23bd0,
  'E/E-2': 0x7a2fa8, 'E/V': 0x0fa3b1, 'V/V': 0x8a6d00,
};
const GROUP_COLOURS = [0x8fa9c9, 0xc9a98f, 0x9fc98f, 0xc98fb8, 0xc9c48f, 0x8fc9c4];
const UNGROUPED_COLOUR = 0xa9b1bb;
const DLO_COLOUR = 0xf07c12;
const STATE_COLOURS = [0x3b6fb6, 0x2f9e6e, 0xc0712f, 0x8e4fb4, 0xb43f5a, 0x4b9fb0, 0x7d8b2a, 0x9a6a3a];
const FORCE_SCALE = 0.02;  // m of arrow per N

const $ = (id) => document.getElementById(id);

export const api = {
  ready: false, mode: 'none', frame: -1, frames: 0, sample: -1, state: '', error: '',
  objects: 0, connection: 'none',
};
window.virep = api;

function fail(message) {
  api.error = message;
  $('error').textContent = message;
}

// ---- scene -------------------------------------------------------------------------------

const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio || 1);
renderer.setClearColor(0xf4f5f7);
$('view').appendChild(renderer.domElement);
const world = new THREE.Scene();
const camera = new THREE.PerspectiveCamera(40, 1, 0.001, 100);
camera.up.set(0, 0, 1);  // the scene is z-up (gravity along -z)
world.add(new THREE.HemisphereLight(0xffffff, 0x8a8f99, 1.6));
const sun = new THREE.DirectionalLight(0xffffff, 1.4);
sun.position.set(1, -2, 3);
world.add(sun);

const objectsRoot = new THREE.Group();
objectsRoot.name = 'objects';
world.add(objectsRoot);

function polyhedronMesh(object, colour) {
  const positions = [];
  const edges = [];
  for (const face of object.faces) {
    const v = face.map((i) => object.vertices[i]);
    for (let k = 1; k + 1 < v.length; ++k) positions.push(...v[0], ...v[k], ...v[k + 1]);
    for (let k = 0; k < v.length; ++k) edges.push(...v[k], ...v[(k + 1) % v.length]);
  }
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position', new THREE.Float32BufferAttribute(positions, 3));
  geometry.computeVertexNormals();
  const mesh = new THREE.Mesh(geometry, new THREE.MeshStandardMaterial({ color: colour, flatShading: true,
    roughness: 0.8, metalness: 0.0, polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1 }));
  const lines = new THREE.BufferGeometry();
  lines.setAttribute('position', new THREE.Float32BufferAttribute(edges, 3));
  mesh.add(new THREE.LineSegments(lines, new THREE.LineBasicMaterial({ color: 0x39424d })));
  mesh.name = `object ${object.id} ${object.name}`;
  return mesh;
}

// Composed objects share one colour and one THREE.Group named after the group.
function buildObjects(scene) {
  const groups = new Map();
  for (const object of scene.objects) {
    let parent = objectsRoot;
    let colour = UNGROUPED_COLOUR;
    if (object.group) {
      if (!groups.has(object.group)) {
        const g = new THREE.Group();
        g.name = `group ${object.group}`;
        g.userData.colour = GROUP_COLOURS[groups.size % GROUP_COLOURS.length];
        objectsRoot.add(g);
        groups.set(object.group, g);
      }
      parent = groups.get(object.group);
      colour = parent.userData.colour;
    }
    parent.add(polyhedronMesh(object, colour));
  }
  api.objects = scene.objects.length;
  api.groups = [...groups.keys()];
}

const dloMaterial = new THREE.MeshStandardMaterial({ color: DLO_COLOUR, roughness: 0.6 });
let dloMesh = null;
let dloRadius = 0.004;
const gripper = new THREE.Mesh(new THREE.BoxGeometry(1, 1, 1),
  new THREE.MeshStandardMaterial({ color: 0x2d333b, roughness: 0.5 }));
world.add(gripper);
const ghost = new THREE.Mesh(new THREE.SphereGeometry(1, 16, 12),
  new THREE.MeshBasicMaterial({ color: 0x3a7bd5, transparent: true, opacity: 0.35, depthWrite: false }));
world.add(ghost);
const contactsRoot = new THREE.Group();
world.add(contactsRoot);
const contactGeometry = new THREE.SphereGeometry(1, 12, 8);
const contactMaterials = {};
const forceArrow = new THREE.ArrowHelper(new THREE.Vector3(0, 0, 1), new THREE.Vector3(), 0.1, 0xd0312d);
world.add(forceArrow);

function setDlo(nodes) {
  if (dloMesh) { dloMesh.geometry.dispose(); world.remove(dloMesh); dloMesh = null; }
  if (!nodes || nodes.length < 2) return;
  const points = nodes.map((p) => new THREE.Vector3(...p));
  const curve = new THREE.CatmullRomCurve3(points, false, 'centripetal');
  const geometry = new THREE.TubeGeometry(curve, Math.max(8, 4 * (points.length - 1)), dloRadius, 10, false);
  dloMesh = new THREE.Mesh(geometry, dloMaterial);
  dloMesh.name = 'dlo';
  world.add(dloMesh);
}

function setContacts(contacts, size) {
  while (contactsRoot.children.length) contactsRoot.remove(contactsRoot.children[0]);
  const list = $('contacts');
  list.textContent = '';
  for (const c of contacts || []) {
    const colour = CLASS_COLOURS[c.class] ?? 0x000000;
    contactMaterials[c.class] ??= new THREE.MeshBasicMaterial({ color: colour });
    const m = new THREE.Mesh(contactGeometry, contactMaterials[c.class]);
    m.position.set(...c.p);
    m.scale.setScalar(size);
    contactsRoot.add(m);
    const li = document.createElement('li');
    li.textContent = `${c.class},${c.object}`;
    li.style.color = `#${colour.toString(16).padStart(6, '0')}`;
    list.appendChild(li);
  }
}

function setPose(mesh, pose, scale) {
  mesh.position.set(...pose.p);
  if (pose.q) mesh.quaternion.set(pose.q[1], pose.q[2], pose.q[3], pose.q[0]);
  mesh.scale.copy(scale);
}

// ---- camera: orbit about a target (drag), pan (right drag or shift), zoom (wheel) ---------

const orbit = { target: new THREE.Vector3(), distance: 1, azimuth: -0.9, elevation: 0.55 };
function placeCamera() {
  const ce = Math.cos(orbit.elevation);
  camera.position.set(
    orbit.target.x + orbit.distance * ce * Math.cos(orbit.azimuth),
    orbit.target.y + orbit.distance * ce * Math.sin(orbit.azimuth),
    orbit.target.z + orbit.distance * Math.sin(orbit.elevation));
  camera.lookAt(orbit.target);
  camera.updateMatrixWorld();
  requestRender();
}
function frameScene(box) {
  const sphere = box.getBoundingSphere(new THREE.Sphere());
  orbit.target.copy(sphere.center);
  orbit.distance = Math.max(0.05, sphere.radius) / Math.sin(THREE.MathUtils.degToRad(camera.fov / 2)) * 1.05;
  camera.near = orbit.distance / 1000;
  camera.far = orbit.distance * 100;
  camera.updateProjectionMatrix();
  placeCamera();
}
(function bindOrbit() {
  const el = renderer.domElement;
  let drag = null;
  el.addEventListener('pointerdown', (e) => {
    drag = { x: e.clientX, y: e.clientY, pan: e.button === 2 || e.shiftKey };
    el.setPointerCapture(e.pointerId);
  });
  el.addEventListener('pointerup', () => { drag = null; });
  el.addEventListener('contextmenu', (e) => e.preventDefault());
  el.addEventListener('pointermove', (e) => {
    if (!drag) return;
    const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
    drag.x = e.clientX; drag.y = e.clientY;
    if (drag.pan) {
      const s = orbit.distance / el.clientHeight;
      const right = new THREE.Vector3().setFromMatrixColumn(camera.matrixWorld, 0);
      const up = new THREE.Vector3().setFromMatrixColumn(camera.matrixWorld, 1);
      orbit.target.addScaledVector(right, -dx * s).addScaledVector(up, dy * s);
    } else {
      orbit.azimuth -= dx * 0.008;
      orbit.elevation = THREE.MathUtils.clamp(orbit.elevation + dy * 0.008, -1.5, 1.5);
    }
    placeCamera();
  });
  el.addEventListener('wheel', (e) => {
    e.preventDefault();
    orbit.distance *= Math.exp(e.deltaY * 0.001);
    placeCamera();
  }, { passive: false });
})();

let renderPending = false;
function requestRender() {
  if (renderPending) return;
  renderPending = true;
  requestAnimationFrame(() => { renderPending = false; renderer.render(world, camera); });
}
function resize() {
  const el = $('view');
  renderer.setSize(el.clientWidth, el.clientHeight, false);
  camera.aspect = el.clientWidth / Math.max(1, el.clientHeight);
  camera.updateProjectionMatrix();
  requestRender();
}
window.addEventListener('resize', resize);

/// Screen position (CSS pixels from the page's top left) of a world point, for tests.
api.project = (p) => {
  const v = new THREE.Vector3(...p).project(camera);
  const r = renderer.domElement.getBoundingClientRect();
  return [r.left + (v.x + 1) / 2 * r.width, r.top + (1 - v.y) / 2 * r.height];
};
api.render = () => renderer.render(world, camera);

// ---- frames ------------------------------------------------------------------------------

let sceneSize = 0.1;
function showFrame(f) {
  setDlo(f.nodes);
  const g = sceneSize * 0.035;
  setPose(gripper, f.gripper, new THREE.Vector3(g, g, g * 1.6));
  setPose(ghost, f.device, new THREE.Vector3(g * 0.7, g * 0.7, g * 0.7));
  setContacts(f.contacts, Math.max(dloRadius * 1.6, sceneSize * 0.008));
  const force = new THREE.Vector3(...f.force);
  const magnitude = force.length();
  forceArrow.visible = magnitude > 1e-3;
  if (forceArrow.visible) {
    forceArrow.position.set(...f.gripper.p);
    forceArrow.setDirection(force.clone().normalize());
    const length = Math.min(sceneSize, magnitude * FORCE_SCALE);
    forceArrow.setLength(length, Math.min(length * 0.3, sceneSize * 0.05), Math.min(length * 0.15, sceneSize * 0.025));
  }
  api.sample = f.sample;
  api.state = f.state;
  api.gripper = f.gripper.p;
  api.frameRecording = f.recording === true;
  $('sample').textContent = String(f.sample);
  $('time').textContent = `${f.t.toFixed(3)} s`;
  $('force').textContent = `${magnitude.toFixed(3)} N`;
  $('state').textContent = f.state || 'N';
  requestRender();
}

// ---- review: timeline, runs strip, force plot ---------------------------------------------

let review = null;
let playing = false;

// Index of the last frame at or before `sample` (the first frame for earlier samples).
function frameAt(sample) {
  const frames = review.frames;
  let lo = 0, hi = frames.length - 1;
  while (lo < hi) { const mid = (lo + hi + 1) >> 1; if (frames[mid].sample <= sample) lo = mid; else hi = mid - 1; }
  return lo;
}

function sampleTime(sample) {
  // Frames carry their times; between frames, interpolate by sample index.
  const frames = review.frames;
  const lo = frameAt(sample);
  const a = frames[lo], b = frames[Math.min(lo + 1, frames.length - 1)];
  if (b.sample === a.sample) return a.t;
  return a.t + (b.t - a.t) * (sample - a.sample) / (b.sample - a.sample);
}

function colourOf(state, palette) {
  if (!palette.has(state)) palette.set(state, STATE_COLOURS[palette.size % STATE_COLOURS.length]);
  return `#${palette.get(state).toString(16).padStart(6, '0')}`;
}

function buildRuns() {
  const strip = $('runs');
  const a = review.analysis;
  const t0 = review.frames[0].t, t1 = review.frames[review.frames.length - 1].t;
  const x = (t) => `${(100 * (t - t0) / Math.max(1e-9, t1 - t0)).toFixed(3)}%`;
  const palette = new Map();
  for (const run of a.runs) {
    const d = document.createElement('div');
    d.className = 'run';
    d.style.left = x(sampleTime(run.first));
    d.style.width = `calc(${x(sampleTime(run.last + 1 <= a.samples - 1 ? run.last + 1 : run.last))} - ${x(sampleTime(run.first))})`;
    d.style.background = colourOf(run.state, palette);
    d.textContent = run.state;
    d.title = `${run.state}: samples ${run.first}-${run.last}`;
    strip.appendChild(d);
  }
  const list = $('transitions');
  for (const tr of a.transitions) {
    const s = document.createElement('div');
    s.className = 'skill';
    s.style.left = x(sampleTime(tr.to_first));
    s.textContent = tr.skill || '?';
    strip.appendChild(s);
    const li = document.createElement('li');
    li.textContent = `${tr.from} -> ${tr.to}: ${tr.skill}${tr.valid ? '' : ' (invalid)'}`;
    list.appendChild(li);
  }
  const cursor = document.createElement('div');
  cursor.className = 'cursor';
  cursor.id = 'runs-cursor';
  strip.appendChild(cursor);
  const plotCursor = document.createElement('div');
  plotCursor.className = 'cursor';
  plotCursor.id = 'plot-cursor';
  $('plotwrap').appendChild(plotCursor);
}

// |F| over [t0, t1] into the force plot.
function drawPlot(series, t0, t1) {
  const canvas = $('plot');
  const w = canvas.clientWidth, h = canvas.clientHeight;
  canvas.width = w * (window.devicePixelRatio || 1);
  canvas.height = h * (window.devicePixelRatio || 1);
  const g = canvas.getContext('2d');
  g.scale(canvas.width / w, canvas.height / h);
  g.clearRect(0, 0, w, h);
  if (!series.length) return;
  let fmax = 1e-6;
  for (const s of series) fmax = Math.max(fmax, s[1]);
  g.strokeStyle = '#d0312d';
  g.lineWidth = 1;
  g.beginPath();
  series.forEach(([t, f], i) => {
    const px = (t - t0) / Math.max(1e-9, t1 - t0) * w, py = h - 4 - (f / fmax) * (h - 16);
    if (i === 0) g.moveTo(px, py); else g.lineTo(px, py);
  });
  g.stroke();
  g.fillStyle = '#5b6571';
  g.fillText(`|F| on the device, max ${fmax.toFixed(2)} N`, 6, 11);
}
const drawReviewPlot = () => drawPlot(review.force, review.frames[0].t, review.frames[review.frames.length - 1].t);

function setFrame(i) {
  if (!review) return;
  i = Math.max(0, Math.min(review.frames.length - 1, Math.round(i)));
  api.frame = i;
  const f = review.frames[i];
  showFrame(f);
  $('scrub').value = String(i);
  const t0 = review.frames[0].t, t1 = review.frames[review.frames.length - 1].t;
  const left = `${(100 * (f.t - t0) / Math.max(1e-9, t1 - t0)).toFixed(3)}%`;
  $('runs-cursor').style.left = left;
  $('plot-cursor').style.left = left;
}
api.setFrame = setFrame;
api.frameData = (i) => review.frames[i];
/// Centroid of each object's vertices (world), for tests.
api.objectCentres = () => review.scene.objects.map((o) => {
  const c = [0, 1, 2].map((k) => o.vertices.reduce((s, v) => s + v[k], 0) / o.vertices.length);
  return { id: o.id, centre: c };
});
/// The last frame at or before `sample`.
api.setSample = (sample) => setFrame(frameAt(sample));

function play() {
  playing = !playing;
  $('play').textContent = playing ? 'pause' : 'play';
  if (!playing) return;
  if (api.frame >= review.frames.length - 1) setFrame(0);
  const startWall = performance.now(), startT = review.frames[api.frame].t;
  const step = () => {
    if (!playing) return;
    const t = startT + (performance.now() - startWall) / 1000;
    let i = api.frame;
    while (i + 1 < review.frames.length && review.frames[i + 1].t <= t) ++i;
    if (i !== api.frame) setFrame(i);
    if (i >= review.frames.length - 1) { play(); return; }
    requestAnimationFrame(step);
  };
  requestAnimationFrame(step);
}

function sceneBox(scene, frames) {
  const box = new THREE.Box3();
  for (const o of scene.objects) for (const v of o.vertices) box.expandByPoint(new THREE.Vector3(...v));
  for (const f of frames) {
    for (const p of f.nodes) box.expandByPoint(new THREE.Vector3(...p));
    box.expandByPoint(new THREE.Vector3(...f.gripper.p));
  }
  return box;
}

function legend() {
  const el = $('legend');
  el.innerHTML = '<div class="label">contact classes</div>';
  for (const [name, colour] of Object.entries(CLASS_COLOURS)) {
    const s = document.createElement('div');
    s.innerHTML = `<span style="background:#${colour.toString(16).padStart(6, '0')}"></span>${name}`;
    el.appendChild(s);
  }
}

function startReview(doc) {
  if (doc.format !== 'virep-review/1') throw new Error(`not a review document: ${doc.format}`);
  if (!doc.frames.length) throw new Error('the review has no frames');
  review = doc;
  api.mode = 'review';
  api.frames = doc.frames.length;
  api.runs = doc.analysis.runs.map((r) => r.state);
  $('mode').textContent = 'review';
  $('conn').textContent = 'file';
  $('title').textContent = `${doc.demo} on ${doc.scene.name}`;
  document.title = `ViRep review: ${doc.demo}`;
  dloRadius = Math.max(doc.scene.dlo.radius, 1e-3);
  buildObjects(doc.scene);
  const box = sceneBox(doc.scene, doc.frames);
  sceneSize = box.getSize(new THREE.Vector3()).length();
  resize();
  frameScene(box);
  buildRuns();
  drawReviewPlot();
  legend();
  const scrub = $('scrub');
  scrub.max = String(doc.frames.length - 1);
  scrub.addEventListener('input', () => setFrame(Number(scrub.value)));
  $('play').addEventListener('click', play);
  window.addEventListener('resize', drawReviewPlot);
  setFrame(0);
  api.ready = true;
}

// ---- live: frames and the station's status pushed by the station (server-sent events) -----

const STALE_AFTER = 2.5;  // s without any event: the connection is shown as stale

function setConnection(state) {
  api.connection = state;
  const el = $('conn');
  el.textContent = state;
  el.className = state === 'connected' ? 'ok' : 'lost';
}

function showStatus(s) {
  api.status = s;
  $('recording').textContent = s.recording ? `recording (${s.demonstration})` : (s.phase || 'idle');
  $('forces').textContent = s.forces_enabled ? 'enabled' : 'off';
  $('watchdog').textContent = s.safety;
  $('passivity').textContent = s.passivity_active ? `active (${s.passivity_periods} periods)` : `idle (${s.passivity_periods} periods)`;
  if (s.message && s.message !== api.stationMessage) $('control-msg').textContent = s.message;
  api.stationMessage = s.message;
}

// The runs strip of a live demonstration grows with it (raw selected states of the recorded
// frames; tremor is removed by the analysis at the end). A new recording starts it over.
const live = { runs: [], force: [], recording: false, t0: 0, t: 0 };
function addLive(f) {
  const starts = f.recording && !live.recording;
  live.recording = f.recording;
  if (!f.recording) return;
  if (starts) { live.runs = []; live.force = []; live.t0 = f.t; }
  live.force.push([f.t, Math.hypot(...f.force)]);
  live.t = f.t;
  const last = live.runs[live.runs.length - 1];
  if (!last || last.state !== f.state) live.runs.push({ state: f.state, t0: f.t, t1: f.t });
  else last.t1 = f.t;
  api.liveRuns = live.runs.map((r) => r.state);
}
function drawLiveRuns() {
  const strip = $('runs');
  strip.textContent = '';
  const span = Math.max(1e-3, live.t - live.t0);
  const palette = new Map();
  for (const r of live.runs) {
    const d = document.createElement('div');
    d.className = 'run';
    d.style.left = `${100 * (r.t0 - live.t0) / span}%`;
    d.style.width = `${Math.max(0.2, 100 * (r.t1 - r.t0) / span)}%`;
    d.style.background = colourOf(r.state || 'N', palette);
    d.textContent = r.state || 'N';
    strip.appendChild(d);
  }
}

// ---- live controls: demonstrations and the virtual device ----------------------------------

async function post(pathName, body) {
  try {
    const r = await fetch(`${pathName}${location.search}`, {
      method: 'POST', headers: { 'Content-Type': 'application/json', 'X-Virep': '1' },
      body: typeof body === 'string' ? body : JSON.stringify(body) });
    const j = await r.json().catch(() => ({}));
    return { status: r.status, text: j.ok || j.error || '' };
  } catch (e) {
    return { status: 0, text: String(e) };
  }
}

function updateButtons(controls) {
  const phase = api.status ? api.status.phase : 'connecting';
  const recording = phase === 'recording';
  const idle = ['session open', 'stored', 'aborted', 'failed'].includes(phase);
  $('btn-start').disabled = !(controls.start && idle && api.connection === 'connected');
  $('btn-scene').disabled = !(controls.start && idle && api.connection === 'connected');
  $('btn-stop').disabled = !recording;
  $('btn-abort').disabled = !recording;
}

function bindControls(controls) {
  for (const command of ['start', 'stop', 'abort']) {
    $(`btn-${command}`).addEventListener('click', async () => {
      const r = await post('api/control', { command });
      api.lastControl = r;
      $('control-msg').textContent = `${command}: ${r.text || r.status}`;
    });
  }
  if (controls.start) {
    // Another scene for this station: a file of the operator's (virep-scene/1).
    $('scene-open').hidden = false;
    $('btn-scene').addEventListener('click', async () => {
      const file = $('scene-file').files[0];
      if (!file) { $('control-msg').textContent = 'choose a scene file first'; return; }
      const r = await post('api/scene', await file.text());
      api.lastControl = r;
      $('control-msg').textContent = `open scene: ${r.text || r.status}`;
    });
  }
  if (!controls.virtual_device) return;
  $('vdev').hidden = false;
  const held = new Set();
  let grip = true, moving = false;
  const keys = 'wasdrfqe';
  window.addEventListener('keydown', (e) => {
    if (e.target instanceof HTMLInputElement) return;
    const k = e.key.toLowerCase();
    if (k === 'g' && !e.repeat) { grip = !grip; $('grip').textContent = grip ? 'closed' : 'open'; moving = true; }
    if (keys.includes(k)) held.add(k);
    if (e.shiftKey) held.add('shift');
  });
  window.addEventListener('keyup', (e) => {
    held.delete(e.key.toLowerCase());
    if (!e.shiftKey) held.delete('shift');
  });
  window.addEventListener('blur', () => held.clear());
  // Camera-relative: forward is the view direction on the horizontal plane.
  setInterval(async () => {
    const on = (k) => (held.has(k) ? 1 : 0);
    const any = [...keys].some((k) => held.has(k));
    if (!any && !moving) return;
    moving = any;
    const forward = new THREE.Vector3();
    camera.getWorldDirection(forward);
    forward.z = 0;
    if (forward.lengthSq() < 1e-9) forward.set(1, 0, 0);
    forward.normalize();
    const right = new THREE.Vector3().crossVectors(forward, new THREE.Vector3(0, 0, 1));
    const speed = held.has('shift') ? 0.08 : 0.03;
    const v = forward.multiplyScalar(speed * (on('w') - on('s')))
      .addScaledVector(right, speed * (on('d') - on('a')))
      .add(new THREE.Vector3(0, 0, speed * (on('r') - on('f'))));
    const w = [0, 0, 0.8 * (on('q') - on('e'))];
    const r = await post('api/device', { v: [v.x, v.y, v.z], w, grip });
    api.lastDevice = r;
  }, 50);
}

function startLive(doc) {
  api.mode = 'live';
  $('mode').textContent = 'live';
  $('title').textContent = `${doc.station || 'station'} on ${doc.scene.name}`;
  document.title = `ViRep live: ${doc.scene.name}`;
  $('station').hidden = false;
  $('review-controls').hidden = true;
  dloRadius = Math.max(doc.scene.dlo.radius, 1e-3);
  buildObjects(doc.scene);
  const box = sceneBox(doc.scene, []);
  sceneSize = box.getSize(new THREE.Vector3()).length();
  resize();
  frameScene(box);
  legend();
  api.framesShown = 0;
  let latest = null, lastEvent = performance.now();
  const events = new EventSource(`events${location.search}`);  // the token rides along
  const heard = () => { lastEvent = performance.now(); if (api.connection !== 'connected') setConnection('connected'); };
  events.onopen = heard;
  events.onerror = () => setConnection('lost: reconnecting');
  events.addEventListener('hello', (e) => {
    heard();
    // Another scene behind the same address (a new session): start over with it.
    if (JSON.parse(e.data).scene_sha256 !== doc.scene.sha256) location.reload();
  });
  events.addEventListener('ping', heard);
  const controls = doc.controls || { start: false, virtual_device: false };
  api.controls = controls;
  bindControls(controls);
  events.addEventListener('status', (e) => { heard(); showStatus(JSON.parse(e.data)); updateButtons(controls); });
  api.framesReceived = 0;
  // Every frame counts for the runs strip; only the newest is drawn (a slow screen drops frames).
  events.addEventListener('frame', (e) => {
    heard();
    latest = JSON.parse(e.data);
    addLive(latest);
    api.framesReceived += 1;
  });
  // ?fps=N caps the drawing rate (a machine that renders in software, or a slow link).
  const fps = Math.min(120, Math.max(1, Number(new URLSearchParams(location.search).get('fps')) || 60));
  let lastDraw = 0;
  const draw = (now) => {
    if (latest !== null && now - lastDraw >= 1000 / fps - 1) {
      showFrame(latest);
      latest = null;
      lastDraw = now;
      api.framesShown += 1;
    }
    requestAnimationFrame(draw);
  };
  requestAnimationFrame(draw);
  setInterval(() => {
    if (api.connection === 'connected' && performance.now() - lastEvent > STALE_AFTER * 1000) {
      setConnection('lost: no data');
    }
    if (live.runs.length) {
      drawLiveRuns();
      drawPlot(live.force, live.t0, live.t);
    }
  }, 250);
  setConnection('connecting');
  api.ready = true;
}

function main() {
  const text = $('virep-data').textContent.trim();
  if (!text || text.startsWith('{{')) {
    fail('no document in this page');
    return;
  }
  const doc = JSON.parse(text);
  if (doc.format === 'virep-live/1') startLive(doc);
  else startReview(doc);
}

try {
  main();
} catch (e) {
  fail(String(e && e.stack || e));
}
