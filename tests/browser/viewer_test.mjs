// Headless Chromium loads the live 3D view and checks that the rendered
// orientation of each segment follows the stream (read back from the page),
// then saves a screenshot. usage: node viewer_test.mjs URL SCREENSHOT.png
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
  for (let i = 0; i < 8; i++) {
    // the server's state just before and just after the page's rendered quaternion: the
    // rendering must be near the stream's path between the two (on a loaded machine the reads
    // can be far apart in time while the hand moves ~15 deg/s)
    const state = async () => (await fetch(url.replace(/\/$/, '') + '/state')).json();
    const st0 = await state();
    const view = await page.evaluate(() => JSON.parse(JSON.stringify(window.htView)));
    const st1 = await state();
    for (const s of ['HAND', 'INDEX']) {
      const v = view.sensors[s].q, a = st0.sensors[s].q, b = st1.sensors[s].q;
      const offPath = angleDeg(v, a) + angleDeg(v, b) - angleDeg(a, b); // 0 on the arc from a to b
      const lag = Math.min(angleDeg(v, a), offPath);
      if (lag > 10) fail(`${s}: rendered orientation ${lag.toFixed(1)} deg away from the stream ` +
                         `(server moved ${angleDeg(a, b).toFixed(1)} deg between the reads)`);
    }
    seen.push(view.sensors.HAND.q);
    if (view.frames < 2) fail('the page does not render');
    await sleep(600);
  }
  let moved = 0;
  for (const q of seen) moved = Math.max(moved, angleDeg(seen[0], q));
  if (moved < 5) fail(`the hand did not move on the page (${moved.toFixed(1)} deg)`);
  console.log(`ok: rendered orientation follows the stream (hand moved ${moved.toFixed(1)} deg over 5 s, ` +
              `each reading within 10 deg of the server's stream)`);
  await page.screenshot({ path: shot });
  console.log('ok: screenshot ' + shot);
} catch (e) {
  fail(String(e));
} finally {
  await browser.close();
}
process.exit(ok ? 0 : 1);
