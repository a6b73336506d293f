// The glove in 3D: with HAND_JOINTS (ht-hand) the hand's skeleton, every segment a bone along its x
// axis from its joint, and the joint angles listed; without it (the paper's set-up) the back of the hand
// and the index segment follow ORIENT_HAND / ORIENT_INDEX.
import * as THREE from './three.module.js';

const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
renderer.setSize(window.innerWidth, window.innerHeight);
document.body.appendChild(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0x15181d);
const camera = new THREE.PerspectiveCamera(45, window.innerWidth / window.innerHeight, 0.01, 100);
camera.position.set(0.35, 0.3, 0.45);
camera.lookAt(0, 0, 0);
scene.add(new THREE.HemisphereLight(0xffffff, 0x334455, 1.2));
const sun = new THREE.DirectionalLight(0xffffff, 1.5);
sun.position.set(1, 2, 1);
scene.add(sun);
scene.add(new THREE.GridHelper(1, 10, 0x445566, 0x2a3038));

// handtrack's reference frames are z-up; three.js is y-up
const world = new THREE.Group();
world.rotation.x = -Math.PI / 2;
scene.add(world);
world.add(new THREE.AxesHelper(0.12));

const hand = new THREE.Group();
const palm = new THREE.Mesh(new THREE.BoxGeometry(0.08, 0.09, 0.02), new THREE.MeshStandardMaterial({ color: 0xd9a36f }));
hand.add(palm);
hand.add(new THREE.AxesHelper(0.06));
world.add(hand);
const index = new THREE.Group();
const finger = new THREE.Mesh(new THREE.BoxGeometry(0.018, 0.08, 0.016), new THREE.MeshStandardMaterial({ color: 0xe8b88a }));
finger.position.set(0, 0.04, 0);
index.add(finger);
index.add(new THREE.AxesHelper(0.04));
world.add(index);

const segments = { HAND: hand, INDEX: index };
// state the tests read back: the quaternion each segment was last rendered with, the server's time of
// the state it came from, and what the page shows about staleness and bad messages; with a hand, each
// bone's rendered start and end (handtrack frame, m) and the joint angle list's cells
window.htView = { frames: 0, messages: 0, sensors: {}, server_t: null, stale: {}, bad: 0, status: '',
                  rendered: { t: null, sensors: {}, hand: null, truth: null }, angles: {}, skeleton: '' };

// ---- the skeleton (HAND_JOINTS): segment frame x distal, z dorsal (docs/hand.md) ----
const BONE_R = 0.006, JOINT_R = 0.0085;
const boneGeom = new THREE.CylinderGeometry(BONE_R, BONE_R * 0.8, 1, 12).rotateZ(-Math.PI / 2).translate(0.5, 0, 0);
const jointGeom = new THREE.SphereGeometry(JOINT_R, 14, 10);
const colours = { ok: 0xe8b88a, low: 0xff9933, invalid: 0x778088 };
function material(colour, faint) {
  return new THREE.MeshStandardMaterial({ color: colour, transparent: faint, opacity: faint ? 0.35 : 1, depthWrite: !faint });
}
// one skeleton: a group per segment at its joint, turned by its quaternion, with its bone (scaled to the
// length along x) and the joint's sphere; rebuilt when the model (names, parents, lengths) changes
function makeSkeleton(faint) {
  const sk = { group: new THREE.Group(), key: '', bones: [], names: [], faint };
  world.add(sk.group);
  return sk;
}
const skel = makeSkeleton(false), truthSkel = makeSkeleton(true);
function build(sk, h) {
  const key = JSON.stringify([h.segments.map((s) => [s.name, s.parent]), h.lengths_m]);
  if (key === sk.key) return;
  for (const b of sk.bones) {
    sk.group.remove(b.obj);
    b.bone.material.dispose(); b.joint.material.dispose();
    if (b.bone.geometry !== boneGeom) b.bone.geometry.dispose();
  }
  sk.bones = [];
  sk.key = key;
  h.segments.forEach((s, i) => {
    const obj = new THREE.Group();
    const L = h.lengths_m[i];
    const isRoot = s.parent === -1;
    // the root (the back of the hand) as a plate as wide as its children are spread, the others as bones
    const bone = isRoot ? new THREE.Mesh(new THREE.BoxGeometry(1, 1, 1).translate(0.5, 0, 0), material(colours.ok, sk.faint))
                        : new THREE.Mesh(boneGeom, material(colours.ok, sk.faint));
    bone.scale.set(L, isRoot ? Math.max(spread(h, i), 0.5 * L) + 2 * BONE_R : 1, isRoot ? 0.012 : 1);
    const joint = new THREE.Mesh(jointGeom, material(colours.ok, sk.faint));
    obj.add(bone); obj.add(joint);
    sk.group.add(obj);
    sk.bones.push({ obj, bone, joint, L, name: s.name });
  });
}
// the model has no joint offsets: a segment's children start at its distal end, several of them spread
// across it along its y (the first at +y: for a right hand the thumb) over 0.8 of its length
function spread(h, p) {
  const n = h.segments.filter((s) => s.parent === p).length;
  return n > 1 ? 0.8 * h.lengths_m[p] : 0;
}
function quat(q) { return new THREE.Quaternion(q[1], q[2], q[3], q[0]).normalize(); } // three.js: x, y, z, w
// places the bones: returns [{name, start, end}] in the handtrack frame
function pose(sk, h, qs) {
  const n = h.segments.length, start = new Array(n), end = new Array(n), done = new Array(n).fill(false);
  const children = {};
  h.segments.forEach((s, i) => { (children[s.parent] = children[s.parent] || []).push(i); });
  const place = (i, at) => {  // parents first (the server refused cycles and parents out of range)
    const q = quat(qs[i]);
    start[i] = at;
    end[i] = new THREE.Vector3(h.lengths_m[i], 0, 0).applyQuaternion(q).add(at);
    const b = sk.bones[i];
    b.obj.position.copy(at);
    b.obj.quaternion.copy(q);
    done[i] = true;
    const kids = children[i] || [];
    const w = spread(h, i);
    kids.forEach((c, k) => {
      const off = kids.length > 1 ? new THREE.Vector3(0, w * (0.5 - k / (kids.length - 1)), 0).applyQuaternion(q) : new THREE.Vector3();
      place(c, end[i].clone().add(off));
    });
  };
  for (const r of children[-1] || []) place(r, new THREE.Vector3(0, 0, 0));
  h.segments.forEach((s, i) => {
    const c = !s.valid ? colours.invalid : (s.low_quality ? colours.low : colours.ok);
    sk.bones[i].bone.material.color.setHex(c);
    sk.bones[i].joint.material.color.setHex(c);
    sk.bones[i].obj.visible = done[i];
  });
}
let handCamera = false;
function drawHand(h, truth) {
  skel.group.visible = !!h;
  if (h && !handCamera) {
    // closer than for the box and stick, the hand (x distal from the origin) low in the picture, below the panels
    camera.position.set(-0.2, 0.45, 0.55);
    camera.lookAt(0.08, 0.14, 0);
    handCamera = true;
  }
  hand.visible = index.visible = !h;  // the box and stick: sessions without HAND_JOINTS
  if (!h) { truthSkel.group.visible = false; return; }
  build(skel, h);
  pose(skel, h, h.segments.map((s) => s.q));
  const show = document.getElementById('show-truth').checked && truth && truth.segments.length === h.segments.length;
  truthSkel.group.visible = !!show;
  if (show) {
    // the truth with its root on the estimate's root: the fingers' differences are the joint angles' errors
    // (the simulator's world frame and the root sensor's levelled frame differ in heading)
    const tr = truth.segments.findIndex((s) => s.parent === -1), er = h.segments.findIndex((s) => s.parent === -1);
    const align = quat(h.segments[er].q).multiply(quat(truth.segments[tr].q).invert());
    const len = {};
    h.segments.forEach((s, i) => { len[s.name] = h.lengths_m[i]; });  // the estimate's lengths, by name
    const t = { ...truth, lengths_m: truth.segments.map((s, i) => len[s.name] ?? truth.lengths_m[i]) };
    build(truthSkel, t);
    pose(truthSkel, t, truth.segments.map((s) => { const q = align.clone().multiply(quat(s.q)); return [q.w, q.x, q.y, q.z]; }));
  }
}
const AXES = ['flexion', 'abduction', 'axial'];
function angleTable(h, truth) {
  const box = document.getElementById('hand');
  box.style.display = h ? '' : 'none';
  window.htView.angles = {};
  if (!h) return;
  const tr = {};
  if (truth) for (const s of truth.segments) tr[s.name] = s;
  const age = h.stale ? `<span class="bad">stale: last step ${h.age_s === null ? '?' : fmt(h.age_s, 1)} s ago</span>; ` : '';
  window.htView.handStale = !!h.stale;
  const info = `${age}${esc(h.model || '(no model)')}, heading ${esc(h.heading)}, ${h.segments.length} segments; ` +
    `lengths from ${esc(h.lengths_from)}${truth ? '; truth: HAND_JOINTS_TRUTH' : ''}`;
  document.getElementById('skeleton').innerHTML = info;
  window.htView.skeleton = document.getElementById('skeleton').textContent;
  const rows = [];
  for (const s of h.segments) {
    if (s.parent === -1) continue;
    const cells = [0, 1, 2].map((a) => (a < s.angles_deg.length ? fmt(s.angles_deg[a], 1) : ''));
    const t = tr[s.name];
    const tcells = [0, 1, 2].map((a) => (t && a < t.angles_deg.length ? fmt(t.angles_deg[a], 1) : ''));
    const notes = [!s.valid && 'invalid', s.low_quality && `low quality (residual ${fmt(s.residual_deg, 1)}°)`, s.heading_weak && 'heading weak'].filter(Boolean);
    window.htView.angles[s.name] = { cells, truth: tcells, notes: notes.join(', ') };
    const cls = !s.valid ? 'bad' : (s.low_quality ? 'warn' : '');
    rows.push(`<tr class="${cls}"><td>${esc(s.name)}</td><td>${esc(s.joint)}</td>` +
      cells.map((c, a) => `<td>${c}${truth && tcells[a] !== '' ? ` <span class="truth">(${tcells[a]})</span>` : ''}</td>`).join('') +
      `<td>${esc(notes.join(', '))}</td></tr>`);
  }
  document.querySelector('#joints tbody').innerHTML = rows.join('');
  document.getElementById('joints-truth').style.display = truth ? '' : 'none';
}

function apply(name, q) {
  const obj = segments[name];
  if (!obj) return;
  obj.quaternion.set(q[1], q[2], q[3], q[0]); // three.js: x, y, z, w
  window.htView.sensors[name] = { q: [obj.quaternion.w, obj.quaternion.x, obj.quaternion.y, obj.quaternion.z] };
}

function fmt(v, d = 2) { return v === null || v === undefined ? '–' : Number(v).toFixed(d); }
// names and texts come from the network: never markup
function esc(v) {
  return String(v).replace(/[&<>"']/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;', "'": '&#39;' })[c]);
}

function update(st) {
  window.htView.server_t = st.t;
  window.htView.hand = st.hand ? { utime: st.hand.utime, n: st.hand.n } : null;
  drawHand(st.hand, st.hand_truth);
  angleTable(st.hand, st.hand_truth);
  const src = st.source === 'live' ? '(live)' : `(replay ${st.source}${st.replay && st.replay.done ? ', ended' : ''})`;
  document.getElementById('source').textContent = src;
  const rows = [];
  for (const [name, s] of Object.entries(st.sensors).sort()) {
    apply(name, s.q);
    // the driver's state is its last DRIVER_STATUS: with no estimate for stale_s it is not believed
    const stale = s.stale;
    const age = s.age_s === null || s.age_s === undefined ? 'no data' : (stale ? `stale ${fmt(s.age_s, 1)} s` : `${fmt(s.age_s, 1)} s`);
    window.htView.stale[name] = stale ? age : '';
    const drv = stale ? 'bad' : (s.driver === 'streaming' ? 'good' : (s.driver === 'unknown' ? '' : 'bad'));
    rows.push(`<tr><td>${esc(name)}</td><td class="${drv}">${esc(s.driver)}${stale ? ' (stale)' : ''}</td>` +
      `<td class="${stale ? 'bad' : ''}">${esc(age)}</td><td>${fmt(s.rate_hz, 0)} Hz</td>` +
      `<td>${s.static ? 'yes' : 'no'}</td><td class="${s.mag_disturbed ? 'warn' : 'good'}">${s.mag_disturbed ? 'disturbed' : 'ok'}</td>` +
      `<td>${fmt(s.alpha)}</td><td>${fmt(s.mu)}</td></tr>`);
  }
  document.querySelector('#sensors tbody').innerHTML = rows.join('');
  document.getElementById('sensors').style.display = rows.length ? '' : 'none';
  const notes = [];
  window.htView.bad = st.bad || 0;
  if (st.bad) notes.push(`${st.bad} bad message${st.bad === 1 ? '' : 's'} skipped (last: ${st.last_bad})`);
  if (st.receiver && st.receiver.errors) notes.push(`receiver: ${st.receiver.errors} errors (last: ${st.receiver.last_error})`);
  if (st.replay && st.replay.error) notes.push(`log: ${st.replay.error}`);
  if (st.replay && st.replay.damage) notes.push(`log damaged: ${st.replay.damage}`);
  const status = document.getElementById('status');
  status.textContent = notes.join(' · ');
  window.htView.status = status.textContent;
  // the index hangs off the front edge of the hand
  const tip = new THREE.Vector3(0, 0.045, 0).applyQuaternion(hand.quaternion);
  index.position.copy(tip);
  document.getElementById('pose').textContent = st.pose ? `index flexion ${fmt(st.pose.flexion_deg, 1)}°` : '';
}

function connect() {
  const ws = new WebSocket(`ws://${location.host}/ws`);
  const conn = document.getElementById('conn');
  ws.onopen = () => { conn.textContent = 'connected'; };
  ws.onmessage = (ev) => {
    window.htView.messages++;
    try {
      update(JSON.parse(ev.data));
    } finally {
      ws.send('ack'); // the server sends the next state when this one is taken: a slow page never lags behind
    }
  };
  ws.onclose = () => { conn.textContent = 'disconnected: retrying'; setTimeout(connect, 1000); };
}
connect();

window.addEventListener('resize', () => {
  camera.aspect = window.innerWidth / window.innerHeight;
  camera.updateProjectionMatrix();
  renderer.setSize(window.innerWidth, window.innerHeight);
});
(function loop() {
  renderer.render(scene, camera);
  // what this frame drew, and the server time of the state it came from
  const r = { t: window.htView.server_t, sensors: {} };
  for (const [name, obj] of Object.entries(segments)) {
    if (window.htView.sensors[name]) r.sensors[name] = [obj.quaternion.w, obj.quaternion.x, obj.quaternion.y, obj.quaternion.z];
  }
  // the bones this frame drew, read back from the scene (their world matrices) into the handtrack frame
  const bonesOf = (sk) => {
    if (!sk.group.visible) return null;
    const out = {};
    for (const b of sk.bones) {
      if (!b.obj.visible) continue;
      const a = world.worldToLocal(b.obj.localToWorld(new THREE.Vector3(0, 0, 0)));
      const e = world.worldToLocal(b.obj.localToWorld(new THREE.Vector3(b.L, 0, 0)));
      out[b.name] = { start: a.toArray(), end: e.toArray() };
    }
    return out;
  };
  r.hand = bonesOf(skel);
  r.truth = bonesOf(truthSkel);
  window.htView.rendered = r;
  window.htView.frames++;
  requestAnimationFrame(loop);
})();
