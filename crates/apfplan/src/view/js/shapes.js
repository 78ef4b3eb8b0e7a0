// apfplan view: geometry. The scene's frame is the scenario's: x east, y north, z up, metres.
// This file, layers.js and main.js are one module (concatenated in this order).
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

THREE.Object3D.DEFAULT_UP.set(0, 0, 1);

const DATA = JSON.parse(document.getElementById('apfplan-data').textContent);

const COLOURS = {
  traditional: 0xd9480f,
  improved: 0x1c7ed6,
  guided: 0x7b2cbf,
  building: 0x8f9bab,
  threat: 0xe03131,
  start: 0x2f9e44,
  target: 0x111111,
  stuck: 0xe8590c,
  space: 0x5c6773,
};
// UAV colours, one per UAV in order; beyond these, hues a golden angle apart, so that every UAV
// of a large swarm has its own and neighbours in file order differ most.
const UAV_COLOURS = [0x212529, 0xf08c00, 0x0ca678, 0xc2255c, 0x1098ad, 0x5f3dc4, 0x74b816, 0x862e9c];
function uavColour(k) {
  if (k < UAV_COLOURS.length) { return UAV_COLOURS[k]; }
  const c = new THREE.Color().setHSL(((k - UAV_COLOURS.length) * 0.381966 + 0.05) % 1, 0.8, k % 2 ? 0.38 : 0.5);
  return c.getHex();
}

const v3 = (p) => new THREE.Vector3(p[0], p[1], p[2]);

const materials = {
  building: new THREE.MeshStandardMaterial({ color: COLOURS.building, roughness: 0.85, metalness: 0.0, flatShading: true, side: THREE.DoubleSide }),
  threat: new THREE.MeshStandardMaterial({ color: COLOURS.threat, roughness: 0.6, transparent: true, opacity: 0.35, depthWrite: false }),
  edge: new THREE.LineBasicMaterial({ color: 0x3b4550, transparent: true, opacity: 0.55 }),
};

// The mesh (or, for a compound, the group of meshes) of one shape; every mesh is tagged with
// `userData.obstacle = name`, which window.apfplan counts.
function shapeObject(shape, name) {
  if (shape.kind === 'compound') {
    const group = new THREE.Group();
    for (const part of shape.parts) { group.add(shapeObject(part, name)); }
    return group;
  }
  let geometry;
  let position = null;
  let quaternion = null;
  let material = materials.building;
  switch (shape.kind) {
    case 'cuboid':
      geometry = new THREE.BoxGeometry(2 * shape.half_extents[0], 2 * shape.half_extents[1], 2 * shape.half_extents[2]);
      position = shape.center;
      quaternion = shape.quaternion;
      break;
    case 'ball':
      geometry = new THREE.SphereGeometry(shape.radius, 48, 24);
      position = shape.center;
      material = materials.threat;
      break;
    case 'cylinder':
      geometry = new THREE.CylinderGeometry(shape.radius, shape.radius, 2 * shape.half_height, 64);
      geometry.rotateX(Math.PI / 2); // three's cylinders stand along y; the scene's along z
      position = shape.center;
      break;
    case 'triangles': {
      geometry = new THREE.BufferGeometry();
      const pos = new Float32Array(shape.vertices.length * 3);
      shape.vertices.forEach((v, i) => { pos[3 * i] = v[0]; pos[3 * i + 1] = v[1]; pos[3 * i + 2] = v[2]; });
      geometry.setAttribute('position', new THREE.BufferAttribute(pos, 3));
      geometry.setIndex(shape.triangles.flat());
      geometry.computeVertexNormals();
      break;
    }
    default:
      throw new Error('unknown shape kind ' + shape.kind);
  }
  const mesh = new THREE.Mesh(geometry, material);
  if (position) { mesh.position.copy(v3(position)); }
  if (quaternion) { mesh.quaternion.set(quaternion[0], quaternion[1], quaternion[2], quaternion[3]); }
  mesh.userData = { obstacle: name, kind: 'obstacle' };
  if (shape.kind !== 'ball') {
    // Outlines for depth: the edges where faces meet at more than 30 degrees.
    const edges = new THREE.LineSegments(new THREE.EdgesGeometry(geometry, 30), materials.edge);
    edges.userData = { kind: 'edge' };
    mesh.add(edges);
  }
  return mesh;
}

// Terrain colour from low (green) over brown to high (light grey), t in [0, 1].
const TERRAIN_RAMP = [
  [0.0, [0.55, 0.72, 0.45]],
  [0.35, [0.78, 0.76, 0.50]],
  [0.7, [0.62, 0.47, 0.32]],
  [1.0, [0.93, 0.92, 0.90]],
];
function ramp(stops, t) {
  t = Math.min(1, Math.max(0, t));
  for (let i = 1; i < stops.length; i++) {
    if (t <= stops[i][0]) {
      const [t0, a] = stops[i - 1];
      const [t1, b] = stops[i];
      const s = (t - t0) / (t1 - t0 || 1);
      return [0, 1, 2].map((k) => a[k] + s * (b[k] - a[k]));
    }
  }
  return stops[stops.length - 1][1];
}

// The terrain surface: one vertex per drawn sample, coloured by height.
function terrainMesh(terrain) {
  const nx = terrain.xs.length;
  const ny = terrain.ys.length;
  const pos = new Float32Array(nx * ny * 3);
  const col = new Float32Array(nx * ny * 3);
  const [lo, hi] = terrain.range;
  const span = hi - lo || 1;
  for (let r = 0; r < ny; r++) {
    for (let c = 0; c < nx; c++) {
      const i = r * nx + c;
      const h = terrain.heights[i];
      pos.set([terrain.xs[c], terrain.ys[r], h], 3 * i);
      col.set(ramp(TERRAIN_RAMP, (h - lo) / span), 3 * i);
    }
  }
  const index = new Uint32Array((nx - 1) * (ny - 1) * 6);
  let k = 0;
  for (let r = 0; r + 1 < ny; r++) {
    for (let c = 0; c + 1 < nx; c++) {
      const a = r * nx + c;
      index.set([a, a + 1, a + nx + 1, a, a + nx + 1, a + nx], k);
      k += 6;
    }
  }
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position', new THREE.BufferAttribute(pos, 3));
  geometry.setAttribute('color', new THREE.BufferAttribute(col, 3));
  geometry.setIndex(new THREE.BufferAttribute(index, 1));
  geometry.computeVertexNormals();
  const mesh = new THREE.Mesh(geometry, new THREE.MeshStandardMaterial({ vertexColors: true, roughness: 0.95, side: THREE.DoubleSide }));
  mesh.userData = { kind: 'terrain' };
  return mesh;
}

// A tube of `radius` along the points (parallel-transported frames, `sides` vertices a ring),
// so a path shows shaded and at a width visible from far away. Ring i belongs to point i.
function tubeGeometry(points, radius, sides) {
  const n = points.length;
  const pos = new Float32Array(n * sides * 3);
  const nor = new Float32Array(n * sides * 3);
  const tangent = new THREE.Vector3();
  let normal = new THREE.Vector3();
  const binormal = new THREE.Vector3();
  const prev = new THREE.Vector3();
  for (let i = 0; i < n; i++) {
    const a = points[Math.max(0, i - 1)];
    const b = points[Math.min(n - 1, i + 1)];
    tangent.subVectors(b, a);
    if (tangent.lengthSq() < 1e-18) { tangent.copy(prev.lengthSq() > 0 ? prev : new THREE.Vector3(1, 0, 0)); }
    tangent.normalize();
    if (i === 0) {
      normal = Math.abs(tangent.z) < 0.9 ? new THREE.Vector3(0, 0, 1) : new THREE.Vector3(1, 0, 0);
    }
    // Remove the tangent's part: the normal stays perpendicular and turns with the path.
    normal.addScaledVector(tangent, -normal.dot(tangent));
    if (normal.lengthSq() < 1e-12) { normal.set(-tangent.y, tangent.x, 0); if (normal.lengthSq() < 1e-12) { normal.set(1, 0, 0); } }
    normal.normalize();
    binormal.crossVectors(tangent, normal);
    prev.copy(tangent);
    for (let s = 0; s < sides; s++) {
      const ang = (2 * Math.PI * s) / sides;
      const cx = Math.cos(ang);
      const sy = Math.sin(ang);
      const nx = cx * normal.x + sy * binormal.x;
      const ny = cx * normal.y + sy * binormal.y;
      const nz = cx * normal.z + sy * binormal.z;
      const j = 3 * (i * sides + s);
      nor[j] = nx; nor[j + 1] = ny; nor[j + 2] = nz;
      pos[j] = points[i].x + radius * nx; pos[j + 1] = points[i].y + radius * ny; pos[j + 2] = points[i].z + radius * nz;
    }
  }
  const index = new Uint32Array(Math.max(0, n - 1) * sides * 6);
  let k = 0;
  for (let i = 0; i + 1 < n; i++) {
    for (let s = 0; s < sides; s++) {
      const a = i * sides + s;
      const b = i * sides + ((s + 1) % sides);
      index.set([a, b, a + sides, b, b + sides, a + sides], k);
      k += 6;
    }
  }
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position', new THREE.BufferAttribute(pos, 3));
  geometry.setAttribute('normal', new THREE.BufferAttribute(nor, 3));
  geometry.setAttribute('color', new THREE.BufferAttribute(new Float32Array(n * sides * 3), 3));
  geometry.setIndex(new THREE.BufferAttribute(index, 1));
  return geometry;
}

// Viridis-like ramp for speed and |u| / u_m.
const VALUE_RAMP = [
  [0.0, [0.267, 0.005, 0.329]],
  [0.25, [0.229, 0.322, 0.546]],
  [0.5, [0.128, 0.567, 0.551]],
  [0.75, [0.369, 0.789, 0.383]],
  [1.0, [0.993, 0.906, 0.144]],
];

// Linear interpolation of a series at time t: the index i of the segment [t_i, t_i+1] and the
// fraction s in it; t is clamped to the series' span.
function locate(ts, t) {
  const n = ts.length;
  if (n === 1 || t <= ts[0]) { return [0, 0]; }
  if (t >= ts[n - 1]) { return [n - 2, 1]; }
  let lo = 0;
  let hi = n - 1;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (ts[mid] <= t) { lo = mid; } else { hi = mid; }
  }
  return [lo, (t - ts[lo]) / (ts[lo + 1] - ts[lo])];
}
function lerp3(ps, i, s) {
  const a = ps[i];
  const b = ps[Math.min(i + 1, ps.length - 1)];
  return [a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1]), a[2] + s * (b[2] - a[2])];
}
function lerp1(xs, i, s) {
  const b = xs[Math.min(i + 1, xs.length - 1)];
  return xs[i] + s * (b - xs[i]);
}
