// Headless Chromium loads the viewer during a live HAND_JOINTS stream and checks what the page drew
// against the state the server sent it (GET /sent keeps them): every bone of the last frame starts at
// its joint (the root at the origin, a single child at its parent's distal end), points along its
// segment's x axis turned by the streamed quaternion and is as long as the config says; the truth
// skeleton likewise (its root put on the estimate's); the joint angle list shows the streamed angles
// in degrees with the truth's, and the flags; hostile messages are counted; then a screenshot.
// Catches: the quaternion's components in the wrong order or conjugated, bones along another axis,
// children not hung on their parent's end, lengths ignored, the list in radians or of another state,
// a string from the network (the heading, with markup in it) put into the page unescaped.
// usage: node skeleton_test.mjs URL SCREENSHOT.png
import { createRequire } from 'module';
import path from 'path';
import { fileURLToPath } from 'url';

const here = path.dirname(fileURLToPath(import.meta.url));
const require = createRequire(path.join(here, '..', '..', 'tools', 'viewer', 'package.json'));
const { chromium } = require('playwright-core');

const [url, shot] = process.argv.slice(2);
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const norm = (a) => Math.hypot(a[0], a[1], a[2]);
const angDeg = (a, b) => (Math.acos(Math.max(-1, Math.min(1, (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) / (norm(a) * norm(b))))) * 180) / Math.PI;
const xOf = ([w, x, y, z]) => [1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y)]; // R(q) (1, 0, 0)
const qmul = ([w1, x1, y1, z1], [w2, x2, y2, z2]) => [w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
  w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2];
const conj = ([w, x, y, z]) => [w, -x, -y, -z];
// float32 world matrices: a few 1e-5 deg; 0.05 deg and 20 um leave room, a wrong formula is off by degrees
const TOL_DEG = 0.05, TOL_M = 2e-5;

const browser = await chromium.launch({
  executablePath: '/usr/bin/chromium',
  args: ['--no-sandbox', '--disable-gpu', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--disable-quic',
         '--no-first-run', '--disable-background-networking', '--disable-component-update', '--disable-sync'],
});
let ok = true;
const fail = (m) => { console.log('FAIL: ' + m); ok = false; };
try {
  const page = await browser.newPage({ viewport: { width: 1200, height: 760 } });
  page.on('pageerror', (e) => fail('page error: ' + e.message));
  await page.goto(url);
  await page.waitForFunction(() => window.htView && window.htView.rendered && window.htView.rendered.hand
                                   && window.htView.rendered.truth, null, { timeout: 60000 });
  const get = async (p) => (await fetch(url.replace(/\/$/, '') + p)).json();
  const st = await get('/state');
  const names = st.hand.segments.map((s) => s.name), parents = st.hand.segments.map((s) => s.parent);
  const nKids = names.map((_, i) => parents.filter((p) => p === i).length);
  let checkedBones = 0, checkedCells = 0, worstDeg = 0, worstM = 0, frames0 = null;
  const dirs = [];
  for (let k = 0; k < 8; k++) {
    const view = await page.evaluate(() => ({
      ...JSON.parse(JSON.stringify(window.htView)),
      rows: [...document.querySelectorAll('#joints tbody tr')].map((tr) => [...tr.cells].map((c) => c.textContent)),
      skeletonText: document.getElementById('skeleton').textContent,
      injected: document.getElementById('inj') !== null,
    }));
    const sent = await get('/sent');
    if (frames0 === null) frames0 = view.frames;
    const r = view.rendered;
    const src = sent.find((e) => e.t === r.t);
    if (!src || !src.hand) { fail(`the last frame drew a state the server did not send (t ${r.t})`); continue; }
    const h = src.hand;
    if (h.names.join() !== names.join()) fail('the model changed during the test');
    // the estimate
    const rootIdx = parents.indexOf(-1);
    names.forEach((n, i) => {
      const b = r.hand[n];
      if (!b) { fail(`${n}: no bone drawn`); return; }
      const d = sub(b.end, b.start);
      const e = angDeg(d, xOf(h.q[i]));
      const eL = Math.abs(norm(d) - h.lengths_m[i]);
      worstDeg = Math.max(worstDeg, e); worstM = Math.max(worstM, eL);
      if (e > TOL_DEG) fail(`${n}: the bone points ${e.toFixed(3)} deg away from its segment's x (q ${h.q[i].map((x) => x.toFixed(3))})`);
      if (eL > TOL_M) fail(`${n}: the bone is ${norm(d).toFixed(5)} m long, the config says ${h.lengths_m[i]}`);
      const p = parents[i];
      if (p === -1) {
        if (norm(b.start) > TOL_M) fail(`${n}: the root does not start at the origin (${b.start})`);
      } else {
        const gap = norm(sub(b.start, r.hand[names[p]].end));
        const allowed = nKids[p] > 1 ? 0.4 * h.lengths_m[p] + TOL_M : TOL_M; // siblings spread across the parent's end
        if (gap > allowed) fail(`${n}: starts ${gap.toFixed(4)} m from its parent's distal end (allowed ${allowed.toFixed(4)})`);
      }
      checkedBones++;
    });
    if (k === 0 || k === 7) console.log(`note: the index3 bone ${JSON.stringify(r.hand.index3)}`);
    dirs.push(xOf(h.q[names.indexOf('index3')]));
    // the truth, its root on the estimate's
    if (!r.truth || !src.hand_truth) fail('no truth skeleton drawn');
    else {
      const t = src.hand_truth;
      const align = qmul(h.q[rootIdx], conj(t.q[rootIdx]));
      names.forEach((n, i) => {
        const b = r.truth[n];
        if (!b) { fail(`truth ${n}: not drawn`); return; }
        const e = angDeg(sub(b.end, b.start), xOf(qmul(align, t.q[i])));
        worstDeg = Math.max(worstDeg, e);
        if (e > TOL_DEG) fail(`truth ${n}: ${e.toFixed(3)} deg away from its (aligned) x`);
        checkedBones++;
      });
    }
    // the angle list: the state the page last took (server_t), read from the page's table
    const tab = sent.find((e) => e.t === view.server_t);
    if (!tab || !tab.hand) { fail(`the table shows a state the server did not send (t ${view.server_t})`); continue; }
    if (view.rows.length !== names.length - 1) fail(`${view.rows.length} rows in the joint list, ${names.length - 1} joints`);
    for (const cells of view.rows) {
      const i = names.indexOf(cells[0]);
      if (i < 0) { fail(`a row for an unknown segment ${cells[0]}`); continue; }
      const want = tab.hand.angles_deg[i], tw = tab.hand_truth && tab.hand_truth.angles_deg[i];
      for (let a = 0; a < 3; a++) {
        const cell = cells[2 + a].trim();
        if (a >= want.length) { if (cell !== '') fail(`${cells[0]}: a value in column ${a} its joint type has not (${cell})`); continue; }
        const v = parseFloat(cell), tv = parseFloat((cell.match(/\(([-0-9.]+)\)/) || [])[1]);
        if (!(Math.abs(v - want[a]) <= 0.051)) fail(`${cells[0]} angle ${a}: the list says ${cell}, the stream ${want[a].toFixed(2)} deg`);
        if (tw && !(Math.abs(tv - tw[a]) <= 0.051)) fail(`${cells[0]} angle ${a}: the truth in the list ${cell}, the stream's ${tw[a].toFixed(2)}`);
        checkedCells++;
      }
    }
    const row = (n) => view.rows.find((c) => c[0] === n) || [];
    if (!/low quality/.test(row('index2')[5] || '')) fail(`index2 (LOW_QUALITY) not flagged: ${row('index2')}`);
    if (!/invalid/.test(row('middle2')[5] || '')) fail(`middle2 (not VALID) not flagged: ${row('middle2')}`);
    if (/invalid|low/.test(row('ring2')[5] || '')) fail(`ring2 flagged though valid: ${row('ring2')}`);
    if (view.injected || !view.skeletonText.includes('<img id="inj"')) fail(`the heading's markup was not shown as text: ${view.skeletonText}`);
    if (!/--config glove16\.conf/.test(view.skeletonText)) fail(`the page does not say where the lengths come from: ${view.skeletonText}`);
    await sleep(600);
  }
  let moved = 0;
  for (const d of dirs) moved = Math.max(moved, angDeg(dirs[0], d));
  if (moved < 5) fail(`the index3 bone did not move (${moved.toFixed(1)} deg over the reads)`);
  const v1 = await page.evaluate(() => ({ frames: window.htView.frames, bad: window.htView.bad, status: window.htView.status }));
  if (!(v1.frames > frames0)) fail('the page does not render');
  if (!(v1.bad > 0 && /bad message/.test(v1.status))) fail(`the hostile HAND_JOINTS are not counted on the page (bad ${v1.bad}, "${v1.status}")`);
  const s1 = await get('/state');
  if (!(s1.bad_by_channel.HAND_JOINTS > 0)) fail(`the server counted no bad HAND_JOINTS (${JSON.stringify(s1.bad_by_channel)})`);
  console.log(`ok: ${checkedBones} bones drawn along their segments' x (worst ${worstDeg.toFixed(4)} deg, length ${(worstM * 1e6).toFixed(1)} um), ` +
              `${checkedCells} angle cells as streamed, the index3 bone moved ${moved.toFixed(1)} deg, ${v1.bad} bad messages counted (${s1.last_bad})`);
  await page.screenshot({ path: shot });
  console.log('ok: screenshot ' + shot);
} catch (e) {
  fail(String(e) + (e.cause ? ` (cause: ${e.cause})` : ''));
} finally {
  await browser.close();
}
process.exit(ok ? 0 : 1);
