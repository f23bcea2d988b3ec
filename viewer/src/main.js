// The softpinch view: draws a run whose geometry softpinch computed (every point is given
// per frame in the frame of docs/MODEL.md, metres, y pointing down along gravity). The page
// computes no kinematics: it places what it is given.
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { TimePlot } from './plots.js';

const COLORS = {
  background: 0xeef1f5,
  base: 0x7b8794,
  joint: 0x3d4650,
  joint2: 0x59636e,
  finger1: 0x2f6fd6,
  finger2: 0x2e9e4f,
  tip: 0xf2b3c0,
  patch: 0xd9466f,
  rim: 0x8a3a50,
  block: 0xf0a030,
  blockEdge: 0x6b4a10,
  contact: 0xffd21f,
  contactFailed: 0xe0201a,
  path1: 0x1b3f8f,
  path2: 0x12602f,
  opposition: 0xa020c0,
  gravity: 0x222222,
  axisX: 0xd62728,
  axisY: 0x2ca02c,
  axisZ: 0x1f77b4,
};

function fail(message) {
  const el = document.getElementById('error');
  el.textContent = 'softpinch view: ' + message;
  el.style.display = 'block';
  throw new Error(message);
}

// ---- the run ------------------------------------------------------------------------
const data = JSON.parse(document.getElementById('softpinch-data').textContent);
const meta = data.meta;
const S = data.series;
const P = meta.params;
const n = meta.frames;
if (!(n >= 1) || S.t.length !== n) fail('the page holds no frames');
const T = S.t;
const failed = !meta.held;

const v3 = (name, i, out = new THREE.Vector3()) => out.set(S[name][3 * i], S[name][3 * i + 1], S[name][3 * i + 2]);

// ---- renderer, camera, the model's frame ---------------------------------------------
const canvas = document.getElementById('scene');
let renderer;
try {
  renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
} catch (e) {
  fail('this browser cannot draw WebGL (' + e.message + ')');
}
renderer.localClippingEnabled = true;
renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
const scene = new THREE.Scene();
scene.background = new THREE.Color(COLORS.background);
const camera = new THREE.PerspectiveCamera(30, 1, 1, 5000);

// The model's frame (metres, y down) inside the scene (millimetres, y up): a rotation by π
// about x, so gravity points down on the screen, and a scale of 1000.
const model = new THREE.Group();
model.rotation.x = Math.PI;
model.scale.setScalar(1000);
scene.add(model);
model.updateMatrixWorld(true);

scene.add(new THREE.HemisphereLight(0xffffff, 0x8c96a3, 1.6));
const key = new THREE.DirectionalLight(0xffffff, 2.2);
key.position.set(120, 160, 220);
scene.add(key);
const fill = new THREE.DirectionalLight(0xffffff, 0.8);
fill.position.set(-160, -40, -120);
scene.add(fill);

const std = (color, extra = {}) => new THREE.MeshStandardMaterial({ color, roughness: 0.55, metalness: 0.05, ...extra });

// Frame vectors to a rotation whose columns are (a × b, a, b): the local y axis along a.
const basis = (a, b, out = new THREE.Quaternion()) => {
  const x = new THREE.Vector3().crossVectors(a, b).normalize();
  const m = new THREE.Matrix4().makeBasis(x, a.clone().normalize(), b.clone().normalize());
  return out.setFromRotationMatrix(m);
};

// ---- the base and the joints -----------------------------------------------------------
const L = P.L;
const jointR = Math.max(0.8 * P.r0, 0.004);
{
  const x0 = -0.016, x1 = L + 0.016;
  const base = new THREE.Mesh(new THREE.BoxGeometry(x1 - x0, 0.006, 0.026), std(COLORS.base));
  base.position.set((x0 + x1) / 2, -0.017, 0);
  model.add(base);
  // Finger 1: its joint about z through O, held by two cheeks.
  const j1 = new THREE.Mesh(new THREE.CylinderGeometry(jointR, jointR, 0.02, 32), std(COLORS.joint));
  j1.rotation.x = Math.PI / 2;
  model.add(j1);
  for (const z of [-0.0115, 0.0115]) {
    const cheek = new THREE.Mesh(new THREE.BoxGeometry(0.01, 0.014, 0.003), std(COLORS.base));
    cheek.position.set(0, -0.007, z);
    model.add(cheek);
  }
  // Finger 2: the saddle joint at O': q20 about x (held at its two ends), then q21.
  const j20 = new THREE.Mesh(new THREE.CylinderGeometry(0.7 * jointR, 0.7 * jointR, 0.026, 24), std(COLORS.joint));
  j20.rotation.z = Math.PI / 2;
  j20.position.set(L, 0, 0);
  model.add(j20);
  for (const dx of [-0.0125, 0.0125]) {
    const cheek = new THREE.Mesh(new THREE.BoxGeometry(0.003, 0.014, 0.01), std(COLORS.base));
    cheek.position.set(L + dx, -0.007, 0);
    model.add(cheek);
  }
}
const joint21 = new THREE.Mesh(new THREE.CylinderGeometry(jointR, jointR, 0.018, 32), std(COLORS.joint2));
joint21.position.set(L, 0, 0);
model.add(joint21);

// ---- fingers: link and soft hemispherical tip ------------------------------------------
// Each finger's link frame has its y axis along the link axis a_i, from the joint; the tip
// centre x_0i is at y = l_i. The tip is cut by its face's plane and the pressed patch drawn
// there, so the compression Δx_i is seen; a ring marks the rim (θ = 90°).
function makeFinger(length, radius, color, origin) {
  const frame = new THREE.Group();
  frame.position.copy(origin);
  model.add(frame);
  const link = new THREE.Mesh(new THREE.CylinderGeometry(P.r0, P.r0, length, 32), std(color));
  link.position.y = length / 2;
  frame.add(link);
  const facePlane = new THREE.Plane();
  // Translucent, as soft silicone is, so the pressed patch and the path under it show.
  const tipMat = std(COLORS.tip, { roughness: 0.8, transparent: true, opacity: 0.55, depthWrite: false,
    clippingPlanes: [facePlane] });
  const tip = new THREE.Group();
  tip.position.y = length;
  frame.add(tip);
  tip.add(new THREE.Mesh(new THREE.SphereGeometry(radius, 64, 24, 0, 2 * Math.PI, 0, Math.PI / 2), tipMat));
  const cap = new THREE.Mesh(new THREE.CircleGeometry(radius, 64), tipMat);
  cap.rotation.x = Math.PI / 2;
  tip.add(cap);
  const rim = new THREE.Mesh(new THREE.TorusGeometry(radius, 0.0003, 8, 96),
    new THREE.MeshBasicMaterial({ color: COLORS.rim, clippingPlanes: [facePlane] }));
  rim.rotation.x = Math.PI / 2;
  tip.add(rim);
  // The pressed patch: the disc where the undeformed sphere meets the face, kept on the
  // hemisphere's side of its rim.
  const rimPlane = new THREE.Plane();
  const patch = new THREE.Mesh(new THREE.CircleGeometry(1, 64),
    new THREE.MeshStandardMaterial({ color: COLORS.patch, roughness: 0.7, side: THREE.DoubleSide,
      clippingPlanes: [rimPlane], polygonOffset: true, polygonOffsetFactor: -2, polygonOffsetUnits: -2 }));
  model.add(patch);
  return { frame, facePlane, rimPlane, patch, tipMat };
}
const finger1 = makeFinger(P.l11, P.r1, COLORS.finger1, new THREE.Vector3(0, 0, 0));
const finger2 = makeFinger(P.l21, P.r2, COLORS.finger2, new THREE.Vector3(L, 0, 0));

// ---- the block, its body axes and the contact paths ------------------------------------
const block = new THREE.Group();
model.add(block);
{
  const box = new THREE.BoxGeometry(P.l1 + P.l2, P.h, P.d);
  box.translate((P.l2 - P.l1) / 2, 0, 0);
  block.add(new THREE.Mesh(box, std(COLORS.block, { roughness: 0.6 })));
  block.add(new THREE.LineSegments(new THREE.EdgesGeometry(box), new THREE.LineBasicMaterial({ color: COLORS.blockEdge })));
}
function arrow(dir, origin, length, color, onTop, headScale = 1) {
  const a = new THREE.ArrowHelper(dir, origin, length, color, 0.22 * length * headScale, 0.11 * length * headScale);
  if (onTop) {
    a.traverse((o) => {
      if (o.material) {
        o.material.depthTest = false;
        o.material.transparent = true;
      }
      o.renderOrder = 30;
    });
  }
  return a;
}
const axisLength = 0.7 * Math.min(P.l1, P.l2, P.h / 2, P.d / 2) + 0.004;
const bodyAxes = [
  [new THREE.Vector3(1, 0, 0), COLORS.axisX, 'X'],
  [new THREE.Vector3(0, 1, 0), COLORS.axisY, 'Y'],
  [new THREE.Vector3(0, 0, 1), COLORS.axisZ, 'Z'],
];
for (const [dir, color] of bodyAxes) block.add(arrow(dir, new THREE.Vector3(), axisLength, color, true));

// Contact paths on the faces, in body coordinates (±l_i, Y_i, Z_i), a hair outside the face:
// the whole path faint, the path so far solid.
const eps = 0.00015;
function makePath(sign, l, Yname, Zname, color) {
  const pos = new Float32Array(3 * n);
  for (let i = 0; i < n; ++i) {
    pos[3 * i] = sign * (l + eps);
    pos[3 * i + 1] = S[Yname][i];
    pos[3 * i + 2] = S[Zname][i];
  }
  const geo = new THREE.BufferGeometry();
  geo.setAttribute('position', new THREE.BufferAttribute(pos, 3));
  const all = new THREE.Line(geo, new THREE.LineBasicMaterial({ color, transparent: true, opacity: 0.28 }));
  const past = new THREE.Line(geo.clone(), new THREE.LineBasicMaterial({ color }));
  block.add(all, past);
  return past;
}
const path1 = makePath(-1, P.l1, 'Y1', 'Z1', COLORS.path1);
const path2 = makePath(+1, P.l2, 'Y2', 'Z2', COLORS.path2);

// ---- contacts, the opposition axis, gravity and the frame at O -------------------------
function makeContact() {
  const g = new THREE.Group();
  const outline = new THREE.Mesh(new THREE.SphereGeometry(0.0013, 20, 12),
    new THREE.MeshBasicMaterial({ color: 0x1d2733, depthTest: false, transparent: true }));
  const dot = new THREE.Mesh(new THREE.SphereGeometry(0.0009, 20, 12),
    new THREE.MeshBasicMaterial({ color: COLORS.contact, depthTest: false, transparent: true }));
  outline.renderOrder = 40;
  dot.renderOrder = 41;
  g.add(outline, dot);
  model.add(g);
  return { g, dot };
}
const contact1 = makeContact();
const contact2 = makeContact();
const failRing = new THREE.Mesh(new THREE.TorusGeometry(0.0035, 0.0006, 8, 48),
  new THREE.MeshBasicMaterial({ color: COLORS.contactFailed, depthTest: false, transparent: true }));
failRing.renderOrder = 42;
failRing.visible = false;
model.add(failRing);

const oppGeo = new THREE.BufferGeometry().setFromPoints([new THREE.Vector3(), new THREE.Vector3(1, 0, 0)]);
const opposition = new THREE.Line(oppGeo, new THREE.LineDashedMaterial({
  color: COLORS.opposition, dashSize: 0.002, gapSize: 0.0012, depthTest: false, transparent: true, opacity: 0.9 }));
opposition.renderOrder = 35;
model.add(opposition);

const gravityOrigin = new THREE.Vector3(-0.034, 0.012, 0);
model.add(arrow(new THREE.Vector3(0, 1, 0), gravityOrigin, 0.03, COLORS.gravity, false, 0.8));
const frameAxes = [
  [new THREE.Vector3(1, 0, 0), COLORS.axisX, 'x'],
  [new THREE.Vector3(0, 1, 0), COLORS.axisY, 'y'],
  [new THREE.Vector3(0, 0, 1), COLORS.axisZ, 'z'],
];
const frameOrigin = new THREE.Vector3(-0.034, -0.016, 0);
for (const [dir, color] of frameAxes) model.add(arrow(dir, frameOrigin, 0.012, color, false, 1.3));

// ---- labels -------------------------------------------------------------------------------
const labelLayer = document.getElementById('labels');
const labels = [];
function label(text, cls, where) {
  const el = document.createElement('div');
  el.className = 'label' + (cls ? ' ' + cls : '');
  el.textContent = text;
  labelLayer.appendChild(el);
  labels.push({ el, where });
}
const tmp = new THREE.Vector3();
const bodyPoint = (x, y, z) => () => block.localToWorld(tmp.set(x, y, z));
const modelPoint = (x, y, z) => () => model.localToWorld(tmp.set(x, y, z));
label('O', '', modelPoint(-0.011, 0.006, 0));
label('O′', '', modelPoint(L + 0.011, 0.007, 0));
label('g', '', modelPoint(gravityOrigin.x - 0.005, gravityOrigin.y + 0.02, 0));
for (const [dir, , name] of frameAxes) {
  const p = dir.clone().multiplyScalar(0.016).add(frameOrigin);
  label(name, 'axis' + name.toUpperCase(), modelPoint(p.x, p.y, p.z));
}
for (const [dir, , name] of bodyAxes) {
  const p = dir.clone().multiplyScalar(axisLength + 0.003);
  label(name, 'axis' + name, bodyPoint(p.x, p.y, p.z));
}

// ---- one frame ---------------------------------------------------------------------------
const q = new THREE.Quaternion();
const vA = new THREE.Vector3(), vB = new THREE.Vector3(), vC = new THREE.Vector3(), vD = new THREE.Vector3();
const rX = new THREE.Vector3();
const ez = new THREE.Vector3(0, 0, 1);

function placeFinger(f, i, aName, bVec, x0Name, xcName, dxName, radius, faceSign, l) {
  v3(aName, i, vA);
  basis(vA, bVec, f.frame.quaternion);
  // Face plane, kept on the tip's side: faceSign·(p − x)·r_X − l ≥ 0.
  v3('x', i, vB);
  f.facePlane.set(rX.clone().multiplyScalar(faceSign), -faceSign * rX.dot(vB) - l);
  f.facePlane.applyMatrix4(model.matrixWorld);
  // Rim plane through x_0i, normal a_i: the patch is kept where (p − x_0i)·a_i ≥ 0.
  v3(x0Name, i, vC);
  f.rimPlane.setFromNormalAndCoplanarPoint(vA.clone().normalize(), vC);
  f.rimPlane.applyMatrix4(model.matrixWorld);
  const dx = S[dxName][i];
  const rho = radius - dx;
  const a = dx > 0 && dx < radius ? Math.sqrt(Math.max(0, radius * radius - rho * rho)) : 0;
  v3(xcName, i, vD);
  f.patch.visible = a > 0;
  f.patch.position.copy(vD).addScaledVector(rX, -faceSign * 0.00005);
  f.patch.quaternion.setFromUnitVectors(ez, rX);
  f.patch.scale.setScalar(Math.max(a, 1e-6));
}

let frame = 0;
function setFrameGeometry(i) {
  model.updateMatrixWorld(true);
  // The block: R from the quaternion (w, x, y, z), body to frame.
  const qi = 4 * i;
  q.set(S.quat[qi + 1], S.quat[qi + 2], S.quat[qi + 3], S.quat[qi]).normalize();
  block.quaternion.copy(q);
  v3('x', i, block.position);
  rX.set(1, 0, 0).applyQuaternion(q);
  // Finger 1 turns about e_z; finger 2's link frame has its z axis along the q21 axis w2.
  placeFinger(finger1, i, 'a1', ez, 'x01', 'xc1', 'dx1', P.r1, -1, P.l1);
  const w2 = v3('w2', i, new THREE.Vector3());
  placeFinger(finger2, i, 'a2', w2, 'x02', 'xc2', 'dx2', P.r2, +1, P.l2);
  joint21.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), w2.clone().normalize());
  // Contacts and the opposition axis through them.
  v3('xc1', i, contact1.g.position);
  v3('xc2', i, contact2.g.position);
  const c1 = contact1.g.position, c2 = contact2.g.position;
  const dir = vB.subVectors(c2, c1).normalize();
  const pos = oppGeo.attributes.position;
  pos.setXYZ(0, c1.x - 0.012 * dir.x, c1.y - 0.012 * dir.y, c1.z - 0.012 * dir.z);
  pos.setXYZ(1, c2.x + 0.012 * dir.x, c2.y + 0.012 * dir.y, c2.z + 0.012 * dir.z);
  pos.needsUpdate = true;
  oppGeo.computeBoundingSphere();
  opposition.computeLineDistances();
  path1.geometry.setDrawRange(0, i + 1);
  path2.geometry.setDrawRange(0, i + 1);
  // A failed run's last frame: the failing contact marked.
  const atFailure = failed && i === n - 1;
  const fc = meta.failure && meta.failure.contact;
  contact1.dot.material.color.setHex(atFailure && fc === 1 ? COLORS.contactFailed : COLORS.contact);
  contact2.dot.material.color.setHex(atFailure && fc === 2 ? COLORS.contactFailed : COLORS.contact);
  failRing.visible = atFailure && (fc === 1 || fc === 2);
  if (failRing.visible) failRing.position.copy(fc === 1 ? c1 : c2);
}

// ---- panel -------------------------------------------------------------------------------
const $ = (id) => document.getElementById(id);
const fmt = (v, digits = 4) => (v === null || !Number.isFinite(v) ? '—' : String(Number(Number(v).toPrecision(digits))));
const fixed = (v, d) => (v === null || !Number.isFinite(v) ? '—' : Number(v).toFixed(d));
function signed(v, d) {
  if (v === null || !Number.isFinite(v)) return '—';
  return (v >= 0 ? '+' : '−') + Math.abs(v).toFixed(d);
}
document.title = meta.title + ' — ' + meta.status;
$('title').textContent = meta.title;
$('overrides').textContent = meta.overrides.length ? meta.overrides.map((o) => '--set ' + o).join('  ') : '';
$('status').textContent = meta.status;
$('status').className = failed ? 'failed' : 'held';
$('status-text').textContent = failed
  ? (meta.failure ? meta.failure.text : meta.status + ' at t = ' + fmt(meta.t_end, 6) + ' s')
  : 'held to t = ' + fmt(meta.t_end, 6) + ' s; largest contact angles ' + fixed(meta.max_rim_deg[0], 1) + '°, ' +
    fixed(meta.max_rim_deg[1], 1) + '° (rim at 90°)';
$('status-text').className = failed ? 'failed' : '';
if (failed) $('failure-banner').textContent = meta.failure ? meta.failure.text : meta.status;

function updatePanel(i) {
  $('r-t').textContent = fixed(T[i], 3) + ' s  of ' + fixed(meta.t_end, 3) + ' s';
  $('r-spin').textContent = signed(S.spin[i], 4) + ' rad/s';
  const dd = (k) => {
    const dx = S['dx' + k][i], dxd = meta.dxd[k - 1];
    return fixed(1e3 * dx, 4) + ' / ' + fixed(1e3 * dxd, 4) + ' mm, ' + signed(1e6 * (dx - dxd), 1) + ' µm';
  };
  $('r-dx1').textContent = dd(1);
  $('r-dx2').textContent = dd(2);
  $('r-mhat').textContent = fixed(1e3 * S.M_hat[i], 3) + ' / ' + fixed(1e3 * P.M, 3) + ' g';
  $('r-energy').textContent = fmt(1e3 * S.E[i], 8) + ' mJ';
  $('r-rim').textContent = fixed(S.rim1[i], 2) + '°, ' + fixed(S.rim2[i], 2) + '°';
  $('r-dyz').textContent = signed(1e3 * (S.Y1[i] - S.Y2[i]), 3) + ' mm, ' + signed(1e3 * (S.Z1[i] - S.Z2[i]), 3) + ' mm';
  $('failure-banner').className = failed && i === n - 1 ? 'shown' : '';
}

// ---- plots -------------------------------------------------------------------------------
const mark = failed ? meta.t_end : null;
const plots = [
  new TimePlot($('plot-spin'), { t: T, curves: [{ values: S.spin, color: '#a020c0' }], zeroLine: true, mark,
    onSeek: (t) => seekTime(t) }),
  new TimePlot($('plot-dx'), {
    t: T, scale: 1e3, mark, onSeek: (t) => seekTime(t),
    curves: [{ values: S.dx1, color: '#2f6fd6' }, { values: S.dx2, color: '#2e9e4f' }],
    refs: [{ value: meta.dxd[0], color: '#2f6fd6' }, { value: meta.dxd[1], color: '#2e9e4f' }],
  }),
];

// ---- camera and orbit --------------------------------------------------------------------
const controls = new OrbitControls(camera, canvas);
controls.enableDamping = false;
controls.screenSpacePanning = true;
// Fits the scene (base, fingers, block) into the part of the window the panels leave free.
function freeRect() {
  const w = window.innerWidth, h = window.innerHeight;
  const info = $('info').getBoundingClientRect(), plotsBox = $('plots').getBoundingClientRect();
  const bar = $('controls').getBoundingClientRect();
  let x0 = info.right + 10, x1 = plotsBox.left - 10;
  if (x1 - x0 < 0.35 * w) { x0 = 10; x1 = w - 10; }  // a narrow window: behind the panels
  const y0 = 10, y1 = bar.top - 30;
  const nx = (x) => 2 * x / w - 1, ny = (y) => 1 - 2 * y / h;
  return { x0: nx(x0), x1: nx(x1), y0: ny(y1), y1: ny(y0) };
}
let viewDirection = new THREE.Vector3(0.32, 0.28, 1).normalize();
function resetView() {
  const yMax = Math.max(...S.x.filter((_, k) => k % 3 === 1)) + P.h / 2 + 0.004;
  const corners = [];
  for (const x of [-0.046, L + 0.03]) for (const y of [-0.022, yMax]) for (const z of [-0.016, 0.016])
    corners.push(model.localToWorld(new THREE.Vector3(x, y, z)));
  const target = model.localToWorld(new THREE.Vector3(L / 2, 0.5 * (yMax - 0.022), 0));
  const dir = viewDirection;
  const fr = freeRect();
  let d = 300;
  const right = new THREE.Vector3(), up = new THREE.Vector3(), p = new THREE.Vector3();
  for (let it = 0; it < 6; ++it) {
    camera.position.copy(target).addScaledVector(dir, d);
    camera.lookAt(target);
    camera.updateMatrixWorld(true);
    camera.near = d / 50;
    camera.far = d * 20;
    camera.updateProjectionMatrix();
    let minX = Infinity, maxX = -Infinity, minY = Infinity, maxY = -Infinity;
    for (const c of corners) {
      p.copy(c).project(camera);
      minX = Math.min(minX, p.x); maxX = Math.max(maxX, p.x);
      minY = Math.min(minY, p.y); maxY = Math.max(maxY, p.y);
    }
    const halfH = d * Math.tan(THREE.MathUtils.degToRad(camera.fov / 2)), halfW = halfH * camera.aspect;
    right.setFromMatrixColumn(camera.matrixWorld, 0);
    up.setFromMatrixColumn(camera.matrixWorld, 1);
    target.addScaledVector(right, ((minX + maxX) / 2 - (fr.x0 + fr.x1) / 2) * halfW);
    target.addScaledVector(up, ((minY + maxY) / 2 - (fr.y0 + fr.y1) / 2) * halfH);
    d *= Math.max((maxX - minX) / (fr.x1 - fr.x0), (maxY - minY) / (fr.y1 - fr.y0));
  }
  camera.position.copy(target).addScaledVector(dir, d);
  camera.near = d / 50;
  camera.far = d * 20;
  camera.updateProjectionMatrix();
  controls.target.copy(target);
  controls.update();
  dirty = true;
}

let dirty = true;
controls.addEventListener('change', () => { dirty = true; });

function resize() {
  const w = window.innerWidth, h = window.innerHeight;
  renderer.setSize(w, h, false);
  camera.aspect = w / h;
  camera.updateProjectionMatrix();
  for (const p of plots) p.drawn = false;
  dirty = true;
}
window.addEventListener('resize', resize);

// ---- playback ----------------------------------------------------------------------------
const playButton = $('play');
const timeSlider = $('time');
const speedSlider = $('speed');
timeSlider.max = String(n - 1);
let playing = false;
let playTime = T[0];
let speed = 1;
let last = null;

function frameAt(t) {
  let lo = 0, hi = n - 1;
  if (t <= T[0]) return 0;
  if (t >= T[hi]) return hi;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (T[mid] <= t) lo = mid; else hi = mid;
  }
  return lo;
}
function showFrame(i) {
  frame = Math.max(0, Math.min(n - 1, i | 0));
  setFrameGeometry(frame);
  updatePanel(frame);
  timeSlider.value = String(frame);
  $('time-text').textContent = 't = ' + fixed(T[frame], 3) + ' / ' + fixed(meta.t_end, 3) + ' s';
  dirty = true;
}
function seekTime(t) {
  playTime = t;
  showFrame(frameAt(t));
}
function setPlaying(on) {
  if (on && frame >= n - 1) seekTime(T[0]);  // play again from the start
  playing = on;
  last = null;
  playButton.textContent = playing ? 'Pause' : 'Play';
}
function setSpeed(s) {
  speed = Math.min(10, Math.max(0.1, s));
  speedSlider.value = String(Math.log10(speed));
  $('speed-text').textContent = (speed < 1 ? speed.toFixed(2) : speed.toPrecision(speed < 10 ? 2 : 3)).replace(/\.?0+$/, '') + '×';
}
playButton.addEventListener('click', () => setPlaying(!playing));
timeSlider.addEventListener('input', () => {
  const i = Number(timeSlider.value);
  playTime = T[i];
  showFrame(i);
});
speedSlider.addEventListener('input', () => setSpeed(Math.pow(10, Number(speedSlider.value))));
$('reset-view').addEventListener('click', resetView);
window.addEventListener('keydown', (e) => {
  if (e.target instanceof HTMLInputElement && e.target.type !== 'range') return;
  if (e.code === 'Space') { e.preventDefault(); setPlaying(!playing); }
  else if (e.code === 'ArrowRight') { seekTime(T[Math.min(n - 1, frame + 1)]); setPlaying(false); }
  else if (e.code === 'ArrowLeft') { seekTime(T[Math.max(0, frame - 1)]); setPlaying(false); }
});

const projected = new THREE.Vector3();
const modelInverse = model.quaternion.clone().invert();
function render() {
  // The failure ring faces the camera, so it reads as a ring from any side.
  if (failRing.visible) failRing.quaternion.copy(camera.quaternion).premultiply(modelInverse);
  renderer.render(scene, camera);
  const w = window.innerWidth, h = window.innerHeight;
  for (const l of labels) {
    projected.copy(l.where()).project(camera);
    const on = projected.z < 1 && Math.abs(projected.x) < 1.2 && Math.abs(projected.y) < 1.2;
    l.el.style.display = on ? '' : 'none';
    if (on) {
      l.el.style.left = ((projected.x + 1) / 2 * w).toFixed(1) + 'px';
      l.el.style.top = ((1 - projected.y) / 2 * h).toFixed(1) + 'px';
    }
  }
  for (const p of plots) p.draw(frame);
  dirty = false;
}

function tick(now) {
  if (playing) {
    if (last !== null) {
      playTime += Math.min(0.25, (now - last) / 1000) * speed;
      if (playTime >= meta.t_end) {
        playTime = meta.t_end;
        setPlaying(false);  // the run ends here: on its last state, a failure if it failed
      }
      const i = frameAt(playTime);
      if (i !== frame) showFrame(i);
    }
    last = now;
  }
  if (dirty) render();
  requestAnimationFrame(tick);
}

resize();
resetView();
setSpeed(1);
showFrame(0);
render();
requestAnimationFrame(tick);

// ---- for tests and scripts -----------------------------------------------------------------
// project([x, y, z]) gives the CSS pixel of a point given in the frame of MODEL.md [m].
window.softpinchView = {
  meta,
  frames: n,
  time: (i) => T[i],
  state: () => ({ frame, t: T[frame], playing, speed }),
  setFrame: (i) => { setPlaying(false); seekTime(T[Math.max(0, Math.min(n - 1, i))]); render(); },
  play: () => setPlaying(true),
  pause: () => setPlaying(false),
  setSpeed,
  render,
  // Looks at the scene from direction [x, y, z] of the frame of MODEL.md (from the scene
  // towards the camera), fitted to the window as Reset view does.
  setView: (d) => {
    viewDirection = model.localToWorld(new THREE.Vector3(d[0], d[1], d[2])).sub(model.localToWorld(new THREE.Vector3()))
      .normalize();
    resetView();
    render();
  },
  project: (p) => {
    const v = model.localToWorld(new THREE.Vector3(p[0], p[1], p[2])).project(camera);
    return [(v.x + 1) / 2 * window.innerWidth, (1 - v.y) / 2 * window.innerHeight];
  },
  // A point given in the block's body frame [m], at the current frame.
  projectBody: (p) => {
    const v = block.localToWorld(new THREE.Vector3(p[0], p[1], p[2])).project(camera);
    return [(v.x + 1) / 2 * window.innerWidth, (1 - v.y) / 2 * window.innerHeight];
  },
  series: S,
  ready: true,
  readyAt: performance.now(),
};
if (!/[#&]paused\b/.test(location.hash)) setPlaying(true);
document.documentElement.dataset.ready = 'true';
