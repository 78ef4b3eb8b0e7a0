// apfplan view: the layers of the scene built from DATA, and the legend.

const world = new THREE.Group(); // the scene in the scenario's frame; scale.z exaggerates heights
const spaceMin = v3(DATA.space[0]);
const spaceMax = v3(DATA.space[1]);
const spaceSize = new THREE.Vector3().subVectors(spaceMax, spaceMin);
const diagonal = spaceSize.length();
const MARK = diagonal * 0.006; // the size of markers and the width of paths

const hex = (c) => '#' + c.toString(16).padStart(6, '0');
const fmt = (x, d) => (x === undefined || x === null || !Number.isFinite(x) ? '-' : x.toFixed(d));
const fmt3 = (p) => '(' + p.map((x) => x.toFixed(2)).join(', ') + ')';

// The planning space as a wireframe box.
function buildSpace() {
  const box = new THREE.BoxGeometry(spaceSize.x, spaceSize.y, spaceSize.z);
  const lines = new THREE.LineSegments(new THREE.EdgesGeometry(box),
    new THREE.LineDashedMaterial({ color: COLOURS.space, dashSize: diagonal / 150, gapSize: diagonal / 250 }));
  lines.computeLineDistances();
  lines.position.copy(new THREE.Vector3().addVectors(spaceMin, spaceMax).multiplyScalar(0.5));
  lines.userData = { kind: 'space' };
  world.add(lines);
}

// Obstacles, the ground.
const obstacleObjects = [];
function buildStatic() {
  for (const o of DATA.obstacles) {
    const obj = shapeObject(o.shape, o.name);
    obj.name = 'obstacle:' + o.name;
    obstacleObjects.push(obj);
    world.add(obj);
  }
  const g = DATA.ground;
  if (g && g.kind === 'terrain') {
    world.add(terrainMesh(g));
  } else if (g && g.kind === 'plane') {
    const plane = new THREE.Mesh(new THREE.PlaneGeometry(spaceSize.x, spaceSize.y),
      new THREE.MeshStandardMaterial({ color: 0xcfe3c0, roughness: 1, side: THREE.DoubleSide }));
    plane.position.set((spaceMin.x + spaceMax.x) / 2, (spaceMin.y + spaceMax.y) / 2, g.height);
    plane.userData = { kind: 'ground' };
    world.add(plane);
    const grid = new THREE.GridHelper(Math.max(spaceSize.x, spaceSize.y), 20, 0x9fb39a, 0xb8c9b2);
    grid.rotateX(Math.PI / 2);
    grid.position.set(plane.position.x, plane.position.y, g.height + diagonal * 1e-4);
    grid.userData = { kind: 'grid' };
    world.add(grid);
  }
}

function marker(colour, size, kind) {
  const m = new THREE.Mesh(new THREE.SphereGeometry(size, 24, 12), new THREE.MeshStandardMaterial({ color: colour, roughness: 0.4 }));
  m.userData = { kind };
  return m;
}

// A vertical pole from the point down to z = floor, so a marker's height reads in 3-D.
function pole(p, floor, colour) {
  const g = new THREE.BufferGeometry().setFromPoints([v3(p), new THREE.Vector3(p[0], p[1], floor)]);
  const l = new THREE.Line(g, new THREE.LineBasicMaterial({ color: colour, transparent: true, opacity: 0.6 }));
  l.userData = { kind: 'pole' };
  return l;
}

function groundBelow(p) {
  const g = DATA.ground;
  if (g && g.kind === 'plane') { return g.height; }
  if (g && g.kind === 'terrain') {
    const c = locate(g.xs, p[0]);
    const r = locate(g.ys, p[1]);
    const nx = g.xs.length;
    const h = (rr, cc) => g.heights[Math.min(rr, g.ys.length - 1) * nx + Math.min(cc, nx - 1)];
    const lo = h(r[0], c[0]) + c[1] * (h(r[0], c[0] + 1) - h(r[0], c[0]));
    const hi = h(r[0] + 1, c[0]) + c[1] * (h(r[0] + 1, c[0] + 1) - h(r[0] + 1, c[0]));
    return lo + r[1] * (hi - lo);
  }
  return spaceMin.z;
}

function buildMission() {
  if (DATA.swarm) { return; } // each UAV's start and target are drawn with it
  const s = marker(COLOURS.start, MARK * 1.3, 'start');
  s.position.copy(v3(DATA.start));
  world.add(s, pole(DATA.start, groundBelow(DATA.start), COLOURS.start));
  const t = new THREE.Mesh(new THREE.OctahedronGeometry(MARK * 1.6), new THREE.MeshStandardMaterial({ color: COLOURS.target, roughness: 0.4 }));
  t.userData = { kind: 'target' };
  t.position.copy(v3(DATA.target));
  world.add(t, pole(DATA.target, groundBelow(DATA.target), COLOURS.target));
}

// Plans: one tube each, coloured by method or by a value; a cursor at the slider's time.
const plans = [];
function buildPlans() {
  for (const plan of DATA.plans) {
    const pts = plan.p.map(v3);
    const sides = 8;
    const mesh = new THREE.Mesh(tubeGeometry(pts, MARK * 0.5, sides),
      // With a flight, the plan is a pale band the flown path shows through.
      new THREE.MeshStandardMaterial(DATA.uavs.length
        ? { vertexColors: true, roughness: 0.5, transparent: true, opacity: 0.35, depthWrite: false }
        : { vertexColors: true, roughness: 0.5 }));
    mesh.userData = { kind: 'plan', plan: plan.method, sides };
    mesh.name = 'plan:' + plan.method;
    world.add(mesh);
    // Its shadow on the ground, straight below: where the path is, read in 3-D.
    const below = plan.p.map((q) => new THREE.Vector3(q[0], q[1], groundBelow(q) + diagonal * 1e-3));
    const shadow = new THREE.Line(new THREE.BufferGeometry().setFromPoints(below),
      new THREE.LineBasicMaterial({ color: 0x1d2733, transparent: true, opacity: 0.35 }));
    shadow.userData = { kind: 'plan-shadow', plan: plan.method };
    world.add(shadow);
    const cursor = marker(COLOURS[plan.method] || 0x444444, MARK * 0.7, 'plan-cursor');
    cursor.userData.plan = plan.method;
    world.add(cursor);
    let stuck = null;
    if (plan.end) {
      stuck = new THREE.Mesh(new THREE.OctahedronGeometry(MARK * 1.4), new THREE.MeshStandardMaterial({ color: COLOURS.stuck, emissive: 0x5c1a00 }));
      stuck.position.copy(v3(plan.end));
      stuck.userData = { kind: 'stuck', plan: plan.method };
      world.add(stuck, pole(plan.end, groundBelow(plan.end), COLOURS.stuck));
    }
    plans.push({ data: plan, mesh, cursor, stuck, sides });
  }
}

// Colours every plan's tube by `mode`: its method's colour, |v| over the largest speed of all
// plans, or |u| over u_m.
let speedTop = 0;
function colourPlans(mode) {
  speedTop = DATA.plans.reduce((m, p) => p.speed.reduce((a, b) => Math.max(a, b), m), 1e-9);
  for (const p of plans) {
    const attr = p.mesh.geometry.getAttribute('color');
    const base = new THREE.Color(COLOURS[p.data.method] || 0x444444);
    for (let i = 0; i < p.data.p.length; i++) {
      let rgb;
      if (mode === 'speed') { rgb = ramp(VALUE_RAMP, p.data.speed[i] / speedTop); }
      else if (mode === 'control') { rgb = ramp(VALUE_RAMP, DATA.u_max > 0 ? p.data.u[i] / DATA.u_max : 0); }
      else { rgb = [base.r, base.g, base.b]; }
      for (let s = 0; s < p.sides; s++) { attr.setXYZ(i * p.sides + s, rgb[0], rgb[1], rgb[2]); }
    }
    attr.needsUpdate = true;
  }
}

// UAVs: a marker each; the whole path as a tube in the UAV's colour (for a swarm, its plan),
// with a faint line drawn over everything so that what buildings hide still shows; the trail
// of the last seconds a bolder tube; the sensor range as a sphere; for a swarm each UAV's start
// and target. Movers: their shape moved to their centre.
const uavs = [];
const movers = [];
const PATH_SIDES = 8;
function buildTimeSeries() {
  DATA.uavs.forEach((u, k) => {
    const colour = uavColour(k);
    // In a swarm, many markers among many paths: larger, so that each is seen.
    const m = marker(colour, MARK * (DATA.swarm ? 1.5 : 1.1), 'uav-marker');
    m.userData.uav = u.name;
    const pts = u.p.map(v3);
    const material = new THREE.MeshStandardMaterial({ color: colour, roughness: 0.5 });
    const path = new THREE.Mesh(tubeGeometry(pts, MARK * 0.32, PATH_SIDES), material);
    path.userData = { kind: 'uav-path', uav: u.name, sides: PATH_SIDES };
    const xray = new THREE.Line(new THREE.BufferGeometry().setFromPoints(pts),
      new THREE.LineBasicMaterial({ color: colour, transparent: true, opacity: 0.45, depthTest: false, depthWrite: false }));
    xray.renderOrder = 10;
    xray.userData = { kind: 'uav-xray', uav: u.name };
    const trail = new THREE.Mesh(tubeGeometry(pts, MARK * 0.55, PATH_SIDES), material);
    trail.userData = { kind: 'uav-trail', uav: u.name };
    world.add(m, path, xray, trail);
    if (DATA.swarm) {
      const start = marker(colour, MARK * 0.6, 'uav-start');
      start.position.copy(pts[0]);
      start.userData.uav = u.name;
      world.add(start);
      if (u.target) {
        const t = new THREE.Mesh(new THREE.OctahedronGeometry(MARK * 0.9), new THREE.MeshStandardMaterial({ color: colour, roughness: 0.4 }));
        t.position.copy(v3(u.target));
        t.userData = { kind: 'uav-target', uav: u.name };
        world.add(t);
      }
    }
    let sensor = null;
    if (DATA.sensor_range) {
      sensor = new THREE.Mesh(new THREE.SphereGeometry(DATA.sensor_range, 32, 16),
        new THREE.MeshBasicMaterial({ color: colour, wireframe: true, transparent: true, opacity: 0.18 }));
      sensor.userData = { kind: 'sensor', uav: u.name };
      world.add(sensor);
    }
    uavs.push({ data: u, marker: m, trail, sensor, colour });
  });
  for (const mv of DATA.movers) {
    const obj = shapeObject(mv.shape, mv.name);
    obj.name = 'mover:' + mv.name;
    obj.traverse((o) => { if (o.userData.kind === 'obstacle') { o.userData.kind = 'mover'; } });
    world.add(obj);
    movers.push({ data: mv, obj });
  }
  const ca = DATA.closest_approach;
  if (ca) {
    // The segment between the two UAVs then, a small ball at each end and a translucent halo
    // round the middle, large enough to find among many UAVs.
    const colour = 0xd6336c;
    const g = new THREE.BufferGeometry().setFromPoints([v3(ca.pa), v3(ca.pb)]);
    const l = new THREE.Line(g, new THREE.LineBasicMaterial({ color: colour, depthTest: false }));
    l.renderOrder = 11;
    l.userData = { kind: 'closest-approach-segment' };
    const mid = v3(ca.pa).add(v3(ca.pb)).multiplyScalar(0.5);
    const r = Math.max(MARK * 3, ca.distance);
    const halo = new THREE.Mesh(new THREE.SphereGeometry(r, 32, 16),
      new THREE.MeshStandardMaterial({ color: colour, transparent: true, opacity: 0.3, depthWrite: false }));
    halo.position.copy(mid);
    halo.userData = { kind: 'closest-approach' };
    // A level ring round it, drawn over everything: found at a glance from any camera.
    const ring = new THREE.Mesh(new THREE.TorusGeometry(Math.max(MARK * 5, r * 1.5), MARK * 0.35, 8, 64),
      new THREE.MeshBasicMaterial({ color: colour, depthTest: false, transparent: true, opacity: 0.9 }));
    ring.renderOrder = 12;
    ring.position.copy(mid);
    ring.userData = { kind: 'closest-approach-ring' };
    world.add(l, halo, ring);
    for (const [end, p] of [['a', ca.pa], ['b', ca.pb]]) {
      const e = marker(colour, MARK * 0.45, 'closest-approach-end');
      e.position.copy(v3(p));
      e.userData.end = end;
      world.add(e);
    }
  }
}

// The legend: the scene, what each colour means, how the terrain is drawn.
function legendHtml(mode) {
  const rows = [];
  const row = (colour, text, round) => rows.push('<div class="row"><span class="sw" style="background:' + colour +
    (round ? ';border-radius:50%;width:12px;height:12px' : '') + '"></span><span>' + text + '</span></div>');
  const esc = (s) => String(s).replace(/[&<>]/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;' }[c]));
  let html = '<h1>' + esc(DATA.scenario) + '</h1>';
  if (DATA.description) { html += '<div class="desc">' + esc(DATA.description) + '</div>'; }
  for (const p of DATA.plans) {
    const c = mode === 'method' ? hex(COLOURS[p.method] || 0x444444) : 'linear-gradient(90deg,#440154,#21918c,#fde725)';
    row(c, p.method + ': ' + esc(p.status) + ', ' + (p.t.length - 1) + ' steps, ' + fmt(p.t[p.t.length - 1] - p.t[0], 0) + ' s');
  }
  if (mode === 'speed') { rows.push('<div class="note">colour: |v| from 0 (dark) to ' + fmt(speedTop, 2) + ' m/s (yellow)</div>'); }
  if (mode === 'control') { rows.push('<div class="note">colour: |u| / u_m from 0 (dark) to 1 (yellow), u_m = ' + DATA.u_max + ' m/s&sup2;</div>'); }
  if (DATA.plans.some((p) => p.end)) { row(hex(COLOURS.stuck), 'where a plan that did not arrive ends'); }
  if (DATA.swarm) {
    const sw = DATA.swarm;
    rows.push('<div class="note">' + DATA.uavs.length + ' UAVs, ' + esc(sw.coordination) + ' coordination' +
      (sw.arrived === null || sw.arrived === undefined ? '' : ', ' + sw.arrived + ' arrived') + ', separation ' + fmt(sw.separation_m, 2) + ' m; ' +
      (sw.flown ? 'flown' : 'planned') +
      ' paths, a ball at each start, a diamond at each target, the marker where the slider\'s time puts it</div>');
    rows.push('<div class="chips">' + DATA.uavs.map((u, k) => '<span class="chip" title="' + esc(u.name) + ': ' + esc(u.status || '') + '"><span class="sw" style="background:' +
      hex(uavColour(k)) + ';width:10px"></span>' + esc(u.name) + (u.status && u.status !== 'arrived' ? ' (' + esc(u.status) + ')' : '') + '</span>').join('') + '</div>');
  } else {
    DATA.uavs.forEach((u, k) => row(hex(uavColour(k)), esc(u.name) + ' (flown; marker at the slider\'s time)', true));
  }
  // Movers in the colour their shape is drawn in: balls as threat zones, solids as buildings.
  const movingBalls = DATA.movers.filter((m) => m.shape.kind === 'ball').length;
  const movingSolids = DATA.movers.length - movingBalls;
  if (movingSolids) { row(hex(COLOURS.building), movingSolids + ' moving obstacle(s), drawn where they are at the slider\'s time'); }
  if (movingBalls) { row(hex(COLOURS.threat), movingBalls + ' moving ball(s) (threat zones), drawn where they are at the slider\'s time'); }
  if (DATA.sensor_range) { rows.push('<div class="note">sensor range ' + DATA.sensor_range + ' m (wire sphere)</div>'); }
  if (DATA.closest_approach) {
    const ca = DATA.closest_approach;
    row('#d6336c', 'closest approach ' + fmt(ca.distance, 2) + ' m, ' + esc(ca.a) + ' and ' + esc(ca.b) + ' at t = ' + fmt(ca.t, 1) + ' s', true);
    const c = DATA.swarm && DATA.swarm.computed;
    if (c && (c.a !== ca.a || c.b !== ca.b || Math.abs(c.distance - ca.distance) > 1e-3)) {
      rows.push('<div class="note">the files\' tracks come closer: ' + fmt(c.distance, 3) + ' m, ' + esc(c.a) + ' and ' + esc(c.b) + ' at t = ' + fmt(c.t, 2) + ' s</div>');
    }
  }
  if (!DATA.swarm) {
    row(hex(COLOURS.start), 'start ' + fmt3(DATA.start), true);
    row(hex(COLOURS.target), 'target ' + fmt3(DATA.target), true);
  }
  const solids = DATA.obstacles.filter((o) => o.shape.kind !== 'ball').length;
  const balls = DATA.obstacles.length - solids;
  if (solids) { row(hex(COLOURS.building), solids + ' obstacle(s)'); }
  if (balls) { row(hex(COLOURS.threat), balls + ' floating ball(s) (threat zones)'); }
  if (DATA.obstacles.some((o) => o.shape.simplified)) { rows.push('<div class="note">meshes over 200000 triangles drawn as their bounding box</div>'); }
  const g = DATA.ground;
  if (g && g.kind === 'terrain') {
    row('linear-gradient(90deg,#8cb873,#c7c280,#9e7852,#edebe6)', 'terrain ' + fmt(g.range[0], 0) + ' to ' + fmt(g.range[1], 0) + ' m');
    const [r, c] = g.source_size;
    const shown = g.ys.length + ' x ' + g.xs.length;
    rows.push('<div class="note">' + (shown === r + ' x ' + c
      ? 'terrain drawn with all its ' + r + ' x ' + c + ' samples'
      : 'terrain decimated for display: ' + shown + ' of its ' + r + ' x ' + c + ' samples (the planner uses them all)') + '</div>');
  } else if (g) {
    row('#cfe3c0', 'ground plane z = ' + g.height + ' m');
  }
  if (DATA.plans.length) { row('#8e949b', 'a path\'s shadow straight below it on the ground'); }
  if (DATA.uavs.length) { rows.push('<div class="note">a flown path is a tube; where something hides it, a faint line drawn over it shows it</div>'); }
  row('transparent;border:1px dashed ' + hex(COLOURS.space), 'planning space');
  rows.push('<div class="note">drag: orbit, right-drag: pan, wheel: zoom; hover a path for its values</div>');
  return html + rows.join('');
}
