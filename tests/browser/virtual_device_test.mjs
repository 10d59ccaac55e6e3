// Browser test of teaching from the page (issue 13): virep-teach with the virtual device; the
// page's buttons start, stop and abort demonstrations, its keys move the gripper (real key
// presses in headless Chromium); bad requests to the station's controls get clear errors and
// do not disturb the session; the archive holds what the page did.
//
//   node virtual_device_test.mjs --virep BIN --server BIN --teach BIN --chromium BIN --modules DIR
//        --scene F --out DIR
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { parseArgs, launch, check, finish, slack, freePort, run } from './lib.mjs';

const args = parseArgs(['virep', 'server', 'teach', 'chromium', 'modules', 'scene', 'out']);
const domain = String(100 + (process.pid * 13 + 5) % 100);
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
const db = path.join(args.out, 'archive.db');
fs.rmSync(db, { force: true });
// The view is under test here, not the silence detection (faults_test): software WebGL shares
// the 2 cores with the 1 kHz loops, so a pose may come late.
const server = run([args.server, '--db', db, '--domain', domain, '--silence-timeout', String(0.5 * slack)], 'server', args.out);
await server.waitFor(/virep-server ready/, 30000);
const port = await freePort();
const station = run([args.teach, '--device', 'virtual', '--scene', args.scene, '--domain', domain,
  '--operator', 'keys', '--view-port', String(port)], 'station', args.out);
const url = (await station.waitFor(/3D view at (http:\/\/\S+)/, 30000))[1];

const browser = await launch(args);
const phase = (page) => page.evaluate(() => (window.virep.status ? window.virep.status.phase : ''));
const waitPhase = (page, p, ms = 15000) => page.waitForFunction((want) => window.virep.status
  && window.virep.status.phase === want, p, { timeout: ms }).then(() => true, () => false);
const gripper = (page) => page.evaluate(() => window.virep.gripper);
const post = (p, body, headers = { 'X-Virep': '1', 'Content-Type': 'application/json' }) =>
  fetch(new URL(p, url), { method: 'POST', headers, body }).then(async (r) => ({ status: r.status, body: await r.text() }));
try {
  const page = await browser.newPage({ viewport: { width: 1024, height: 700 }, deviceScaleFactor: 1 });
  const errors = [];
  page.on('pageerror', (e) => errors.push(String(e)));
  await page.goto(`${url}?fps=15`);  // software WebGL on 2 cores: spare the 1 kHz loops
  await page.waitForFunction(() => window.virep && (window.virep.ready || window.virep.error), null, { timeout: 30000 });
  check(await page.evaluate(() => window.virep.controls.virtual_device && window.virep.controls.start),
    'the page offers the demonstration controls and the virtual device');
  check(await waitPhase(page, 'session open'), `the session is open (${await phase(page)})`);
  await page.waitForFunction(() => !document.getElementById('btn-start').disabled, null, { timeout: 10000 });
  check(await page.isDisabled('#btn-stop'), 'stop is disabled while nothing records');

  await page.click('#btn-start');
  check(await waitPhase(page, 'recording'), 'the start button starts a demonstration');
  await page.waitForFunction(() => window.virep.framesShown > 5 && window.virep.gripper, null, { timeout: 10000 });
  await sleep(500);  // the cable settles in the hand
  const p0 = await gripper(page);
  await page.mouse.click(300, 300);  // focus the view, as a user would
  await page.keyboard.down('r');
  await sleep(800);
  await page.keyboard.up('r');
  await sleep(500);
  const p1 = await gripper(page);
  check(p1[2] - p0[2] > 0.01, `R lifts the gripper (${(1000 * (p1[2] - p0[2])).toFixed(1)} mm up in 0.8 s at 30 mm/s)`);
  await page.keyboard.down('d');
  await sleep(800);
  await page.keyboard.up('d');
  await sleep(500);
  const p2 = await gripper(page);
  const sideways = Math.hypot(p2[0] - p1[0], p2[1] - p1[1]);
  check(sideways > 0.01 && Math.abs(p2[2] - p1[2]) < 0.005,
    `D moves it sideways on the horizontal plane (${(1000 * sideways).toFixed(1)} mm, ${(1000 * (p2[2] - p1[2])).toFixed(1)} mm up)`);
  await page.screenshot({ path: path.join(args.out, 'virtual-device.png') });

  // Bad requests: errors, and the demonstration records on.
  const bad = [
    ['no X-Virep header', await post('api/device', '{"v":[0,0,0],"w":[0,0,0]}', { 'Content-Type': 'application/json' }), 403],
    ['malformed JSON', await post('api/device', '{"v":[0,0,'), 400],
    ['NaN is not JSON', await post('api/device', '{"v":[NaN,0,0],"w":[0,0,0]}'), 400],
    ['a string for a number', await post('api/device', '{"v":["1",0,0],"w":[0,0,0]}'), 400],
    ['oversized', await post('api/device', `{"v":[0,0,0],"w":[0,0,0],"pad":"${'x'.repeat(100000)}"}`), 413],
    ['an unknown command', await post('api/control', '{"command":"explode"}'), 400],
    ['start while recording', await post('api/control', '{"command":"start"}'), 409],
  ];
  for (const [what, r, want] of bad) check(r.status === want, `${what}: ${r.status} (${r.body.slice(0, 80)})`);
  const absurd = await post('api/device', '{"v":[1e300,0,0],"w":[0,0,0]}');
  check(absurd.status === 200 && /capped/.test(absurd.body), `an absurd speed is capped and says so (${absurd.body})`);
  check(await phase(page) === 'recording', 'the demonstration still records after the bad requests');

  await page.click('#btn-stop');
  check(await waitPhase(page, 'stored', 60000), 'the stop button stores the demonstration');
  await station.waitFor(/demonstration (\d+) stored/, 10000);
  await page.waitForFunction(() => !document.getElementById('btn-start').disabled, null, { timeout: 10000 });
  const shownBefore = await page.evaluate(() => window.virep.framesShown);
  await page.click('#btn-start');
  check(await waitPhase(page, 'recording'), 'a second demonstration starts in the same session');
  // Frames of the new recording drawn after the click.
  await page.waitForFunction(([n, z0]) => window.virep.framesShown > n + 5 && window.virep.frameRecording
    && Math.abs(window.virep.gripper[2] - z0) < 0.005, [shownBefore, p0[2]], { timeout: 10000 }).catch(() => {});
  const home = await gripper(page);
  check(Math.abs(home[2] - p0[2]) < 0.005, `the virtual device starts it from home again (${(1000 * (home[2] - p0[2])).toFixed(1)} mm from the first start)`);
  await page.click('#btn-abort');
  check(await waitPhase(page, 'aborted', 30000), 'the abort button ends it as aborted');
  await station.waitFor(/demonstration \d+ aborted/, 10000);

  // Another scene from the page: a broken file is refused with its error, the elastic paper
  // scene opens (a new session) and the page reloads with it; a demonstration runs on it.
  const broken = path.join(args.out, 'broken-scene.json');
  fs.writeFileSync(broken, '{"format": "virep-scene/1", "objects": [');
  await page.waitForFunction(() => !document.getElementById('btn-scene').disabled, null, { timeout: 10000 });
  await page.setInputFiles('#scene-file', broken);
  await page.click('#btn-scene');
  await page.waitForFunction(() => window.virep.lastControl && window.virep.lastControl.status === 400, null, { timeout: 10000 })
    .then(() => check(true, 'a broken scene file is refused (400) and named'), () => check(false, 'a broken scene file is refused (400)'));
  const elastic = path.join(path.dirname(args.scene), 'paper-fig4-elastic.json');
  const oldSession = await page.evaluate(() => window.virep.status.session);
  await page.setInputFiles('#scene-file', elastic);
  await Promise.all([page.waitForEvent('load', { timeout: 30000 }), page.click('#btn-scene')]);
  await page.waitForFunction(() => window.virep && window.virep.ready && window.virep.status, null, { timeout: 30000 });
  const opened = await page.evaluate(() => ({ title: document.getElementById('title').textContent,
    session: window.virep.status.session, objects: window.virep.objects }));
  check(/paper-fig4-elastic/.test(opened.title) && opened.session !== oldSession,
    `the page reloads on the new scene in a new session (${opened.title}, session ${oldSession} -> ${opened.session})`);
  await page.waitForFunction(() => !document.getElementById('btn-start').disabled, null, { timeout: 10000 });
  await page.click('#btn-start');
  check(await waitPhase(page, 'recording'), 'a demonstration starts on the new scene');
  await sleep(1000);
  await page.click('#btn-stop');
  check(await waitPhase(page, 'stored', 60000), 'and is stored');
  check(errors.length === 0, `no page errors (${errors.join('; ') || 'none'})`);
  station.child.kill('SIGINT');
  const end = await station.exited;
  check(end.code === 0, `Ctrl-C closes the station's session cleanly (exit ${end.code})`);
} finally {
  await browser.close();
  station.child.kill('SIGKILL');
  server.child.kill('SIGINT');
  await server.exited;
}
const list = JSON.parse(execFileSync(args.virep, ['archive', '--db', db, 'list', '--json']).toString());
const demos = list.demonstrations || list;
const statuses = demos.map((d) => `${d.scene.name}:${d.status}`).sort();
check(JSON.stringify(statuses) === JSON.stringify(['paper-fig4-elastic:complete', 'paper-fig4:complete', 'paper-fig4:interrupted']),
  `the archive holds what the page did (${statuses})`);
finish('virtual_device_test');
