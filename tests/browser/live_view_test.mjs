// Browser test of the station's live 3D view (issue 13): virep-server and a virep-teach
// replaying the paper's demonstration on loopback; headless Chromium opens the station's page
// and watches the demonstration: objects and DLO drawn (screenshots), the state read-out goes
// through the paper's runs in order, the station's status (recording, forces, watchdog,
// passivity) is shown, frames keep coming while another client holds an event stream it never
// reads and a third sends garbage; the demonstration is stored as usual. When the station
// ends, the page shows the lost connection; a new station on the same address is found again
// by the page by itself.
//
//   node live_view_test.mjs --virep BIN --server BIN --teach BIN --chromium BIN --modules DIR
//        --scene F --demo F --out DIR
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import net from 'node:net';
import path from 'node:path';
import { parseArgs, launch, check, finish, slack, shot, isCable, isObject, classify, freePort, run } from './lib.mjs';

const args = parseArgs(['virep', 'server', 'teach', 'chromium', 'modules', 'scene', 'demo', 'out']);
const domain = String(100 + (process.pid * 7 + 3) % 100);
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
const analysis = JSON.parse(execFileSync(args.virep, ['analyze', '--scene', args.scene, '--demo', args.demo, '--json'],
  { maxBuffer: 1 << 28 }).toString());

const db = path.join(args.out, 'archive.db');
fs.rmSync(db, { force: true });
// The view is under test here, not the silence detection (faults_test): software WebGL shares
// the 2 cores with the 1 kHz loops, so a pose may come late.
const server = run([args.server, '--db', db, '--domain', domain, '--silence-timeout', String(0.5 * slack), '--view-port', '0'], 'server', args.out);
await server.waitFor(/virep-server ready/, 30000);
const archiveUrl = (await server.waitFor(/review pages at (http:\/\/\S+)/, 10000))[1];
const port = await freePort();
const station = (name) => run([args.teach, '--device', `replay:${args.demo}`, '--scene', args.scene, '--domain', domain,
  '--operator', 'browser', '--view-port', String(port), '--wait-for-view', '30'], name, args.out);

const browser = await launch(args);
try {
  const first = station('station-1');
  const url = (await first.waitFor(/3D view at (http:\/\/\S+)/, 30000))[1];
  check(url === `http://127.0.0.1:${port}/`, `the station serves its view on loopback: ${url}`);
  const page = await browser.newPage({ viewport: { width: 960, height: 640 }, deviceScaleFactor: 1 });
  const errors = [];
  page.on('pageerror', (e) => errors.push(String(e)));
  await page.goto(`${url}?fps=15`);  // software WebGL on 2 cores: spare the 1 kHz loops
  await page.waitForFunction(() => window.virep && (window.virep.ready || window.virep.error), null, { timeout: 30000 });
  check(await page.evaluate(() => window.virep.mode) === 'live', 'the page is in live mode');

  // Bad clients beside the page: one holds an event stream and never reads, one sends garbage,
  // and viewers beyond the limit are refused.
  const sleeper = net.connect(port, '127.0.0.1');
  sleeper.on('error', () => {});
  sleeper.write('GET /events HTTP/1.1\r\nHost: x\r\n\r\n');
  sleeper.pause();
  const garbage = await new Promise((resolve) => {
    const s = net.connect(port, '127.0.0.1');
    let reply = '';
    s.on('data', (d) => { reply += d; });
    s.on('error', () => resolve('error'));
    s.on('close', () => resolve(reply.split('\r\n')[0] || 'closed'));
    s.write(`\x00\x01 not http ${'x'.repeat(70000)}\r\n\r\n`);
  });
  check(/^HTTP\/1\.1 4\d\d/.test(garbage) || garbage === 'closed' || garbage === 'error', `garbage gets an error or is dropped (${garbage})`);
  const held = [];
  for (let i = 0; i < 2; ++i) {
    const c = new AbortController();
    const r = await fetch(new URL('/events', url), { signal: c.signal });
    held.push({ c, status: r.status });
  }
  const extra = await fetch(new URL('/events', url));
  check(extra.status === 503, `a fifth viewer is refused with 503 (${extra.status}; held ${held.map((h) => h.status)})`);
  for (const h of held) h.c.abort();

  // Watch the demonstration.
  const drawnStates = new Set();
  let sawRecording = false, sawForces = false;
  const t0 = Date.now();
  let done = false;
  first.exited.then(() => { done = true; });
  while (!done && Date.now() - t0 < 60000) {
    const r = await page.evaluate(() => ({
      state: document.getElementById('state').textContent, shown: window.virep.framesShown,
      conn: window.virep.connection, status: window.virep.status || {},
    }));
    if (r.shown > 0) drawnStates.add(r.state);
    sawRecording ||= r.status.recording === true && /recording \(\d+\)/.test(await page.textContent('#recording'));
    sawForces ||= r.status.forces_enabled === true;
    await sleep(50);
  }
  const { shown, received, runs } = await page.evaluate(() => ({ shown: window.virep.framesShown,
    received: window.virep.framesReceived, runs: window.virep.liveRuns }));
  const end = await first.exited;
  check(end.code === 0 && /demonstration \d+ stored/.test(first.text()), `the demonstration is stored as usual (exit ${end.code})`);
  // The station sends at most 60 frames a second (about 850 in the demonstration); the page
  // draws the newest of them at the rate it can (software WebGL here, at a low priority).
  check(received > 600, `frames keep coming while a client never reads (${received} received, ${shown} drawn in about 15 s)`);
  // Not a speed test: it keeps drawing (44 in 15 s once, with a compiler beside the test).
  check(shown > 30, `the page draws the newest frames at its rate (${shown} drawn, at most 15/s asked)`);
  check(drawnStates.size >= 5, `the drawn state read-out changes with the demonstration (${[...drawnStates].join(' | ')})`);
  check(errors.length === 0, `no page errors (${errors.join('; ') || 'none'})`);
  check(sawRecording, 'the page shows the demonstration recording');
  check(sawForces, 'the page shows the forces enabled');
  let at = 0;
  for (const s of runs) if (at < analysis.runs.length && s === analysis.runs[at].state) ++at;
  check(at === analysis.runs.length, `the page's runs go through the paper's ${analysis.runs.length} runs in order (${at} found; ${runs.length} raw runs)`);
  sleeper.destroy();

  // The station is gone: shown within the stale limit; a new station on the same address is found.
  await page.waitForFunction(() => window.virep.connection.startsWith('lost'), null, { timeout: 10000 })
    .then(() => check(true, 'the lost connection is shown'), () => check(false, 'the lost connection is shown'));
  const second = station('station-2');  // the page is still open: no wait
  await second.waitFor(/demonstration \d+ recording/, 30000);
  const before = await page.evaluate(() => window.virep.framesShown);
  const back = await page.waitForFunction((n) => window.virep.connection === 'connected' && window.virep.framesShown > n + 30,
    before, { timeout: 15000 }).then(() => true, () => false);
  check(back, 'the page reconnects to the new station by itself and draws its frames');
  // Screenshots only now (they are slow in a software-rendering browser): the new
  // demonstration's cable lies on its block in full view.
  const img = await shot(page, args.out, 'live-reconnected.png');
  const cableSeen = classify(img, isCable), objectsSeen = classify(img, isObject);
  check(cableSeen > 0.0005, `the DLO is drawn (${(100 * cableSeen).toFixed(2)} % of the view)`);
  check(objectsSeen > 0.03, `the objects are drawn (${(100 * objectsSeen).toFixed(2)} % of the view)`);
  await page.screenshot({ path: path.join(args.out, 'live-page.png') });
  second.child.kill('SIGKILL');
  await second.exited;

  // The same review from the running server: its index lists the stored demonstration, whose
  // link opens the review page.
  const index = await browser.newPage({ viewport: { width: 1280, height: 800 }, deviceScaleFactor: 1 });
  await index.goto(archiveUrl);
  const link = index.locator('a[href^="review/1"]');
  check(await link.count() === 1, `the server's index lists demonstration 1 (${archiveUrl})`);
  await link.click();
  await index.waitForFunction(() => window.virep && (window.virep.ready || window.virep.error), null, { timeout: 60000 });
  const review = await index.evaluate(() => ({ mode: window.virep.mode, runs: window.virep.runs, error: window.virep.error }));
  // The page shows what the archive holds. The live session ran on the server's clock: a pose
  // that came late under this test's load (software WebGL on 2 cores) was held a few ticks, which
  // can add a short real state beside the paper's runs (live_teaching_test bounds the boundaries).
  const stored = JSON.parse(execFileSync(args.virep, ['archive', '--server', domain, 'show', '1', '--json'])
    .toString()).runs.map((r) => r.state);
  check(review.mode === 'review' && JSON.stringify(review.runs) === JSON.stringify(stored),
    `its review page shows the stored runs (${review.error || review.runs.length + ' runs, ' + stored.length + ' stored'})`);
  let found = 0;
  for (const s of stored) if (found < analysis.runs.length && s === analysis.runs[found].state) ++found;
  const paper = analysis.runs.map((r) => r.state);
  check(found === paper.length, `the stored runs go through the paper's ${paper.length} runs in order (${found} found` +
    `${JSON.stringify(stored) === JSON.stringify(paper) ? ', no other' : '; stored ' + stored.join(' ')})`);
  const missing = await fetch(new URL('review/999', archiveUrl));
  check(missing.status === 404, `an unknown demonstration is 404 (${missing.status}: ${(await missing.text()).trim()})`);
  await index.close();
} finally {
  await browser.close();
  server.child.kill('SIGINT');
  await server.exited;
}
finish('live_view_test');
