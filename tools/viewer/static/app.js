// The glove in 3D: the back of the hand and the index segment follow ORIENT_HAND / ORIENT_INDEX.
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
// the state it came from, and what the page shows about staleness and bad messages
window.htView = { frames: 0, messages: 0, sensors: {}, server_t: null, stale: {}, bad: 0, status: '',
                  rendered: { t: null, sensors: {} } };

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
  const notes = [];
  window.htView.bad = st.bad || 0;
  if (st.bad) notes.push(`${st.bad} bad message${st.bad === 1 ? '' : 's'} skipped (last: ${st.last_bad})`);
  if (st.receiver && st.receiver.errors) notes.push(`receiver: ${st.receiver.errors} errors (last: ${st.receiver.last_error})`);
  if (st.replay && st.replay.error) notes.push(`log: ${st.replay.error}`);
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
  window.htView.rendered = r;
  window.htView.frames++;
  requestAnimationFrame(loop);
})();
