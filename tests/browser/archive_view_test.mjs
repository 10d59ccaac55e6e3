// Browser test of `virep archive view` (issue 13): the paper's demonstration is imported into
// a new archive file; `virep archive view 1` serves its review page on loopback; the page is
// checked in headless Chromium as the review file is (lib.mjs). Then what the page's server
// must refuse: an unknown path, an oversized request, a request without the token when one
// is set, a non-loopback bind without a token, an unknown demonstration id; and SIGTERM stops it.
//
//   node archive_view_test.mjs --virep BIN --chromium BIN --modules DIR --scene F --demo F --out DIR
import { execFileSync, spawn, spawnSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { parseArgs, launch, check, checkReviewPage, finish } from './lib.mjs';

const args = parseArgs(['virep', 'chromium', 'modules', 'scene', 'demo', 'out']);
const db = path.join(args.out, 'archive.db');
fs.rmSync(db, { force: true });
execFileSync(args.virep, ['archive', '--db', db, 'import', '--scene', args.scene, args.demo]);
const analysis = JSON.parse(execFileSync(args.virep, ['analyze', '--scene', args.scene, '--demo', args.demo,
  '--json', '--per-sample'], { maxBuffer: 1 << 28 }).toString());
const scene = JSON.parse(fs.readFileSync(args.scene, 'utf8'));

// Starts `virep archive view` and resolves with the process and the URL it prints.
function serve(extra) {
  const child = spawn(args.virep, ['archive', '--db', db, 'view', ...extra, '--port', '0', '--seconds', '240']);
  return new Promise((resolve, reject) => {
    let text = '';
    const timer = setTimeout(() => reject(new Error(`no URL from virep archive view: ${text}`)), 30000);
    child.stdout.on('data', (d) => {
      text += d;
      const m = text.match(/view: (http:\/\/\S+)/);
      if (m) { clearTimeout(timer); resolve({ child, url: m[1] }); }
    });
    child.on('exit', (code) => { clearTimeout(timer); reject(new Error(`virep archive view exited ${code}`)); });
  });
}
const exited = (child) => new Promise((resolve) => child.on('exit', (code, signal) => resolve({ code, signal })));

const browser = await launch(args);
try {
  const { child, url } = await serve(['1']);
  check(url.startsWith('http://127.0.0.1:'), `served on loopback: ${url}`);
  await checkReviewPage(browser, url, analysis, scene, args.out, 'archive');

  const notFound = await fetch(new URL('/no/such/page', url));
  check(notFound.status === 404, `an unknown path is 404 (${notFound.status})`);
  const big = await fetch(url, { method: 'POST', body: 'x'.repeat(5 << 20) }).catch((e) => ({ status: String(e) }));
  check(big.status === 413, `an oversized request is refused (${big.status})`);
  const again = await fetch(url);
  check(again.status === 200, `the page is still served after bad requests (${again.status})`);
  const done = exited(child);
  child.kill('SIGTERM');
  const end = await done;
  check(end.code === 0, `SIGTERM stops the view cleanly (exit ${end.code}, signal ${end.signal})`);

  const token = 'a-token-of-24-characters';
  const guarded = await serve(['1', '--token', token]);
  check(guarded.url.endsWith(`?token=${token}`), `the printed URL carries the token: ${guarded.url}`);
  const bare = guarded.url.replace(/\?.*$/, '');
  const noToken = await fetch(bare);
  check(noToken.status === 403, `without the token: 403 (${noToken.status})`);
  const wrong = await fetch(`${bare}?token=${token.replace('a', 'b')}`);
  check(wrong.status === 403, `with a wrong token: 403 (${wrong.status})`);
  const right = await fetch(guarded.url);
  check(right.status === 200, `with the token: 200 (${right.status})`);
  const bearer = await fetch(bare, { headers: { Authorization: `Bearer ${token}` } });
  check(bearer.status === 200, `with the token as a bearer header: 200 (${bearer.status})`);
  guarded.child.kill('SIGTERM');
  await exited(guarded.child);
} finally {
  await browser.close();
}

const open = spawnSync(args.virep, ['archive', '--db', db, 'view', '1', '--bind', '0.0.0.0', '--seconds', '1']);
check(open.status === 2 && /loopback only unless a token/.test(open.stderr), `a non-loopback bind without a token is refused (exit ${open.status}: ${String(open.stderr).trim()})`);
const unknown = spawnSync(args.virep, ['archive', '--db', db, 'view', '99', '--seconds', '1']);
check(unknown.status === 2 && /no demonstration 99/.test(unknown.stderr), `an unknown id is a clear error (exit ${unknown.status}: ${String(unknown.stderr).trim()})`);
const file = path.join(args.out, 'archive-1.html');
const written = spawnSync(args.virep, ['archive', '--db', db, 'view', '1', '--report', file]);
check(written.status === 0 && fs.statSync(file).size > 300000, `--report writes the page (${written.status})`);
finish('archive_view_test');
