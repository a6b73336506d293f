// Headless Chromium loads the live 3D view and checks that each frame draws
// the orientation of the state the server sent (read back from the page and
// from the server's record of what it sent), that this state is recent, that
// the hand moves, then saves a screenshot. usage: node viewer_test.mjs URL SCREENSHOT.png
import { createRequire } from 'module';
import path from 'path';
import { fileURLToPath } from 'url';

// playwright-core comes from the viewer's npm install (tools/viewer/node_modules)
const here = path.dirname(fileURLToPath(import.meta.url));
const require = createRequire(path.join(here, '..', '..', 'tools', 'viewer', 'package.json'));
const { chromium } = require('playwright-core');

const [url, shot] = process.argv.slice(2);
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
const angleDeg = (a, b) => {
  const d = Math.min(1, Math.abs(a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]));
  return (2 * Math.acos(d) * 180) / Math.PI;
};
const browser = await chromium.launch({
  executablePath: '/usr/bin/chromium',
  args: ['--no-sandbox', '--disable-gpu', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--disable-quic',
         '--no-first-run', '--disable-background-networking', '--disable-component-update', '--disable-sync'],
});
let ok = true;
const fail = (m) => { console.log('FAIL: ' + m); ok = false; };
try {
  const page = await browser.newPage({ viewport: { width: 1000, height: 650 } });
  page.on('pageerror', (e) => fail('page error: ' + e.message));
  await page.goto(url);
  await page.waitForFunction(() => window.htView && window.htView.messages > 5 && window.htView.sensors.HAND
                                   && window.htView.sensors.INDEX, null, { timeout: 30000 });
  const seen = [];
  const staleReads = {};
  let maxLag = 0, frames0 = null, moved = 0, reads = 0;
  const get = async (p) => (await fetch(url.replace(/\/$/, '') + p)).json();
  // 8 reads 0.6 s apart, and on until the hand has moved 5 deg: the emulated motion script holds the
  // sensors still for up to 7 s (a rest, then translations without rotation), and a loaded start can
  // put the first 8 reads there; 40 reads (24 s) always reach a rotation, so a frozen pose still fails
  for (let i = 0; i < 40 && (i < 8 || moved < 5); i++) {
    reads++;
    // what the page's last frame drew, against the state the server sent it (the server keeps the
    // states it sent, GET /sent): the same quaternions; and how old that state is on the server's
    // clock when the page is read. (Comparing with the server's state read around the page's is not
    // a test of the page: under load the stream itself comes in bursts - the emulated sensors and the
    // pipeline are starved too - and moves 10-20 deg between a state the page got 60 ms ago and now.)
    const st0 = await get('/state');
    const view = await page.evaluate(() => JSON.parse(JSON.stringify(window.htView)));
    const sent = await get('/sent');
    const r = view.rendered;
    const src = sent.find((e) => e.t === r.t);
    if (!src) {
      fail(`the page's last frame drew a state the server did not send in the last ~10 s (t ${r.t})`);
    } else {
      for (const s of ['HAND', 'INDEX']) {
        if (!r.sensors[s] || !src.q[s]) { fail(`${s}: not drawn`); continue; }
        const d = angleDeg(r.sensors[s], src.q[s]);
        if (d > 0.01) fail(`${s}: the page drew ${d.toFixed(2)} deg away from the state it was sent`);
      }
      const lag = st0.t - r.t;
      maxLag = Math.max(maxLag, lag);
    }
    // stale is the server's word (no estimate for --stale-s): a pipeline kept off the CPU for a second (a
    // loaded machine) is stale, and shown so; a page or stream that stays stale is a failure (below)
    for (const s of ['HAND', 'INDEX']) if (view.stale[s]) { staleReads[s] = (staleReads[s] || 0) + 1; console.log(`note: ${s} shown as ${view.stale[s]}`); }
    if (view.status) fail(`the page reports: ${view.status}`);
    if (frames0 === null) frames0 = view.frames;
    if (r.sensors.HAND) {
      seen.push(r.sensors.HAND);
      moved = Math.max(moved, angleDeg(seen[0], r.sensors.HAND));
    }
    await sleep(600);
  }
  for (const s of ['HAND', 'INDEX'])
    if ((staleReads[s] || 0) > (3 * reads) / 8) fail(`${s} shown as stale in ${staleReads[s]} of ${reads} reads while streaming`);
  const frames1 = (await page.evaluate(() => window.htView.frames));
  if (!(frames1 > frames0)) fail('the page does not render');
  if (moved < 5) fail(`the hand did not move on the page (${moved.toFixed(1)} deg in ${reads} reads over ${(reads * 0.6).toFixed(1)} s)`);
  // the server sends the next state when the page has taken the last one: the page is never far behind
  if (!(maxLag < 2)) fail(`the page drew a state ${maxLag.toFixed(2)} s old`);
  console.log(`ok: the page draws the states it is sent (hand moved ${moved.toFixed(1)} deg in ${reads} reads), ` +
              `at most ${maxLag.toFixed(2)} s old, ${frames1 - frames0} frames`);
  await page.screenshot({ path: shot });
  console.log('ok: screenshot ' + shot);
} catch (e) {
  fail(String(e) + (e.cause ? ` (cause: ${e.cause})` : ''));
} finally {
  await browser.close();
}
process.exit(ok ? 0 : 1);
