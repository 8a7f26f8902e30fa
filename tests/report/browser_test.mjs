// The run report in a real browser: Debian's Chromium, headless, driven by
// playwright-core (from the build tree's npm ci of web/). Pages are opened
// from disk (file://), as a person would open them.
//
//   --mode pages: runs a short sine scene and a short neural scene with the
//     lockworm program, opens each report and checks: no console errors and
//     no network requests; the 3D canvas draws the worm where its nodes
//     project (pixels differ from the same view without the body) and the
//     body moves between two times; the scrubber changes the frame; the
//     kymograph and heatmaps are drawn; the neuron search filters; play
//     advances time. Screenshots go to --artefacts.
//   --mode playback --report FILE: plays a report (the 60 s default run) at
//     real-time speed and prints the frame rate requestAnimationFrame
//     delivered and the time one frame's update and draw took.
import { execFileSync } from 'node:child_process';
import { cpSync, mkdirSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import { dirname, join, resolve } from 'node:path';
import { pathToFileURL } from 'node:url';

function parseArguments(argv) {
  const options = {};
  for (let i = 0; i < argv.length; i += 2) {
    if (argv[i + 1] === undefined) throw new Error(`${argv[i]} needs a value`);
    options[argv[i].replace(/^--/, '')] = argv[i + 1];
  }
  for (const key of ['node-modules', 'chromium', 'artefacts', 'mode']) if (!options[key]) throw new Error(`--${key} is needed`);
  return options;
}

const options = parseArguments(process.argv.slice(2));
const { chromium } = createRequire(join(resolve(options['node-modules']), 'lockworm-test.cjs'))('playwright-core');
mkdirSync(options.artefacts, { recursive: true });

let passed = 0;
let failed = 0;
function check(what, ok, detail = '') {
  console.log(`${ok ? 'ok' : 'FAIL'}: ${what}${detail ? ` (${detail})` : ''}`);
  if (ok) passed += 1;
  else failed += 1;
}

// Helpers that run inside the page: read the 3D canvas right after a
// render (the drawing buffer is valid until the task ends) and compare two
// captures.
const pageHelpers = () => {
  const captures = new Map();
  window.__reportTest = {
    capture(name) {
      const report = window.lockwormReport;
      report.render();
      const gl = report.canvas.getContext('webgl2');
      const w = gl.drawingBufferWidth;
      const h = gl.drawingBufferHeight;
      const pixels = new Uint8Array(w * h * 4);
      gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, pixels);
      captures.set(name, { w, h, pixels, cssWidth: report.canvas.clientWidth, cssHeight: report.canvas.clientHeight, nodes: report.projectNodes() });
      return { w, h };
    },
    // Pixels whose colour differs by more than `threshold` in any channel.
    diff(a, b, threshold = 24) {
      const A = captures.get(a);
      const B = captures.get(b);
      const mask = new Uint8Array(A.w * A.h);
      let count = 0;
      let minX = Infinity;
      let minY = Infinity;
      let maxX = -Infinity;
      let maxY = -Infinity;
      for (let y = 0; y < A.h; y += 1) {
        for (let x = 0; x < A.w; x += 1) {
          const i = 4 * (y * A.w + x);
          const d = Math.max(Math.abs(A.pixels[i] - B.pixels[i]), Math.abs(A.pixels[i + 1] - B.pixels[i + 1]), Math.abs(A.pixels[i + 2] - B.pixels[i + 2]));
          if (d > threshold) {
            mask[y * A.w + x] = 1;
            count += 1;
            // In CSS pixels from the top left, as projectNodes gives them.
            const cx = (x * A.cssWidth) / A.w;
            const cy = ((A.h - 1 - y) * A.cssHeight) / A.h;
            minX = Math.min(minX, cx);
            maxX = Math.max(maxX, cx);
            minY = Math.min(minY, cy);
            maxY = Math.max(maxY, cy);
          }
        }
      }
      // How many of a's projected nodes have a differing pixel within 3 CSS px.
      let nodesOnDiff = 0;
      const scale = A.w / A.cssWidth;
      for (const [nx, ny] of A.nodes) {
        let hit = false;
        for (let dy = -3; dy <= 3 && !hit; dy += 1) {
          for (let dx = -3; dx <= 3 && !hit; dx += 1) {
            const x = Math.round((nx + dx) * scale);
            const y = A.h - 1 - Math.round((ny + dy) * scale);
            if (x >= 0 && x < A.w && y >= 0 && y < A.h && mask[y * A.w + x]) hit = true;
          }
        }
        if (hit) nodesOnDiff += 1;
      }
      const xs = A.nodes.map((p) => p[0]);
      const ys = A.nodes.map((p) => p[1]);
      return {
        count,
        box: [minX, minY, maxX, maxY],
        nodeBox: [Math.min(...xs), Math.min(...ys), Math.max(...xs), Math.max(...ys)],
        nodesOnDiff,
        nodes: A.nodes.length,
      };
    },
    maxNodeShift(a, b) {
      const A = captures.get(a).nodes;
      const B = captures.get(b).nodes;
      let shift = 0;
      for (let i = 0; i < A.length; i += 1) shift = Math.max(shift, Math.hypot(A[i][0] - B[i][0], A[i][1] - B[i][1]));
      return shift;
    },
    // Distinct colours in the plot area of a 2D panel canvas.
    panelColours(selector) {
      const canvas = document.querySelector(selector);
      if (!canvas) return { present: false };
      const g = canvas.getContext('2d');
      const ratio = canvas.width / canvas.clientWidth;
      const left = Math.round(130 * ratio);
      const image = g.getImageData(left, 0, canvas.width - left, canvas.height);
      const colours = new Set();
      for (let i = 0; i < image.data.length; i += 4 * 7) colours.add((image.data[i] << 16) | (image.data[i + 1] << 8) | image.data[i + 2]);
      return { present: true, width: canvas.clientWidth, height: canvas.clientHeight, colours: colours.size, rows: Number(canvas.dataset.rows ?? -1) };
    },
  };
};

async function openReport(browser, file) {
  const page = await browser.newPage({ viewport: { width: 1400, height: 1000 } });
  const problems = [];
  page.on('console', (message) => {
    if (message.type() === 'error') problems.push(`console error: ${message.text()}`);
  });
  page.on('pageerror', (error) => problems.push(`page error: ${error.message}`));
  page.on('request', (request) => {
    if (!request.url().startsWith('file:')) problems.push(`network request: ${request.url()}`);
  });
  await page.goto(pathToFileURL(file).href);
  await page.waitForFunction(() => window.lockwormReport !== undefined, null, { timeout: 30000 });
  await page.evaluate(pageHelpers);
  // Let the resize observers lay the panels out.
  await page.waitForTimeout(300);
  return { page, problems };
}

async function testPage(browser, name, file, neural) {
  console.log(`-- ${name}: ${file}`);
  const { page, problems } = await openReport(browser, file);
  const state = await page.evaluate(() => window.lockwormReport.state());
  check(`${name}: the page loads with ${state.frames} frames`, state.frames > 50, `${state.frames} frames`);
  await page.screenshot({ path: join(options.artefacts, `${name}-page.png`), fullPage: true });

  // The body, drawn where it is: the same view with and without the worm.
  const first = await page.evaluate(() => {
    const r = window.lockwormReport;
    r.setFollow(false);
    r.seek(0);
    window.__reportTest.capture('with');
    r.setBodyVisible(false);
    window.__reportTest.capture('without');
    r.setBodyVisible(true);
    return window.__reportTest.diff('with', 'without');
  });
  check(`${name}: the canvas draws the body (pixels differ from the plate where it is)`, first.count > 500, `${first.count} pixels`);
  check(
    `${name}: the body's pixels lie on its projected nodes`,
    first.nodesOnDiff >= 0.9 * first.nodes,
    `${first.nodesOnDiff} of ${first.nodes} nodes on drawn pixels`,
  );
  const [bx0, by0, bx1, by1] = first.box;
  const [nx0, ny0, nx1, ny1] = first.nodeBox;
  const margin = 0.25 * Math.max(nx1 - nx0, ny1 - ny0) + 10;
  check(
    `${name}: nothing is drawn far from the body`,
    bx0 >= nx0 - margin && by0 >= ny0 - margin && bx1 <= nx1 + margin && by1 <= ny1 + margin,
    `drawn ${first.box.map(Math.round)}, nodes ${first.nodeBox.map(Math.round)}`,
  );

  // The body moves: the first and last frames, same camera, plain colours.
  const moved = await page.evaluate(() => {
    const r = window.lockwormReport;
    r.setMuscleColours(false);
    r.seek(0);
    window.__reportTest.capture('start');
    r.seek(r.state().frames > 1 ? 1e9 : 0);
    window.__reportTest.capture('end');
    r.setMuscleColours(true);
    return { diff: window.__reportTest.diff('start', 'end'), shift: window.__reportTest.maxNodeShift('start', 'end') };
  });
  check(`${name}: the body moves between the first and last frames`, moved.diff.count > 200 && moved.shift > 2,
    `${moved.diff.count} pixels differ, nodes move up to ${moved.shift.toFixed(1)} px`);

  // The scrubber: dragging it to the middle shows the middle frame.
  await page.evaluate(() => window.lockwormReport.seek(0));
  await page.locator('.view3d-canvas').screenshot({ path: join(options.artefacts, `${name}-3d-start.png`) });
  const labelBefore = await page.locator('.time-label').textContent();
  const end = await page.evaluate(() => Number(document.querySelector('.scrubber').max));
  await page.locator('.scrubber').fill(String(end / 2));
  const after = await page.evaluate(() => window.lockwormReport.state());
  const labelAfter = await page.locator('.time-label').textContent();
  check(
    `${name}: the scrubber changes the frame`,
    after.frame > 0 && Math.abs(after.time - end / 2) < 1e-9 && labelAfter !== labelBefore,
    `frame ${after.frame}, label ${labelBefore} -> ${labelAfter}`,
  );
  await page.evaluate(() => window.__reportTest.capture('middle'));
  const scrubbed = await page.evaluate(() => window.__reportTest.diff('middle', 'start'));
  check(`${name}: the canvas shows the scrubbed frame`, scrubbed.count > 100, `${scrubbed.count} pixels differ from the start`);
  await page.locator('.view3d-canvas').screenshot({ path: join(options.artefacts, `${name}-3d-middle.png`) });

  // The 2D panels.
  const kymograph = await page.evaluate(() => window.__reportTest.panelColours('.canvas-kymograph'));
  // Drawn: not one flat colour. The sine run undulates, so its curvature
  // takes many values; a neural circuit may hold the body still.
  check(`${name}: the kymograph is drawn`, kymograph.present && kymograph.height > 50 && kymograph.colours >= (neural ? 3 : 9),
    `${kymograph.colours} colours`);
  const muscles = await page.evaluate(() => window.__reportTest.panelColours('.canvas-muscles'));
  check(`${name}: the muscle heatmap shows 95 muscles`, muscles.present && muscles.rows === 95 && muscles.colours > 4,
    `${muscles.rows} rows, ${muscles.colours} colours`);
  const track = await page.evaluate(() => Boolean(document.querySelector('.track-canvas')) && document.querySelectorAll('.summary-item').length > 5);
  check(`${name}: the centroid track and the summary are shown`, track);

  if (neural) {
    // The neuron names as the run wrote them, to count what a search must find.
    const header = readFileSync(join(dirname(file), 'neurons.csv'), 'utf8').split('\n')[0].split(',').slice(1);
    const names = header.map((h) => h.replace(/_mV$/, '').toLowerCase());
    const matching = (...terms) => names.filter((n) => terms.some((t) => n.includes(t))).length;
    const neurons = await page.evaluate(() => window.__reportTest.panelColours('.canvas-neurons'));
    check(`${name}: the neuron heatmap shows every neuron`, neurons.present && neurons.rows === names.length && neurons.colours > 4,
      `${neurons.rows} rows of ${names.length} neurons, ${neurons.colours} colours`);
    await page.locator('.neuron-search').fill('DB');
    const db = await page.evaluate(() => ({ rows: Number(document.querySelector('.canvas-neurons').dataset.rows), count: document.querySelector('.neuron-count').textContent }));
    const dbExpected = matching('db');
    check(`${name}: searching DB shows the DB neurons`, dbExpected > 0 && db.rows === dbExpected && db.count === `${dbExpected} of ${names.length} neurons`,
      `${db.rows} rows, "${db.count}", ${dbExpected} names contain DB`);
    await page.locator('.panel-neurons').screenshot({ path: join(options.artefacts, `${name}-neurons-DB.png`) });
    await page.locator('.neuron-search').fill('ava, vd_u1');
    const two = await page.evaluate(() => Number(document.querySelector('.canvas-neurons').dataset.rows));
    check(`${name}: several search terms`, two === matching('ava', 'vd_u1') && two > 1, `${two} rows for "ava, vd_u1"`);
    await page.locator('.neuron-search').fill('');
    const all = await page.evaluate(() => Number(document.querySelector('.canvas-neurons').dataset.rows));
    check(`${name}: clearing the search shows every neuron again`, all === names.length, `${all} rows`);
  } else {
    const absent = await page.evaluate(() => document.querySelector('.panel-neurons.absent')?.textContent ?? '');
    check(`${name}: without neurons.csv the neuron panel says so`, absent.includes('No neurons'), absent);
  }

  // Play advances time; pause stops it.
  await page.evaluate(() => window.lockwormReport.seek(0));
  await page.locator('button.play').click();
  await page.waitForTimeout(1000);
  const playing = await page.evaluate(() => window.lockwormReport.state());
  await page.locator('button.play').click();
  const paused = await page.evaluate(() => window.lockwormReport.state());
  await page.waitForTimeout(200);
  const still = await page.evaluate(() => window.lockwormReport.state());
  check(`${name}: play advances time and pause stops it`, playing.playing && playing.time > 0 && !paused.playing && still.time === paused.time,
    `t = ${playing.time.toFixed(3)} s after 1 s at ${playing.speed}x`);
  await page.screenshot({ path: join(options.artefacts, `${name}-page-end.png`), fullPage: true });
  check(`${name}: no console errors and no network requests`, problems.length === 0, problems.join('; '));
  await page.close();
}

// stimuli.csv is optional; when a run folder has one, `lockworm report`
// marks its stimuli on the time axis and places the sources on the plate.
async function testStimuli(browser, runDir) {
  const dir = `${runDir}-stimuli`;
  rmSync(dir, { recursive: true, force: true });
  cpSync(runDir, dir, { recursive: true });
  writeFileSync(join(dir, 'stimuli.csv'), 'time_s,kind,x_mm,y_mm\n0.25,touch,0.3,0.1\n0.75,odour,-0.4,-0.2\n');
  // The behaviour the summary scored is drawn as bands over the same axis.
  const summary = JSON.parse(readFileSync(join(dir, 'summary.json'), 'utf8'));
  summary.behaviour = {
    reversals: [{ start_s: 0.2, end_s: 0.6, duration_s: 0.4, distance_mm: 0.05, ended: true }],
    turns: [{ start_s: 0.7, end_s: 0.8, kind: 'omega', angle_deg: 120 }],
    heading: { every_s: 0.5, time_s: [0, 0.5, 1], heading_deg: [0, 45, 90] },
  };
  writeFileSync(join(dir, 'summary.json'), JSON.stringify(summary));
  execFileSync(options.lockworm, ['report', dir], { stdio: 'inherit' });
  console.log(`-- stimuli: ${join(dir, 'report.html')}`);
  const { page, problems } = await openReport(browser, join(dir, 'report.html'));
  const marks = await page.evaluate(() => {
    const overlay = document.querySelector('.timeline-overlay').getBoundingClientRect();
    return {
      axis: [...document.querySelectorAll('.stimulus-mark')].map((m) => (m.getBoundingClientRect().left - overlay.left) / overlay.width),
      scrubber: [...document.querySelectorAll('.scrub-mark')].map((m) => {
        const track = m.parentElement.getBoundingClientRect();
        return (m.getBoundingClientRect().left - track.left) / track.width;
      }),
      table: document.querySelectorAll('.stimulus-panel tr').length,
      bands: [...document.querySelectorAll('.behaviour-band')].map((b) => {
        const r = b.getBoundingClientRect();
        return { kind: b.className, from: (r.left - overlay.left) / overlay.width, to: (r.right - overlay.left) / overlay.width, title: b.title };
      }),
      headingInk: (() => {
        const c = document.querySelector('.panel-heading canvas');
        if (!c) return -1;
        const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
        let ink = 0;
        for (let i = 3; i < d.length; i += 4) if (d[i] > 0) ink += 1;
        return ink;
      })(),
    };
  });
  check('stimuli: the reversal and the turn of summary.json are bands over their times',
    marks.bands.length === 2 && marks.bands[0].kind.includes('behaviour-reversal') && Math.abs(marks.bands[0].from - 0.2) < 0.01 &&
      Math.abs(marks.bands[0].to - 0.6) < 0.01 && marks.bands[1].kind.includes('behaviour-turn') && marks.bands[1].title.includes('omega'),
    JSON.stringify(marks.bands));
  check('stimuli: the heading of summary.json is drawn in its own panel', marks.headingInk > 100, `${marks.headingInk} drawn pixels`);
  check('stimuli: two marks on the time axis at 0.25 s and 0.75 s of 1 s',
    marks.axis.length === 2 && Math.abs(marks.axis[0] - 0.25) < 0.01 && Math.abs(marks.axis[1] - 0.75) < 0.01,
    marks.axis.map((x) => x.toFixed(3)).join(', '));
  check('stimuli: marked along the scrubber and listed in a table',
    marks.scrubber.length === 2 && Math.abs(marks.scrubber[0] - 0.25) < 0.01 && Math.abs(marks.scrubber[1] - 0.75) < 0.01 && marks.table === 3,
    `scrubber marks at ${marks.scrubber.map((x) => x.toFixed(3)).join(', ')}, ${marks.table} table rows`);
  await page.screenshot({ path: join(options.artefacts, 'stimuli-page.png'), fullPage: true });
  check('stimuli: no console errors and no network requests', problems.length === 0, problems.join('; '));
  await page.close();
}

async function testPlayback(browser, file) {
  const { page, problems } = await openReport(browser, file);
  await page.evaluate(() => {
    const r = window.lockwormReport;
    r.setSpeed(1);
    r.seek(0);
    r.play();
  });
  await page.waitForTimeout(6000);
  const result = await page.evaluate(() => ({ stats: window.lockwormReport.playbackStats(), state: window.lockwormReport.state() }));
  await page.evaluate(() => window.lockwormReport.pause());
  await page.locator('.view3d-canvas').screenshot({ path: join(options.artefacts, 'crawl-60s-3d.png') });
  await page.screenshot({ path: join(options.artefacts, 'crawl-60s-page.png'), fullPage: true });
  const s = result.stats;
  console.log(
    `playback of ${file} at 1x (${result.state.frames} frames): ${s.framesPerSecond.toFixed(1)} frames/s from ` +
      `requestAnimationFrame (mean interval ${s.meanIntervalMs.toFixed(2)} ms, p95 ${s.p95IntervalMs.toFixed(2)} ms); ` +
      `update + draw call ${s.meanWorkMs.toFixed(2)} ms mean, ${s.p95WorkMs.toFixed(2)} ms p95 ` +
      '(headless Chromium, WebGL on SwiftShader: software rendering)',
  );
  // The frame rate depends on the machine (and its load); what is checked is
  // that playback runs, not how fast.
  check('playback ran and advanced simulated time', s.frames >= 5 && result.state.time > 0.2,
    `${s.frames} frames, t = ${result.state.time.toFixed(2)} s`);
  check('no console errors and no network requests', problems.length === 0, problems.join('; '));
  await page.close();
}

const browser = await chromium.launch({
  executablePath: options.chromium,
  // WebGL without a GPU: SwiftShader, which Chromium only enables on request.
  args: ['--enable-unsafe-swiftshader', '--use-angle=swiftshader'],
});
try {
  if (options.mode === 'pages') {
    for (const [name, key] of [['sine', 'sine-scene'], ['neural', 'neural-scene']]) {
      const out = join(resolve(options.work), `browser-${name}`);
      execFileSync(options.lockworm, ['run', options[key], '--out', out, '-q'], { stdio: 'inherit' });
      await testPage(browser, name, join(out, 'report.html'), name === 'neural');
      if (name === 'sine') await testStimuli(browser, out);
    }
  } else if (options.mode === 'playback') {
    await testPlayback(browser, resolve(options.report));
  } else {
    throw new Error(`--mode ${options.mode}: allowed: pages, playback`);
  }
} catch (error) {
  check(`the test ran to its end`, false, error.stack);
} finally {
  await browser.close();
}
console.log(`screenshots: ${options.artefacts}`);
console.log(`${passed} passed, ${failed} failed`);
process.exit(failed === 0 && passed > 0 ? 0 : 1);
