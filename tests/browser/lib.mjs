// Shared parts of the browser tests: arguments, checks, Chromium, and the checks of a review
// page (drawn scene and DLO from a screenshot, state read-out per frame, scrubbing).
import { spawn } from 'node:child_process';
import fs from 'node:fs';
import net from 'node:net';
import path from 'node:path';
import { createRequire } from 'node:module';

export function parseArgs(required) {
  const args = Object.fromEntries(process.argv.slice(2).reduce((pairs, a, i, all) => {
    if (a.startsWith('--')) pairs.push([a.slice(2), all[i + 1]]);
    return pairs;
  }, []));
  for (const k of required) {
    if (!args[k]) { console.error(`${path.basename(process.argv[1])}: --${k} is required`); process.exit(2); }
  }
  fs.mkdirSync(args.out, { recursive: true });
  return args;
}

/// Sanitized builds run 2-3x slower (.ci/run sets VIREP_TIMING_SLACK): time limits get it.
export const slack = Math.max(1, Number(process.env.VIREP_TIMING_SLACK || 1));

let failures = 0;
export function check(ok, what) {
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`);
  if (!ok) failures += 1;
}
export function finish(name) {
  console.log(failures ? `${name}: ${failures} check(s) failed` : `${name}: all checks passed`);
  process.exit(failures ? 1 : 0);
}

export async function launch(args) {
  if (!fs.existsSync(args.chromium)) {
    console.error(`no Chromium at ${args.chromium} (deploy/setup.sh installs Debian's chromium)`);
    process.exit(1);
  }
  const { chromium } = createRequire(path.join(args.modules, 'x.js'))('playwright-core');
  // The browser renders WebGL in software (SwiftShader) and may take both cores of a small
  // machine; at the lowest priority it starves the 1 kHz loops beside it as little as it can.
  const nice = path.join(args.out, 'chromium-nice.sh');
  fs.writeFileSync(nice, `#!/bin/sh\nexec nice -n 19 "${args.chromium}" "$@"\n`, { mode: 0o755 });
  return chromium.launch({
    executablePath: nice,
    args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--disable-gpu-sandbox'],
  });
}

export const isCable = (r, g, b) => r > 120 && r - g > 50 && g - b > 25;
export const isBackground = (r, g, b) => Math.abs(r - 244) + Math.abs(g - 245) + Math.abs(b - 247) < 12;
export const isObject = (r, g, b) => !isBackground(r, g, b) && !isCable(r, g, b) && Math.abs(r - b) < 80 && r > 60;

// Pixel statistics of a PNG decoded by the page itself (no image library in the test).
async function pixels(page, png) {
  return page.evaluate(async ({ b64 }) => {
    const img = new Image();
    img.src = `data:image/png;base64,${b64}`;
    await img.decode();
    const c = document.createElement('canvas');
    c.width = img.width; c.height = img.height;
    const g = c.getContext('2d');
    g.drawImage(img, 0, 0);
    const d = g.getImageData(0, 0, c.width, c.height).data;
    return { width: c.width, height: c.height, data: Array.from(d) };
  }, { b64: png.toString('base64') });
}

export function classify(img, test) {
  let n = 0;
  for (let i = 0; i < img.data.length; i += 4) if (test(img.data[i], img.data[i + 1], img.data[i + 2])) ++n;
  return n / (img.width * img.height);
}

export function anyNear(img, [x, y], radius, test) {
  for (let dy = -radius; dy <= radius; ++dy) {
    for (let dx = -radius; dx <= radius; ++dx) {
      const px = Math.round(x + dx), py = Math.round(y + dy);
      if (px < 0 || py < 0 || px >= img.width || py >= img.height) continue;
      const i = 4 * (py * img.width + px);
      if (test(img.data[i], img.data[i + 1], img.data[i + 2])) return true;
    }
  }
  return false;
}

const settle = (page) => page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));

export async function shot(page, out, name) {
  const png = await page.locator('#view canvas').screenshot();
  fs.writeFileSync(path.join(out, name), png);
  return pixels(page, png);
}

// Screen position of a world point, relative to the canvas.
async function project(page, p) {
  return page.evaluate((q) => {
    const [x, y] = window.virep.project(q);
    const r = document.querySelector('#view canvas').getBoundingClientRect();
    return [x - r.left, y - r.top];
  }, p);
}

/// Opens `url` and checks the review page against `analysis` (virep analyze --json
/// --per-sample on the same scene and demonstration) and `scene` (the scene file).
export async function checkReviewPage(browser, url, analysis, scene, out, prefix) {
  const page = await browser.newPage({ viewport: { width: 1280, height: 800 }, deviceScaleFactor: 1 });
  const pageErrors = [];
  page.on('pageerror', (e) => pageErrors.push(String(e)));
  await page.goto(url);
  await page.waitForFunction(() => window.virep && (window.virep.ready || window.virep.error), null, { timeout: 30000 });
  const api = await page.evaluate(() => ({ ...window.virep }));
  check(!api.error && pageErrors.length === 0, `page loads without errors (${api.error || pageErrors.join('; ') || 'none'})`);
  check(api.mode === 'review', 'page is in review mode');
  check(api.objects === scene.objects.length, `all ${scene.objects.length} objects are in the 3D scene (${api.objects})`);
  const groups = [...new Set(scene.objects.map((o) => o.group).filter(Boolean))];
  check(JSON.stringify(api.groups) === JSON.stringify(groups), `composed objects grouped: ${api.groups}`);

  // Drawn: the first frame's DLO and the objects, where the camera projects them.
  await settle(page);
  const first = await shot(page, out, `${prefix}-first-frame.png`);
  const cableShare = classify(first, isCable), objectShare = classify(first, isObject);
  check(cableShare > 0.0005, `the DLO is drawn (${(100 * cableShare).toFixed(2)} % of the view is cable orange)`);
  check(objectShare > 0.03, `the objects are drawn (${(100 * objectShare).toFixed(2)} % of the view is object grey)`);
  const frame0 = await page.evaluate(() => window.virep.frameData(0));
  const n = frame0.nodes.length;
  const [a, b] = [frame0.nodes[Math.floor((n - 1) / 2)], frame0.nodes[Math.ceil((n - 1) / 2)]];
  const mid = a.map((x, k) => (x + b[k]) / 2);
  check(anyNear(first, await project(page, mid), 4, isCable), `the DLO's middle node ${mid} is drawn in orange where projected`);
  const centres = await page.evaluate(() => window.virep.objectCentres());
  let seen = 0;
  for (const c of centres) if (anyNear(first, await project(page, c.centre), 3, (r, g, b) => !isBackground(r, g, b))) ++seen;
  check(seen === centres.length, `every object's centre is covered by a drawn pixel (${seen} of ${centres.length})`);

  // Every frame: the state read-out is the sample's selected state; the runs appear in order.
  const sequence = [];
  let mismatches = 0, firstMismatch = '';
  for (let i = 0; i < api.frames; ++i) {
    const r = await page.evaluate((k) => {
      window.virep.setFrame(k);
      return { sample: window.virep.sample, text: document.getElementById('state').textContent };
    }, i);
    const expected = analysis.states[r.sample] || 'N';
    if (r.text !== expected) { ++mismatches; firstMismatch ||= `frame ${i} sample ${r.sample}: '${r.text}' vs '${expected}'`; }
    if (sequence[sequence.length - 1] !== r.text) sequence.push(r.text);
  }
  check(mismatches === 0, `every frame's read-out is its sample's state (${mismatches} mismatches ${firstMismatch})`);
  let at = 0;
  for (const s of sequence) if (at < analysis.runs.length && s === analysis.runs[at].state) ++at;
  check(at === analysis.runs.length, `the read-out goes through the ${analysis.runs.length} runs in order (${at} found)`);

  // Scrubbing by clicking on the timeline.
  const box = await page.locator('#scrub').boundingBox();
  const shots = [];
  for (const fraction of [0.3, 0.7]) {
    await page.mouse.click(box.x + 8 + fraction * (box.width - 16), box.y + box.height / 2);
    await settle(page);
    const r = await page.evaluate(() => ({ frame: window.virep.frame, sample: window.virep.sample,
      text: document.getElementById('state').textContent, frames: window.virep.frames }));
    const want = Math.round(fraction * (r.frames - 1));
    check(Math.abs(r.frame - want) <= Math.max(2, 0.01 * r.frames), `a click at ${fraction} of the timeline shows frame ${r.frame} (about ${want})`);
    check(r.text === (analysis.states[r.sample] || 'N'), `scrubbed to sample ${r.sample}: read-out '${r.text}' is its state`);
    shots.push(await shot(page, out, `${prefix}-scrub-${fraction}.png`));
  }
  let changed = 0;
  for (let i = 0; i < shots[0].data.length; i += 4) if (shots[0].data[i] !== shots[1].data[i]) ++changed;
  check(changed > 500, `the 3D view changes between the two scrub positions (${changed} pixels)`);
  await page.screenshot({ path: path.join(out, `${prefix}-page.png`) });
  await page.close();
}

export async function freePort() {
  const s = net.createServer();
  await new Promise((r) => s.listen(0, '127.0.0.1', r));
  const { port } = s.address();
  await new Promise((r) => s.close(r));
  return port;
}

// A child process (DDS kept on loopback: no environment that changes discovery) whose output is
// collected into OUT/NAME.log; `waitFor(re, ms)` resolves with the first match.
export function run(argv, name, out) {
  const env = { ...process.env, SKIP_DEFAULT_XML_FILE: '1' };
  delete env.ROS_DISCOVERY_SERVER;
  delete env.FASTRTPS_DEFAULT_PROFILES_FILE;
  const child = spawn(argv[0], argv.slice(1), { env });
  let text = '';
  const log = fs.createWriteStream(path.join(out, `${name}.log`));
  const listeners = [];
  const feed = (d) => {
    text += d;
    log.write(d);
    for (const l of listeners) l();
  };
  child.stdout.on('data', feed);
  child.stderr.on('data', feed);
  const exited = new Promise((resolve) => child.on('exit', (code, signal) => resolve({ code, signal })));
  const waitFor = (re, ms) => new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error(`${name}: no ${re} within ${ms} ms:\n${text}`)), ms);
    const test = () => {
      const m = text.match(re);
      if (m) { clearTimeout(timer); resolve(m); }
    };
    listeners.push(test);
    test();
  });
  return { child, exited, waitFor, text: () => text };
}

