// The viewer in a real browser: Debian's Chromium, headless, driven by playwright-core
// (which downloads no browser). It makes runs with the built softpinch, writes their
// view.html with `softpinch view`, opens them from disk and checks that
//   - the page loads with no console error, no page error and no network request;
//   - the scene draws: the screenshot holds the fingers' and the block's colours where
//     the run's own geometry projects them;
//   - the animation advances: screenshots at two times differ where the block is, and
//     playing moves the time, the panel and the plots' cursor;
//   - a failed run's view names its status and the failed margin, and playback ends on it;
//   - the default 6 s run's page loads quickly (the time is printed).
//
//   node browser_test.mjs --softpinch EXE --modules DIR/node_modules --work DIR [--chromium PATH]
//
// Exits 77 (ctest's SKIP_RETURN_CODE) when no Chromium is installed.
import { createRequire } from 'node:module';
import { execFileSync } from 'node:child_process';
import { existsSync, mkdirSync, rmSync, statSync, writeFileSync } from 'node:fs';
import path from 'node:path';
import { pathToFileURL } from 'node:url';
import zlib from 'node:zlib';

const SKIP = 77;
const args = {};
for (let i = 2; i < process.argv.length; i += 2) args[process.argv[i].replace(/^--/, '')] = process.argv[i + 1];
for (const k of ['softpinch', 'modules', 'work'])
  if (!args[k]) {
    console.error('usage: node browser_test.mjs --softpinch EXE --modules DIR --work DIR [--chromium PATH]');
    process.exit(2);
  }

const candidates = [args.chromium, process.env.SOFTPINCH_CHROMIUM, '/usr/bin/chromium', '/usr/bin/chromium-browser'];
const chromium = candidates.find((c) => c && existsSync(c));
if (!chromium) {
  console.log('SKIP: no Chromium found (looked for ' + candidates.filter(Boolean).join(', ') +
    '); install Debian\'s chromium (scripts/install-deps.sh) to run this test');
  process.exit(SKIP);
}
const require = createRequire(path.join(path.resolve(args.modules), 'package.json'));
const { chromium: pw } = require('playwright-core');

let failures = 0, passes = 0;
function check(ok, what) {
  if (ok) ++passes; else ++failures;
  console.log((ok ? 'ok     ' : 'FAILED ') + what);
}

// ---- a small PNG decoder (8-bit RGB or RGBA, no interlace: what Chromium writes) ----------
function decodePng(buf) {
  let off = 8, width = 0, height = 0, colorType = 0;
  const idat = [];
  while (off < buf.length) {
    const len = buf.readUInt32BE(off);
    const type = buf.toString('latin1', off + 4, off + 8);
    const body = buf.subarray(off + 8, off + 8 + len);
    if (type === 'IHDR') {
      width = body.readUInt32BE(0);
      height = body.readUInt32BE(4);
      if (body[8] !== 8 || body[12] !== 0) throw new Error('PNG: only 8-bit, non-interlaced');
      colorType = body[9];
    } else if (type === 'IDAT') idat.push(body);
    else if (type === 'IEND') break;
    off += 12 + len;
  }
  const bpp = colorType === 6 ? 4 : colorType === 2 ? 3 : 0;
  if (!bpp) throw new Error('PNG: colour type ' + colorType);
  const raw = zlib.inflateSync(Buffer.concat(idat));
  const stride = width * bpp, out = Buffer.alloc(width * height * 3);
  let prev = Buffer.alloc(stride), cur = Buffer.alloc(stride);
  for (let y = 0; y < height; ++y) {
    const f = raw[y * (stride + 1)];
    const line = raw.subarray(y * (stride + 1) + 1, (y + 1) * (stride + 1));
    for (let x = 0; x < stride; ++x) {
      const a = x >= bpp ? cur[x - bpp] : 0, b = prev[x], c = x >= bpp ? prev[x - bpp] : 0;
      let v = line[x];
      if (f === 1) v += a;
      else if (f === 2) v += b;
      else if (f === 3) v += (a + b) >> 1;
      else if (f === 4) {
        const p = a + b - c, pa = Math.abs(p - a), pb = Math.abs(p - b), pc = Math.abs(p - c);
        v += pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
      }
      cur[x] = v & 255;
    }
    for (let x = 0; x < width; ++x) for (let k = 0; k < 3; ++k) out[3 * (y * width + x) + k] = cur[x * bpp + k];
    [prev, cur] = [cur, prev];
  }
  return { width, height, rgb: out };
}
const pixel = (img, x, y) => {
  x = Math.round(x); y = Math.round(y);
  const i = 3 * (y * img.width + x);
  return [img.rgb[i], img.rgb[i + 1], img.rgb[i + 2]];
};
// The colour most pixels of a 7×7 patch around (x, y) agree on: the median of each channel.
function patchColour(img, x, y) {
  const ch = [[], [], []];
  for (let dy = -3; dy <= 3; ++dy)
    for (let dx = -3; dx <= 3; ++dx) {
      const p = pixel(img, x + dx, y + dy);
      for (let k = 0; k < 3; ++k) ch[k].push(p[k]);
    }
  return ch.map((c) => c.sort((a, b) => a - b)[c.length >> 1]);
}
const isBlue = ([r, g, b]) => b > r + 50 && b > g + 15;
const isGreen = ([r, g, b]) => g > r + 40 && g > b + 20;
const isOrange = ([r, g, b]) => r > 150 && r > b + 90 && g > b + 25 && r > g + 25;
const fmtRgb = (c) => 'rgb(' + c.join(', ') + ')';

// ---- runs -------------------------------------------------------------------------------
const work = path.resolve(args.work);
rmSync(work, { recursive: true, force: true });
mkdirSync(work, { recursive: true });
const shots = path.join(work, 'screenshots');
mkdirSync(shots, { recursive: true });
function softpinch(...a) {
  return execFileSync(args.softpinch, a, { encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'] });
}
function makeRun(name, simulateArgs) {
  const dir = path.join(work, name);
  softpinch('simulate', 'paper', ...simulateArgs, '--no-plot', '--out', dir);
  const out = softpinch('view', dir);
  const file = path.join(dir, 'view.html');
  check(existsSync(file) && out.includes('view.html'), name + ': softpinch view wrote ' + path.basename(file) + ' (' +
    (statSync(file).size / 1e6).toFixed(2) + ' MB)');
  return file;
}
const t0 = Date.now();
const heldFile = makeRun('held', ['--t-end', '1']);
// Turned by 0.03 rad about z at the start, finger 2's contact rolls past its tip's rim at 0.56 s.
const failedFile = makeRun('failed', ['--t-end', '1', '--set', 'rot0_z=0.03']);
const defaultFile = makeRun('default', []);
console.log('runs made in ' + ((Date.now() - t0) / 1000).toFixed(1) + ' s');

// ---- the browser ------------------------------------------------------------------------
// playwright-core starts it with a fresh, empty profile of its own (a new --user-data-dir).
const browser = await pw.launch({
  executablePath: chromium,
  headless: true,
  args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
    '--disable-component-update', '--disable-sync', '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
});
const viewport = { width: 1280, height: 800 };

async function open(file, hash = '#paused') {
  const context = await browser.newContext({ viewport, deviceScaleFactor: 1 });
  const page = await context.newPage();
  const problems = [];
  page.on('console', (m) => { if (m.type() === 'error') problems.push('console error: ' + m.text()); });
  page.on('pageerror', (e) => problems.push('page error: ' + e.message));
  page.on('request', (r) => {
    const u = r.url();
    if (!u.startsWith('file:') && !u.startsWith('data:') && !u.startsWith('blob:')) problems.push('network request: ' + u);
  });
  const start = Date.now();
  await page.goto(pathToFileURL(file).href + hash, { waitUntil: 'load' });
  await page.waitForFunction(() => window.softpinchView && window.softpinchView.ready, null, { timeout: 30000 });
  const loadMs = Date.now() - start;
  const readyAt = await page.evaluate(() => window.softpinchView.readyAt);
  return { context, page, problems, loadMs, readyAt };
}
const screenshot = async (page, name) => {
  const buf = await page.screenshot({ type: 'png' });
  if (name) writeFileSync(path.join(shots, name), buf);
  return decodePng(buf);
};
const textOf = (page, id) => page.evaluate((i) => document.getElementById(i).textContent, id);
// Points of frame i projected to the screen: the links' middles and two points on the
// block's face toward the camera, away from its body axes and the contacts.
const probes = (page, i) => page.evaluate((i) => {
  const v = window.softpinchView, S = v.series, P = v.meta.params;
  const at = (name) => [S[name][3 * i], S[name][3 * i + 1], S[name][3 * i + 2]];
  const x01 = at('x01'), x02 = at('x02');
  return {
    link1: v.project(x01.map((c) => 0.5 * c)),
    link2: v.project([0.5 * (P.L + x02[0]), 0.5 * x02[1], 0.5 * x02[2]]),
    block: [v.projectBody([-0.5 * P.l1, P.h / 3, -P.d / 2]), v.projectBody([0.5 * P.l2, P.h / 3, -P.d / 2])],
    corners: [-1, 1].flatMap((sx) => [-1, 1].flatMap((sy) => [-1, 1].map((sz) =>
      v.projectBody([sx > 0 ? P.l2 : -P.l1, sy * P.h / 2, sz * P.d / 2])))),
  };
}, i);
// The part of the window no panel covers (the page's own panels, as laid out).
let freeBox = null;
const measureFree = async (page) => {
  freeBox = await page.evaluate(() => {
    const r = (id) => document.getElementById(id).getBoundingClientRect();
    return { x0: r('info').right + 2, x1: r('plots').left - 2, y0: 2, y1: r('controls').top - 40 };
  });
};
const free = ([x, y]) => x > freeBox.x0 && x < freeBox.x1 && y > freeBox.y0 && y < freeBox.y1;

// ---- the held run -------------------------------------------------------------------------
{
  const { context, page, problems } = await open(heldFile);
  await measureFree(page);
  const n = await page.evaluate(() => window.softpinchView.frames);
  check(n === 501, 'held: the page holds the run\'s 501 frames (t = 0 ... 1 s every 2 ms), got ' + n);
  check((await textOf(page, 'status')) === 'held' && (await textOf(page, 'status-text')).startsWith('held to t = 1 s;'),
    'held: the status reads "held" ("' + (await textOf(page, 'status-text')) + '")');
  const webgl = await page.evaluate(() => {
    const gl = document.getElementById('scene').getContext('webgl2');
    return gl ? gl.getParameter(gl.VERSION) : null;
  });
  check(!!webgl, 'held: WebGL draws (' + webgl + ')');

  await page.evaluate(() => window.softpinchView.setFrame(0));
  const a = await screenshot(page, 'held-t0.png');
  const p0 = await probes(page, 0);
  for (const [name, pt, test] of [['finger 1', p0.link1, isBlue], ['finger 2', p0.link2, isGreen],
    ['block', p0.block[0], isOrange], ['block', p0.block[1], isOrange]]) {
    const c = patchColour(a, pt[0], pt[1]);
    check(free(pt) && test(c), 'held: ' + name + ' drawn at (' + pt.map((v) => v.toFixed(0)).join(', ') + '): ' + fmtRgb(c));
  }
  const bg = patchColour(a, 640, 20);
  check(Math.abs(bg[0] - 0xee) < 6 && Math.abs(bg[1] - 0xf1) < 6 && Math.abs(bg[2] - 0xf5) < 6,
    'held: background above the scene ' + fmtRgb(bg));

  // Two times: the screenshots differ where the block is, and hardly anywhere else.
  const last = n - 1;
  await page.evaluate((i) => window.softpinchView.setFrame(i), last);
  const b = await screenshot(page, 'held-t1.png');
  const p1 = await probes(page, last);
  const box = [...p0.corners, ...p1.corners].reduce((r, [x, y]) =>
    [Math.min(r[0], x), Math.min(r[1], y), Math.max(r[2], x), Math.max(r[3], y)], [1e9, 1e9, -1e9, -1e9]);
  let inside = 0, insideChanged = 0, outside = 0, outsideChanged = 0;
  for (let y = 0; y < viewport.height; y += 2)
    for (let x = 0; x < viewport.width; x += 2) {
      if (!free([x, y])) continue;
      const pa = pixel(a, x, y), pb = pixel(b, x, y);
      const changed = Math.abs(pa[0] - pb[0]) + Math.abs(pa[1] - pb[1]) + Math.abs(pa[2] - pb[2]) > 40;
      const near = x >= box[0] - 30 && x <= box[2] + 30 && y >= box[1] - 30 && y <= box[3] + 30;
      if (near) { ++inside; insideChanged += changed; } else { ++outside; outsideChanged += changed; }
    }
  const fin = insideChanged / inside, fout = outsideChanged / Math.max(1, outside);
  check(fin > 0.01 && fin > 4 * fout, 'held: t = 0 and t = 1 s differ around the block (' + (100 * fin).toFixed(1) +
    ' % of its pixels changed, ' + (100 * fout).toFixed(2) + ' % elsewhere)');

  // Playing moves the time, the panel and the plots' cursor.
  await page.evaluate(() => window.softpinchView.setFrame(0));
  const plotBefore = await page.evaluate(() => document.getElementById('plot-spin').toDataURL());
  const tBefore = await textOf(page, 'r-t');
  await page.evaluate(() => { window.softpinchView.setSpeed(0.5); window.softpinchView.play(); });
  await page.waitForTimeout(800);
  const st = await page.evaluate(() => window.softpinchView.state());
  const plotAfter = await page.evaluate(() => document.getElementById('plot-spin').toDataURL());
  check(st.playing && st.t > 0.05 && st.t < 1, 'held: playing at 0.5× advances the time (t = ' + st.t.toFixed(3) + ' s after 0.8 s)');
  check((await textOf(page, 'r-t')) !== tBefore && plotAfter !== plotBefore, 'held: the panel and the plot cursor follow');
  await page.evaluate(() => window.softpinchView.setFrame(250));
  await screenshot(page, 'held-t0.5.png');
  check(problems.length === 0, 'held: no console error, page error or network request' +
    (problems.length ? ': ' + problems.join('; ') : ''));
  await context.close();
}

// ---- the failed run -----------------------------------------------------------------------
{
  const { context, page, problems } = await open(failedFile, '');
  const meta = await page.evaluate(() => window.softpinchView.meta);
  const status = await textOf(page, 'status'), text = await textOf(page, 'status-text');
  check(meta.status !== 'held' && status === meta.status && text.startsWith(meta.status + ' at t = ') &&
    text.includes('margin'), 'failed: the view names its status and margin: "' + text + '"');
  // It plays by itself (no #paused) and ends on the failure; 10× gets there quickly.
  await page.evaluate(() => window.softpinchView.setSpeed(10));
  await page.waitForFunction(() => !window.softpinchView.state().playing, null, { timeout: 20000 });
  const st = await page.evaluate(() => window.softpinchView.state());
  const banner = await page.evaluate(() => {
    const b = document.getElementById('failure-banner');
    return { shown: getComputedStyle(b).display !== 'none', text: b.textContent };
  });
  check(st.frame === meta.frames - 1 && banner.shown && banner.text === text,
    'failed: playback ends on the failure at t = ' + st.t + ' s, and the banner says so');
  await screenshot(page, 'failed-end.png');
  check(problems.length === 0, 'failed: no console error, page error or network request' +
    (problems.length ? ': ' + problems.join('; ') : ''));
  await context.close();
}

// ---- the default 6 s run: load time -------------------------------------------------------
{
  const { context, page, problems, loadMs, readyAt } = await open(defaultFile);
  const n = await page.evaluate(() => window.softpinchView.frames);
  const mb = statSync(defaultFile).size / 1e6;
  console.log('default 6 s run: ' + n + ' frames, ' + mb.toFixed(2) + ' MB; ready ' + readyAt.toFixed(0) +
    ' ms after navigation started (' + loadMs + ' ms from goto to ready, as seen by the test)');
  check(n === 3001 && loadMs < 10000, 'default: the 6 s run loads in ' + loadMs + ' ms (' + n + ' frames)');
  await page.evaluate(() => window.softpinchView.setFrame(1500));
  await screenshot(page, 'default-t3.png');
  // From finger 2's side and below: the contact path on its face.
  await page.evaluate(() => { window.softpinchView.setView([1, 0.5, -0.9]); window.softpinchView.setFrame(3000); });
  await screenshot(page, 'default-side-t6.png');
  check(problems.length === 0, 'default: no console error, page error or network request' +
    (problems.length ? ': ' + problems.join('; ') : ''));
  await context.close();
}

await browser.close();
console.log('screenshots in ' + shots);
console.log(passes + ' passed, ' + failures + ' failed');
process.exit(failures ? 1 : 0);
