// Browser test of the review file (issue 13), in Debian's headless Chromium driven by
// playwright-core: `virep analyze --report` writes the page of the paper's demonstration; the
// test opens the file (no server) and checks it (lib.mjs: objects and DLO drawn where the
// camera puts them, every frame's state read-out is its sample's state, the paper's runs in
// order, scrubbing by clicking on the timeline). Screenshots stay in --out.
//
//   node review_test.mjs --virep BIN --chromium BIN --modules DIR --scene F --demo F --out DIR
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { parseArgs, launch, checkReviewPage, finish } from './lib.mjs';

const args = parseArgs(['virep', 'chromium', 'modules', 'scene', 'demo', 'out']);
const report = path.join(args.out, 'paper-review.html');
const analysis = JSON.parse(execFileSync(args.virep, ['analyze', '--scene', args.scene, '--demo', args.demo,
  '--json', '--per-sample', '--report', report], { maxBuffer: 1 << 28 }).toString());
const scene = JSON.parse(fs.readFileSync(args.scene, 'utf8'));
const browser = await launch(args);
try {
  await checkReviewPage(browser, `file://${report}`, analysis, scene, args.out, 'report');
} finally {
  await browser.close();
}
finish('review_test');
