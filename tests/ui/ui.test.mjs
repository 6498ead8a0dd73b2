// End-to-end test of graspd's web viewer (/ui) in headless Debian Chromium, driven by
// playwright-core. Starts the real graspd twice (open, and with --api-token), opens /ui, plans,
// and checks what the page shows against the API's own answer to the same request.
//
//   node ui.test.mjs --graspd build/release/server/graspd --artifacts build/release/artifacts
//
// Exits 77 (ctest: skipped) when /usr/bin/chromium is missing; scripts/install-deps installs it.

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { spawn, execFile } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { promisify } from 'node:util';

import { discPng, grayPng } from './png.mjs';

const HERE = path.dirname(fileURLToPath(import.meta.url));
const ROOT = path.resolve(HERE, '..', '..');
const CHROMIUM = '/usr/bin/chromium';
const CHROMIUM_FLAGS = [
  '--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-quic',
  '--no-first-run', '--disable-component-update', '--disable-sync',
];
const TOKEN = 'secret';

function option(name, fallback) {
  const i = process.argv.indexOf(`--${name}`);
  return i > 0 && i + 1 < process.argv.length ? process.argv[i + 1] : fallback;
}

const GRASPD = path.resolve(option('graspd', process.env.GRASPD || path.join(ROOT, 'build/release/server/graspd')));
const ARTIFACTS = path.resolve(option('artifacts', process.env.GRASPD_UI_ARTIFACTS || path.join(os.tmpdir(), 'graspd-ui-artifacts')));

if (!fs.existsSync(CHROMIUM)) {
  console.log(`SKIPPED: ${CHROMIUM} is missing (scripts/install-deps installs Debian's chromium)`);
  process.exit(77);
}

const { chromium } = await import('playwright-core').catch((err) => {
  console.error(`playwright-core is not installed in ${HERE}/node_modules (scripts/install-deps runs npm ci there): ${err.message}`);
  process.exit(1);
});

// ------------------------------------------------------------------ graspd

/// Starts graspd on a free loopback port; resolves once /readyz answers 200.
async function startGraspd(...flags) {
  assert.ok(fs.existsSync(GRASPD), `no graspd at ${GRASPD} (pass --graspd PATH)`);
  const child = spawn(GRASPD, ['--host', '127.0.0.1', '--port', '0', '--workers', '2', ...flags],
    { stdio: ['ignore', 'pipe', 'pipe'] });
  let log = '';
  child.stderr.on('data', (d) => { log = (log + d).slice(-20000); });
  const port = await new Promise((resolve, reject) => {
    let out = '';
    const timer = setTimeout(() => reject(new Error(`graspd printed no port in 10 s:\n${out}\n${log}`)), 10000);
    child.stdout.on('data', (d) => {
      out += d;
      const m = out.match(/graspd listening on 127\.0\.0\.1:(\d+)/);
      if (m) {
        clearTimeout(timer);
        resolve(Number(m[1]));
      }
    });
    child.on('exit', (code) => reject(new Error(`graspd exited with ${code}:\n${log}`)));
  });
  const base = `http://127.0.0.1:${port}`;
  const until = Date.now() + 30000;
  for (;;) {
    const r = await fetch(`${base}/readyz`).catch(() => null);
    if (r && r.status === 200) break;
    if (Date.now() > until) throw new Error(`graspd at ${base} not ready in 30 s:\n${log}`);
    await new Promise((f) => setTimeout(f, 50));
  }
  return {
    base,
    log: () => log,
    stop: () => new Promise((resolve) => {
      if (child.exitCode !== null) return resolve();
      child.on('exit', resolve);
      child.kill('SIGTERM');
    }),
  };
}

async function planJson(server, body, headers = {}) {
  const r = await fetch(`${server.base}/v1/grasps`, {
    method: 'POST', headers: { 'Content-Type': 'application/json', ...headers }, body: JSON.stringify(body),
  });
  return { status: r.status, data: await r.json() };
}

// ------------------------------------------------------------------ the browser

let open;
let secured;
let context;
let userDataDir;
const DISC_PNG = discPng(320, 120);  // at 4 px/mm: a disc of radius 30 mm, like examples/requests/disc.json

before(async () => {
  fs.mkdirSync(ARTIFACTS, { recursive: true });
  [open, secured] = await Promise.all([startGraspd(), startGraspd('--api-token', TOKEN)]);
  userDataDir = fs.mkdtempSync(path.join(os.tmpdir(), 'graspd-ui-chromium-'));
  context = await chromium.launchPersistentContext(userDataDir, {
    executablePath: CHROMIUM,
    headless: true,
    args: CHROMIUM_FLAGS,
    viewport: { width: 1280, height: 1000 },
  });
});

after(async () => {
  if (context) await context.close();
  if (userDataDir) fs.rmSync(userDataDir, { recursive: true, force: true });
  await Promise.all([open, secured].filter(Boolean).map((s) => s.stop()));
});

/// A fresh page on /ui of server; page errors fail the test that opened it.
async function openUi(server) {
  const page = await context.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  page.on('console', (m) => {
    if (m.type() === 'error' && !/status of 4\d\d/.test(m.text())) errors.push(m.text());
  });
  await page.goto(`${server.base}/ui`);
  await page.waitForSelector('body[data-ready="true"]');
  page.errors = errors;
  return page;
}

/// The request bodies the page POSTs to /v1/grasps, as sent.
function recordPlans(page) {
  const sent = [];
  page.on('request', (req) => {
    if (req.method() === 'POST' && new URL(req.url()).pathname === '/v1/grasps') {
      sent.push({ url: req.url(), headers: req.headers(), body: req.postDataBuffer() });
    }
  });
  return sent;
}

async function planOnPage(page) {
  await page.click('#plan');
  await page.waitForFunction(() => document.querySelector('#status').textContent.startsWith('answered') ||
    !document.querySelector('#problem').hidden);
}

function parsePoints(text) {
  return text.trim().split(/\s+/).map((p) => p.split(',').map(Number));
}

function assertClose(actual, expected, tolerance, what) {
  assert.ok(Math.abs(actual - expected) <= tolerance, `${what}: ${actual} vs ${expected}`);
}

/// The page shows RESULT r: Q, picture, curve, grasps table, timing and cache. flip: -1 when the
/// picture is y-up (a polygon), 1 for the image frame.
async function assertShowsResult(page, r, flip) {
  assert.equal(await page.textContent('#q-value'), r.best.q.toFixed(4));
  assert.equal(await page.getAttribute('#q-value', 'data-q'), String(r.best.q));

  // The grasp picture: every link's outer quad where the API puts it.
  const quads = await page.$$eval('#grasp-svg polygon.link-outer', (els) => els.map((e) => e.getAttribute('points')));
  assert.equal(quads.length, r.best.links.length);
  r.best.links.forEach((link, i) => {
    parsePoints(quads[i]).forEach(([x, y], k) => {
      assertClose(x, link.outer[k][0], 1e-3, `link ${link.name} x`);
      assertClose(y, flip * link.outer[k][1], 1e-3, `link ${link.name} y`);
    });
  });
  const contacts = r.best.links.filter((l) => l.contact && l.contact.area_mm2 > 0).length;
  assert.equal(await page.locator('#grasp-svg circle.contact').count(), contacts);

  // Closure contacts: a table row, a point and its inward normal on the picture for each.
  const closure = r.best.closure;
  assert.ok(closure && closure.contacts.length > 0, 'the plan answer has closure contacts');
  const cells = await page.$$eval('#contacts-table tbody tr', (trs) => trs.map((tr) => [...tr.children].map((td) => td.textContent)));
  assert.equal(cells.length, closure.contacts.length);
  closure.contacts.forEach((k, i) => {
    assert.deepEqual(cells[i].slice(2).map(Number), [...k.point, ...k.normal].map((v) => Number(v.toFixed(2))), `contact ${i + 1}`);
  });
  assert.ok(await page.locator('#contacts-table').isVisible());
  assert.doesNotMatch(await page.textContent('#closure-table'), /[[{]/, 'no JSON left in the closure table');
  const marks = await page.$$eval('#grasp-svg line.closure-normal', (els) => els.map((e) =>
    ['x1', 'y1', 'x2', 'y2'].map((a) => Number(e.getAttribute(a)))));
  assert.equal(marks.length, closure.contacts.length);
  assert.equal(await page.locator('#grasp-svg circle.closure-contact').count(), closure.contacts.length);
  closure.contacts.forEach((k, i) => {
    const [x1, y1, x2, y2] = marks[i];
    assertClose(x1, k.point[0], 1e-6, `contact ${i + 1} x`);
    assertClose(y1, flip * k.point[1], 1e-6, `contact ${i + 1} y`);
    const [dx, dy] = [x2 - x1, y2 - y1];
    const len = Math.hypot(dx, dy);
    assert.ok(len > 0, `contact ${i + 1} normal drawn`);
    assertClose(dx / len, k.normal[0], 1e-6, `contact ${i + 1} normal x`);
    assertClose(dy / len, flip * k.normal[1], 1e-6, `contact ${i + 1} normal y`);
  });
  assert.ok(await page.locator('#grasp-svg').isVisible());

  // The Q curve: one point per feasible approach angle, the best marked.
  assert.equal(await page.locator('#curve-svg circle.point').count(), r.curve.filter((c) => c.feasible).length);
  assert.equal(await page.locator('#curve-best').count(), 1);

  // The grasps: best + alternatives with their Q.
  const rows = await page.$$eval('#grasps-table tbody tr td.q', (tds) => tds.map((td) => td.textContent));
  assert.deepEqual(rows, [r.best, ...r.alternatives].map((g) => g.q.toFixed(4)));

  assert.match(await page.textContent('#cache'), /^(hit|miss)$/);
  assert.match(await page.textContent('#timing'), /total \d+(\.\d)? ms/);
}

// ------------------------------------------------------------------ tests

test('graspd serves the viewer files compiled in, byte for byte', async () => {
  const types = { 'index.html': 'text/html', 'app.js': 'text/javascript', 'style.css': 'text/css' };
  for (const [name, type] of Object.entries(types)) {
    const r = await fetch(`${open.base}/ui/${name}`);
    assert.equal(r.status, 200, name);
    assert.equal(r.headers.get('content-type').split(';')[0], type, name);
    assert.match(r.headers.get('etag'), /^"[0-9a-f]{32}"$/);
    const served = Buffer.from(await r.arrayBuffer());
    assert.ok(served.equals(fs.readFileSync(path.join(ROOT, 'server/ui', name))), `${name} differs from server/ui/${name}`);
    const again = await fetch(`${open.base}/ui/${name}`, { headers: { 'If-None-Match': r.headers.get('etag') } });
    assert.equal(again.status, 304, name);
  }
  assert.equal((await fetch(`${open.base}/ui`)).status, 200);
  assert.equal((await fetch(`${secured.base}/ui`)).status, 200, '/ui is open even with --api-token');
  const missing = await fetch(`${open.base}/ui/nope.js`);
  assert.equal(missing.status, 404);
  assert.equal(missing.headers.get('content-type'), 'application/problem+json');
});

for (const kind of ['image', 'polygon']) {
test(`plans the example ${kind} and shows the grasp and Q the API answers`, { timeout: 60000 }, async () => {
  // The example PNG through the image tab, or examples/requests/disc.json pasted as a request.
  const decoding = kind === 'image';
  const page = await openUi(open);
  const sent = recordPlans(page);
  let expected;
  let flip;
  if (decoding) {
    await page.click('#tab-image');
    await page.setInputFiles('#image-file', { name: 'disc.png', mimeType: 'image/png', buffer: DISC_PNG });
    await page.check('input[name="scale-kind"][value="pixels_per_mm"]');
    await page.fill('#scale-value', '4');
    await page.fill('#step-deg', '5');
    await planOnPage(page);
    assert.equal(sent.length, 1);
    const url = new URL(sent[0].url);
    assert.equal(url.searchParams.get('pixels_per_mm'), '4');
    assert.equal(url.searchParams.get('step_deg'), '5');
    assert.equal(sent[0].headers['content-type'], 'image/png');
    // Chromium does not show Playwright a File body; the contour_hash check below shows it was this one.
    if (sent[0].body) assert.ok(sent[0].body.equals(DISC_PNG), 'the page sends the image file as the body');
    const r = await fetch(`${open.base}/v1/grasps${url.search}`, {
      method: 'POST', headers: { 'Content-Type': 'image/png' }, body: DISC_PNG,
    });
    assert.equal(r.status, 200);
    expected = await r.json();
    flip = 1;
  } else {
    // The disc picture was planned first: without "similar": false this disc would be a similar
    // hit of it, whose curve holds only the re-verified approaches.
    const disc = JSON.stringify({ ...JSON.parse(fs.readFileSync(path.join(ROOT, 'examples/requests/disc.json'), 'utf8')),
      cache: { similar: false } });
    await page.click('#tab-polygon');
    await page.fill('#polygon-json', disc);
    assert.equal(await page.inputValue('#step-deg'), '1', 'a pasted request fills the form');
    await page.fill('#step-deg', '5');
    await planOnPage(page);
    assert.equal(await page.isVisible('#problem'), false);
    const request = JSON.parse(disc);
    request.search.step_deg = 5;
    delete request.units;  // "mm", the default: the page leaves it out
    assert.equal(sent.length, 1);
    assert.deepEqual(JSON.parse(sent[0].body.toString()), request, 'the page sends the pasted request');
    const r = await planJson(open, request);
    assert.equal(r.status, 200);
    expected = r.data;
    flip = -1;
    assert.equal(await page.locator('#grasp-svg polygon.object').count(), 1);
    const outline = parsePoints(await page.getAttribute('#grasp-svg polygon.object', 'points'));
    assert.equal(outline.length, request.object.polygon.length);
  }
  await assertShowsResult(page, expected, flip);
  const shown = JSON.parse(await page.textContent('#json-text'));
  assert.equal(shown.best.q, expected.best.q);
  assert.equal(shown.contour_hash, expected.contour_hash);
  await page.screenshot({ path: path.join(ARTIFACTS, `ui-${kind}.png`), fullPage: true });

  // The curl command the page offers gives the same answer.
  await page.click('#copy-curl');
  await page.waitForSelector('#copied:has-text("copied")');
  const curl = await page.textContent('#curl-text');
  if (decoding) {
    fs.writeFileSync(path.join(ARTIFACTS, 'disc.png'), DISC_PNG);
  }
  const { stdout } = await promisify(execFile)('bash', ['-c', curl], { cwd: ARTIFACTS });
  const viaCurl = JSON.parse(stdout);
  assert.equal(viaCurl.best.q, expected.best.q);
  assert.equal(viaCurl.cache, 'hit', 'the same request again');

  // Hovering the curve reads Q at an angle; clicking an alternative shows it.
  await page.locator('#curve-svg').scrollIntoViewIfNeeded();  // Copy curl scrolled the page
  const box = await page.locator('#curve-svg rect.hit').boundingBox();
  await page.mouse.move(box.x + box.width * 0.5, box.y + box.height * 0.5);
  const readAngle = Number(await page.getAttribute('#curve-readout', 'data-angle'));
  const point = expected.curve.find((c) => c.approach_deg === readAngle);
  assert.ok(point, `the readout names a curve angle (${readAngle})`);
  assert.equal(await page.getAttribute('#curve-readout', 'data-q'), String(point.q));
  if (expected.alternatives.length) {
    await page.click('#grasps-table tbody tr:nth-child(2)');
    assert.match(await page.textContent('#grasp-caption'), new RegExp(`^alternative 1: Q ${expected.alternatives[0].q.toFixed(4)}`));
  }

  // Clicking an angle that is neither best nor an alternative plans it alone.
  const known = new Set([expected.best, ...expected.alternatives].map((g) => g.approach_deg));
  const a0 = Math.min(...expected.curve.map((c) => c.approach_deg));
  const a1 = Math.max(...expected.curve.map((c) => c.approach_deg));
  const other = expected.curve.find((c) => c.feasible && c.approach_deg > a0 + 20 && c.approach_deg < a1 - 20 &&
    [...known].every((a) => Math.abs(a - c.approach_deg) > 20));
  const hit = await page.locator('#curve-svg rect.hit').boundingBox();
  await page.mouse.click(hit.x + ((other.approach_deg - a0) / (a1 - a0)) * hit.width, hit.y + hit.height / 2);
  await page.waitForFunction((a) => document.querySelector('#grasp-caption').textContent.includes(`at ${a}°`), other.approach_deg);
  // The grasp planned there is refined (search.refine): at least the curve's Q, the generator's.
  const caption = await page.textContent('#grasp-caption');
  const shownQ = caption.match(new RegExp(`Q (\\d\\.\\d{4}) at ${other.approach_deg}°`));
  assert.ok(shownQ, caption);
  assert.ok(Number(shownQ[1]) >= Number(other.q.toFixed(4)), `${shownQ[1]} >= curve Q ${other.q}`);
  assert.equal(sent.length, 2, 'one more plan, at that angle alone');
  await page.screenshot({ path: path.join(ARTIFACTS, `ui-angle-${kind}.png`), fullPage: true });

  assert.deepEqual(page.errors, []);
  await page.close();
});
}

test('every part of a picture: the scene in pick order, obstacles and neighbours drawn', { timeout: 60000 }, async () => {
  // Two discs of radius 20 mm, 50 mm apart at 4 px/mm.
  const png = grayPng(480, 200, (x, y) =>
    (Math.hypot(x + 0.5 - 100, y + 0.5 - 100) <= 80 || Math.hypot(x + 0.5 - 380, y + 0.5 - 100) <= 80 ? 20 : 235));
  const probe = await fetch(`${open.base}/v1/grasps?pixels_per_mm=4&step_deg=30&objects=all`, {
    method: 'POST', headers: { 'Content-Type': 'image/png' }, body: png,
  });
  if (probe.status === 415) return;  // no image decoding in this graspd
  assert.equal(probe.status, 200);
  const expected = await probe.json();
  const page = await openUi(open);
  const sent = recordPlans(page);
  await page.click('#tab-image');
  await page.setInputFiles('#image-file', { name: 'two.png', mimeType: 'image/png', buffer: png });
  await page.fill('#scale-value', '4');
  await page.fill('#step-deg', '30');
  await page.check('#all-objects');
  await planOnPage(page);
  assert.equal(new URL(sent[0].url).searchParams.get('objects'), 'all');
  assert.equal(await page.locator('#scene-parts button').count(), 2);
  assert.equal(await page.textContent('#q-value'), expected.objects[0].best.q.toFixed(4));
  assert.ok(await page.locator('#grasp-svg polygon.obstacle').count() >= 1, 'the neighbour is drawn as an obstacle');
  assert.ok(await page.locator('#grasp-svg .scene-hand').count() >= 1, 'the neighbour\'s grasp is drawn');
  await page.click('#scene-parts button[data-part="2"]');
  assert.equal(await page.getAttribute('#scene-parts button[data-part="2"]', 'aria-pressed'), 'true');
  assert.equal(new URL(sent[0].url).searchParams.get('order'), null, 'the default order is not sent');
  // The clearing order: asked for, and the parts in pick order.
  await page.selectOption('#scene-order', 'clearing');
  await planOnPage(page);
  assert.equal(new URL(sent[sent.length - 1].url).searchParams.get('order'), 'clearing');
  assert.equal(await page.locator('#scene-parts button').count(), 2);
  await page.screenshot({ path: path.join(ARTIFACTS, 'ui-scene.png'), fullPage: true });
  await page.close();
});

test('the API reference at /docs: reached from the viewer, rendered by Redoc from graspd alone', { timeout: 60000 }, async () => {
  const page = await openUi(open);
  const outside = [];
  page.on('request', (r) => {
    if (!r.url().startsWith(open.base) && !r.url().startsWith('blob:') && !r.url().startsWith('data:')) {
      outside.push(r.url());
    }
  });
  await Promise.all([page.waitForNavigation(), page.click('header nav a[href="/docs"]')]);
  assert.equal(new URL(page.url()).pathname, '/docs');
  // Redoc's script ran (it is served from /docs/, not a CDN) and the page lists the operations
  // of the document graspd serves.
  await page.waitForFunction(() => typeof window.Redoc !== 'undefined');
  const spec = await (await fetch(`${open.base}/openapi.json`)).json();
  const text = await page.textContent('body');
  for (const path of ['/v1/grasps', '/v1/grasps/evaluate', '/v1/hand']) {
    const summary = Object.values(spec.paths[path])[0].summary;
    assert.ok(text.includes(summary), `the reference shows "${summary}" (${path})`);
  }
  await page.screenshot({ path: path.join(ARTIFACTS, 'ui-docs.png') });
  assert.deepEqual(outside, [], 'the reference loads nothing from elsewhere');
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('an API error shows the problem detail', async () => {
  const page = await openUi(open);
  const polygon = [[0, 0], [10, 0]];
  await page.fill('#polygon-json', JSON.stringify(polygon));
  await planOnPage(page);
  const api = await planJson(open, { object: { polygon }, search: { from_deg: 0, to_deg: 359, step_deg: 5 }, alternatives: 3 });
  assert.equal(api.status, 422);
  assert.equal(await page.isVisible('#problem'), true);
  assert.equal(await page.textContent('#problem .status'), String(api.data.status));
  assert.equal(await page.textContent('#problem .title'), api.data.title);
  assert.equal(await page.textContent('#problem .detail'), api.data.detail);
  assert.match(await page.textContent('#problem'), /at \/object\/polygon/);
  assert.equal(await page.isVisible('#result'), false);
  await page.screenshot({ path: path.join(ARTIFACTS, 'ui-error.png'), fullPage: true });
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('with --api-token the page asks for the token, then plans', async () => {
  const page = await openUi(secured);
  await page.click('#plan');
  await page.waitForSelector('#problem:not([hidden])');
  assert.equal(await page.textContent('#problem .status'), '401');
  assert.match(await page.textContent('#problem .detail'), /Bearer token/);
  assert.equal(await page.getAttribute('#token-box', 'class'), 'token needed');
  assert.equal(await page.evaluate(() => document.activeElement.id), 'token');

  await page.fill('#token', TOKEN);
  await page.press('#token', 'Enter');
  await page.waitForSelector('#result:not([hidden])');
  assert.equal(await page.isVisible('#problem'), false);
  const request = { object: { polygon: [[0, 0], [70, 0], [70, 50], [0, 50]] }, search: { from_deg: 0, to_deg: 359, step_deg: 5 }, alternatives: 3 };
  const api = await planJson(secured, request, { Authorization: `Bearer ${TOKEN}` });
  assert.equal(api.status, 200);
  await assertShowsResult(page, api.data, -1);

  const curl = await page.textContent('#curl-text');
  assert.match(curl, /Authorization: Bearer \$GRASPD_API_TOKEN/, 'the token itself stays out of the command');
  const { stdout } = await promisify(execFile)('bash', ['-c', curl], { env: { ...process.env, GRASPD_API_TOKEN: TOKEN } });
  assert.equal(JSON.parse(stdout).best.q, api.data.best.q);
  await page.screenshot({ path: path.join(ARTIFACTS, 'ui-token.png'), fullPage: true });
  assert.deepEqual(page.errors, []);
  await page.close();
});
