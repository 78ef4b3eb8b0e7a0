// apfplan view: renderer, camera, controls, time, readouts and the inspection object.

const container = document.getElementById('view');
const renderer = new THREE.WebGLRenderer({ antialias: true });
renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
renderer.setSize(window.innerWidth, window.innerHeight);
container.appendChild(renderer.domElement);

const scene = new THREE.Scene();
scene.background = new THREE.Color(0xf4f6f8);
scene.add(new THREE.HemisphereLight(0xffffff, 0x8d7c6a, 1.0));
// Light from the south-west, fairly low, so that slopes and faces read apart.
const sun = new THREE.DirectionalLight(0xffffff, 2.4);
sun.position.set(-0.8, -0.6, 0.7);
scene.add(sun);
scene.add(world);

const camera = new THREE.PerspectiveCamera(45, window.innerWidth / window.innerHeight, diagonal / 2000, diagonal * 20);
const controls = new OrbitControls(camera, renderer.domElement);
controls.enableDamping = false;
controls.screenSpacePanning = true;

buildSpace();
buildStatic();
buildMission();
buildPlans();
buildTimeSeries();

let needsRender = true;
const requestRender = () => { needsRender = true; };
controls.addEventListener('change', requestRender);

// Cameras: all look at the space's centre from far enough to see all of it.
function centre() {
  const c = new THREE.Vector3().addVectors(spaceMin, spaceMax).multiplyScalar(0.5);
  c.z *= world.scale.z;
  return c;
}
// The camera looks at the space's centre from `dir`, just far enough that every corner of the
// space (heights exaggerated as shown) is in view with a margin: for each corner, the distance
// at which its offset across the view fits the half-angle, vertically and horizontally.
function view(kind) {
  const c = centre();
  const size = spaceSize.clone();
  size.z *= world.scale.z;
  const dir = (kind === 'top' ? new THREE.Vector3(0, -1e-3, 1)
    : kind === 'side' ? new THREE.Vector3(0, -1, 0.02)
      : new THREE.Vector3(-0.55, -1, 0.75)).normalize();
  const right = new THREE.Vector3().crossVectors(camera.up, dir).normalize();
  const up = new THREE.Vector3().crossVectors(dir, right);
  const margin = 0.88;
  const tanV = Math.tan((camera.fov * Math.PI) / 360) * margin;
  const tanH = tanV * camera.aspect;
  let dist = 0;
  for (let i = 0; i < 8; i++) {
    const o = new THREE.Vector3(
      (i & 1 ? 0.5 : -0.5) * size.x, (i & 2 ? 0.5 : -0.5) * size.y, (i & 4 ? 0.5 : -0.5) * size.z);
    const along = o.dot(dir);
    dist = Math.max(dist, along + Math.abs(o.dot(up)) / tanV, along + Math.abs(o.dot(right)) / tanH);
  }
  camera.position.copy(c).addScaledVector(dir, dist);
  controls.target.copy(c);
  camera.lookAt(c);
  controls.update();
  for (const b of ['top', 'side', 'free']) { document.getElementById('cam-' + b).classList.toggle('on', b === kind); }
  requestRender();
}
for (const b of ['top', 'side', 'free']) { document.getElementById('cam-' + b).addEventListener('click', () => view(b)); }

// Colour mode and legend.
const legend = document.getElementById('legend');
const colourSelect = document.getElementById('colour');
function setColour(mode) {
  colourSelect.value = mode;
  colourPlans(mode);
  legend.innerHTML = legendHtml(mode);
  requestRender();
}
colourSelect.addEventListener('change', () => setColour(colourSelect.value));

// Height exaggeration (terrain scenes): the whole scene is stretched in z about z = 0.
const exaggeration = document.getElementById('exaggeration');
if (!(DATA.ground && DATA.ground.kind === 'terrain')) { document.getElementById('exaggeration-group').style.display = 'none'; }
exaggeration.addEventListener('input', () => {
  world.scale.z = Number(exaggeration.value);
  document.getElementById('exaggeration-value').textContent = exaggeration.value;
  requestRender();
});

// Time: every series, plans included, on one clock.
const spans = [...DATA.plans, ...DATA.uavs, ...DATA.movers].map((s) => [s.t[0], s.t[s.t.length - 1]]);
const tMin = spans.length ? Math.min(...spans.map((s) => s[0])) : 0;
const tMax = spans.length ? Math.max(...spans.map((s) => s[1])) : 0;
const TRAIL_S = Math.max(5, (tMax - tMin) / 20);
const slider = document.getElementById('time');
slider.min = String(tMin);
slider.max = String(tMax);
slider.step = 'any';
const readout = document.getElementById('readout');
// Many UAVs: the readout takes a row of its own below the slider, in columns.
if (DATA.uavs.length > 3) { document.getElementById('timebar').classList.add('wide'); }
let now = tMin;

function speedOf(series, i, s) {
  if (series.v) { const v = lerp3(series.v, i, s); return Math.hypot(v[0], v[1], v[2]); }
  if (series.speed) { return lerp1(series.speed, i, s); }
  const j = Math.min(i + 1, series.p.length - 1);
  if (j === i) { return 0; }
  const a = series.p[i];
  const b = series.p[j];
  return Math.hypot(b[0] - a[0], b[1] - a[1], b[2] - a[2]) / (series.t[j] - series.t[i]);
}
function controlOf(series, i, s) {
  if (series.u && Array.isArray(series.u[0])) { const u = lerp3(series.u, i, s); return Math.hypot(u[0], u[1], u[2]); }
  if (series.u) { return series.u[i]; } // a plan's u is constant over its step
  return null;
}

function setTime(t) {
  now = Math.min(tMax, Math.max(tMin, Number(t)));
  slider.value = String(now);
  const lines = ['t ' + fmt(now, 2) + ' s'];
  for (const u of uavs) {
    const d = u.data;
    const [i, s] = locate(d.t, now);
    const p = lerp3(d.p, i, s);
    u.marker.position.set(p[0], p[1], p[2]);
    u.marker.userData.position = p;
    if (u.sensor) { u.sensor.position.copy(u.marker.position); }
    // The trail: the tube's segments from the sample TRAIL_S ago to the marker.
    const from = locate(d.t, now - TRAIL_S)[0];
    const per = PATH_SIDES * 6;
    u.trail.geometry.setDrawRange(from * per, Math.max(0, i - from + (s > 0 ? 1 : 0)) * per);
    // Before its first sample a UAV waits at its start, after its last it holds at its end.
    const held = now < d.t[0] ? 'waits at its start' : now > d.t[d.t.length - 1] ? 'at its end' + (d.status ? ' (' + d.status + ')' : '') : null;
    if (held) {
      lines.push(d.name + ' ' + fmt3(p) + ' ' + held + (d.clearance ? ' clear ' + fmt(lerp1(d.clearance, i, s), 1) + ' m' : ''));
      continue;
    }
    const c = controlOf(d, i, s);
    lines.push(d.name + ' ' + fmt3(p) + ' |v| ' + fmt(speedOf(d, i, s), 2) + ' m/s' + (c === null ? '' : ' |u| ' + fmt(c, 3)) +
      (d.clearance ? ' clear ' + fmt(lerp1(d.clearance, i, s), 1) + ' m' : ''));
  }
  for (const p of plans) {
    const d = p.data;
    const [i, s] = locate(d.t, now);
    const q = lerp3(d.p, i, s);
    p.cursor.position.set(q[0], q[1], q[2]);
    lines.push(d.method + ' ' + fmt3(q) + ' |v| ' + fmt(speedOf(d, i, s), 2) + ' m/s |u| ' + fmt(controlOf(d, i, s), 3) +
      (d.clearance ? ' clear ' + fmt(lerp1(d.clearance, i, s), 1) + ' m' : ''));
  }
  for (const m of movers) {
    const [i, s] = locate(m.data.t, now);
    const c = lerp3(m.data.centre, i, s);
    m.obj.position.set(c[0], c[1], c[2]);
    m.obj.userData.position = c;
  }
  readout.textContent = lines.join('\n');
  requestRender();
}
slider.addEventListener('input', () => setTime(slider.value));
// The closest approach's time, one click away.
const approachButton = document.getElementById('goto-approach');
if (DATA.closest_approach) { approachButton.addEventListener('click', () => setTime(DATA.closest_approach.t)); }
else { document.getElementById('approach-group').style.display = 'none'; }

// Play: the clock runs at `speed` simulated seconds per second.
const speedSelect = document.getElementById('speed');
const SPEEDS = [0.5, 1, 2, 5, 10, 20, 50, 100, 200, 500];
for (const s of SPEEDS) { const o = document.createElement('option'); o.value = String(s); o.textContent = s + ' x'; speedSelect.appendChild(o); }
speedSelect.value = String(SPEEDS.reduce((a, b) => (Math.abs(b - (tMax - tMin) / 30) < Math.abs(a - (tMax - tMin) / 30) ? b : a)));
let playing = false;
let last = 0;
const playButton = document.getElementById('play');
function setPlaying(on) {
  playing = on && tMax > tMin;
  playButton.textContent = playing ? 'pause' : 'play';
  last = performance.now();
  if (playing && now >= tMax) { setTime(tMin); }
}
playButton.addEventListener('click', () => setPlaying(!playing));
if (tMax <= tMin) { document.getElementById('timebar').style.display = 'none'; }

// Hover: the sample of a plan's tube or a UAV's path under the pointer.
const hover = document.getElementById('hover');
const raycaster = new THREE.Raycaster();
raycaster.params.Line.threshold = MARK;
let pointer = null;
renderer.domElement.addEventListener('pointermove', (e) => { pointer = [e.clientX, e.clientY]; requestRender(); });
renderer.domElement.addEventListener('pointerleave', () => { pointer = null; hover.style.display = 'none'; });
function updateHover() {
  if (!pointer) { return; }
  const ndc = new THREE.Vector2((pointer[0] / window.innerWidth) * 2 - 1, -(pointer[1] / window.innerHeight) * 2 + 1);
  raycaster.setFromCamera(ndc, camera);
  const targets = plans.map((p) => p.mesh).concat(world.children.filter((o) => o.userData.kind === 'uav-path'));
  const hit = raycaster.intersectObjects(targets, false)[0];
  if (!hit) { hover.style.display = 'none'; return; }
  let series;
  let i;
  if (hit.object.userData.kind === 'plan') {
    series = plans.find((p) => p.mesh === hit.object).data;
  } else {
    series = DATA.uavs.find((u) => u.name === hit.object.userData.uav);
  }
  // Both are tubes: ring i belongs to sample i.
  i = Math.floor(hit.face.a / hit.object.userData.sides);
  i = Math.min(Math.max(0, i), series.p.length - 1);
  const c = controlOf(series, i, 0);
  hover.textContent = (series.method || series.name) + '\nt ' + fmt(series.t[i], 2) + ' s\n' + fmt3(series.p[i]) + '\n|v| ' + fmt(speedOf(series, i, 0), 2) + ' m/s' +
    (c === null ? '' : '\n|u| ' + fmt(c, 4) + ' m/s\u00b2 (' + fmt(DATA.u_max > 0 ? c / DATA.u_max : 0, 2) + ' u_m)') +
    (series.clearance ? '\nclearance ' + fmt(series.clearance[i], 2) + ' m' : '');
  hover.style.display = 'block';
  hover.style.left = pointer[0] + 14 + 'px';
  hover.style.top = pointer[1] + 14 + 'px';
}

window.addEventListener('resize', () => {
  camera.aspect = window.innerWidth / window.innerHeight;
  camera.updateProjectionMatrix();
  renderer.setSize(window.innerWidth, window.innerHeight);
  requestRender();
});

// The inspection object, for tests and the console.
const countBy = (kind, key) => {
  const out = {};
  world.traverse((o) => { if (o.userData.kind === kind && o.isMesh !== false) { const k = o.userData[key]; out[k] = (out[k] || 0) + 1; } });
  return out;
};
const apfplan = {
  ready: false,
  openMs: null,
  data: DATA,
  timeRange: [tMin, tMax],
  counts() {
    const meshes = {};
    for (const o of DATA.obstacles) { meshes[o.name] = 0; }
    world.traverse((o) => { if (o.isMesh && o.userData.kind === 'obstacle') { meshes[o.userData.obstacle] += 1; } });
    const moverMeshes = {};
    world.traverse((o) => { if (o.isMesh && o.userData.kind === 'mover') { moverMeshes[o.userData.obstacle] = (moverMeshes[o.userData.obstacle] || 0) + 1; } });
    return {
      obstacles: meshes,
      plans: countBy('plan', 'plan'),
      stuck: countBy('stuck', 'plan'),
      uavs: countBy('uav-marker', 'uav'),
      movers: moverMeshes,
      sensors: countBy('sensor', 'uav'),
      paths: countBy('uav-path', 'uav'),
      approach: world.children.filter((o) => o.isMesh && o.userData.kind === 'closest-approach').length,
      approachEnds: world.children.filter((o) => o.isMesh && o.userData.kind === 'closest-approach-end').length,
      terrain: world.children.filter((o) => o.userData.kind === 'terrain').length,
    };
  },
  setTime(t) { setTime(t); renderer.render(scene, camera); return now; },
  time: () => now,
  uavPosition(name) { const u = uavs.find((x) => x.data.name === name); return u ? u.marker.userData.position.slice() : null; },
  moverPosition(name) { const m = movers.find((x) => x.data.name === name); return m ? m.obj.userData.position.slice() : null; },
  // The closest approach as drawn: its pair, time, and where its two end markers are.
  approach() {
    const ca = DATA.closest_approach;
    if (!ca) { return null; }
    const end = (e) => { const o = world.children.find((x) => x.userData.kind === 'closest-approach-end' && x.userData.end === e); return [o.position.x, o.position.y, o.position.z]; };
    return { a: ca.a, b: ca.b, t: ca.t, distance: ca.distance, pa: end('a'), pb: end('b') };
  },
  planPosition(method) { const p = plans.find((x) => x.data.method === method); return p ? [p.cursor.position.x, p.cursor.position.y, p.cursor.position.z] : null; },
  // Where sample i of a plan is drawn, in CSS pixels of the page.
  screenOf(method, i) {
    const p = plans.find((x) => x.data.method === method).data.p[i];
    world.updateMatrixWorld();
    const q = v3(p).applyMatrix4(world.matrixWorld).project(camera);
    return [((q.x + 1) / 2) * window.innerWidth, ((1 - q.y) / 2) * window.innerHeight];
  },
  setColour,
  view,
  setPlaying,
};
window.apfplan = apfplan;

function frame(ts) {
  if (playing) {
    // A frame's time stamp may precede the moment play was pressed.
    const dt = Math.max(0, ts - last) / 1000;
    last = Math.max(last, ts);
    const next = now + dt * Number(speedSelect.value);
    setTime(next);
    if (next >= tMax) { setPlaying(false); }
  }
  if (needsRender) {
    needsRender = false;
    updateHover();
    renderer.render(scene, camera);
    if (!apfplan.ready) { apfplan.ready = true; apfplan.openMs = performance.now(); }
  }
  requestAnimationFrame(frame);
}

setColour('method');
view('free');
setTime(tMin);
requestAnimationFrame(frame);
