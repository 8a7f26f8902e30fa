// The report of a 60 s run of the default body (scenes/seed-crawl.json with
// run.duration_s 60: 25 rings x 4 nodes, 100 recorded frames per second)
// stays within its size budget. The run is real (about 1.5 min of physics on
// the project's 2-core machine), not synthesised: the report's size follows
// from the shapes, and the same report is then played back in Chromium
// (report_browser_playback).
//
//   node size_budget.mjs --lockworm BIN --scene SCENE --out DIR --budget-bytes N
import { execFileSync } from 'node:child_process';
import { readFileSync, statSync } from 'node:fs';
import { join } from 'node:path';

function parseArguments(argv) {
  const options = {};
  for (let i = 0; i < argv.length; i += 2) options[argv[i].replace(/^--/, '')] = argv[i + 1];
  for (const key of ['lockworm', 'scene', 'out', 'budget-bytes'])
    if (!options[key]) throw new Error(`--${key} is needed`);
  return options;
}

const options = parseArguments(process.argv.slice(2));
const budget = Number(options['budget-bytes']);
const started = Date.now();
execFileSync(options.lockworm, ['run', options.scene, '--out', options.out, '-q'], { stdio: 'inherit' });
const runSeconds = (Date.now() - started) / 1000;
const page = join(options.out, 'report.html');
const size = statSync(page).size;
const html = readFileSync(page, 'latin1');
const open = '<script id="lockworm-data" type="application/json">';
const dataStart = html.indexOf(open) + open.length;
const dataEnd = html.indexOf('</script>', dataStart);
const data = JSON.parse(html.slice(dataStart, dataEnd));
const scriptBytes = html.length - html.indexOf('<script>', dataEnd);
const trajectoryBytes = statSync(join(options.out, 'trajectory.csv')).size;
let passed = 0;
let failed = 0;
const check = (what, ok) => {
  console.log(`${ok ? 'ok' : 'FAIL'}: ${what}`);
  if (ok) passed += 1;
  else failed += 1;
};
console.log(`run: ${runSeconds.toFixed(1)} s wall time`);
console.log(
  `report.html: ${size} bytes (${(size / 1e6).toFixed(2)} MB; budget ${budget} bytes): data ${dataEnd - dataStart} ` +
    `bytes of which positions ${data.frames.positions.data.length}, muscles ${data.muscles?.values.data.length ?? 0}; ` +
    `script ${scriptBytes} bytes; trajectory.csv ${trajectoryBytes} bytes`,
);
console.log(`frames: ${data.frames.count} shown of ${data.frames.recorded} recorded (every ${data.frames.stride})`);
check('the run has the default body (100 nodes)', data.body.nodes === 100);
check('60 s recorded at 100 frames per second', data.frames.recorded === 6001);
check('decimated to at most 30 frames per simulated second', data.frames.count <= 60 * 30 + 1 && data.frames.count >= 60 * 20);
check(`report.html is under the budget (${size} < ${budget} bytes)`, size < budget);
console.log(`${passed} passed, ${failed} failed`);
process.exit(failed === 0 ? 0 : 1);
