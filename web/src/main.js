// The lockworm run report: reads the data embedded in the page (report/
// report.cpp) and builds the 3D view, the playback controls and the panels,
// all driven by one time cursor.
import css from './style.css';
import { loadReport, locate } from './data.js';
import { WormView } from './view3d.js';
import {
  AbsentPanel,
  HeadingPanel,
  KymographPanel,
  MusclePanel,
  NeuronPanel,
  TimeStack,
  TrackPanel,
  formatNumber,
  stimulusTable,
  summaryTable,
} from './panels.js';

const SPEEDS = [0.01, 0.02, 0.05, 0.1, 0.25, 0.5, 1, 2, 4, 8, 16, 32];
const STATS = 600;  // playback timings kept (frames)

function element(tag, className, text) {
  const e = document.createElement(tag);
  if (className) e.className = className;
  if (text !== undefined) e.textContent = text;
  return e;
}

// A run lasts at least about 6 s of playback at the default speed.
function defaultSpeed(duration) {
  let speed = SPEEDS[0];
  for (const s of SPEEDS) if (s <= 1 && duration / s >= 6) speed = s;
  return speed;
}

class Report {
  constructor(report) {
    this.report = report;
    this.time = report.start;
    this.playing = false;
    this.loop = true;
    this.speed = defaultSpeed(report.duration);
    this.cursor = { frame: 0, alpha: 0 };
    this.shownFrame = -1;
    const frames = report.frames;
    this.nodesPerFrame = report.body.nodes * 3;
    this.nodes = new Float32Array(this.nodesPerFrame);
    this.theta = report.muscles ? new Float32Array(report.muscles.count) : null;
    this.stats = { interval: new Float64Array(STATS), work: new Float64Array(STATS), count: 0, last: 0 };
    this.frames = frames;
    this.buildPage();
    this.tick = this.tick.bind(this);
    this.showTime(this.time);
    requestAnimationFrame(this.tick);
  }

  buildPage() {
    const r = this.report;
    document.title = `lockworm report: ${r.title}`;
    const page = element('div', 'page');
    document.body.appendChild(page);
    const header = element('header', 'page-header');
    header.appendChild(element('h1', null, `lockworm run: ${r.title}`));
    const s = r.summary;
    const facts = [
      `${formatNumber(s.sim_seconds)} s simulated`,
      r.driver === 'neural' ? `${s.circuit ?? 'neural circuit'} on ${s.backend ?? 'an unnamed backend'}` : 'sine driver',
      `${r.body.ringIds.length} rings \u00d7 ${r.body.surface} nodes, lying ${r.body.lying_on}`,
      `distance ${formatNumber(s.distance_mm)} mm, speed ${formatNumber(s.speed_mm_per_s)} mm/s`,
      `${r.frames.count} frames shown of ${r.raw.frames.recorded} recorded`,
    ];
    header.appendChild(element('p', 'facts', facts.join(' \u00b7 ')));
    page.appendChild(header);

    const top = element('div', 'top');
    page.appendChild(top);
    const left = element('div', 'stage');
    top.appendChild(left);
    const viewBox = element('div', 'view3d');
    left.appendChild(viewBox);
    this.view = new WormView(viewBox, r);
    left.appendChild(this.controls());
    summaryTable(left, r);

    const side = element('aside', 'side');
    top.appendChild(side);
    this.track = new TrackPanel(side, r);
    stimulusTable(side, r);

    this.stack = new TimeStack(page, r, (t) => this.seek(t));
    this.stack.add(new KymographPanel(r));
    this.stack.add(new HeadingPanel(r));
    this.stack.add(
      r.muscles
        ? new MusclePanel(r)
        : new AbsentPanel('muscles', 'Muscle activation', 'No muscle activity in this run folder (muscles.csv absent).'),
    );
    this.stack.add(
      r.neurons
        ? new NeuronPanel(r)
        : new AbsentPanel(
          'neurons',
          'Neuron activity',
          r.driver === 'sine'
            ? 'No neurons in this run: the sine driver moves the muscles directly (no neurons.csv).'
            : 'No neuron activity in this run folder (neurons.csv absent).',
        ),
    );
    window.addEventListener('keydown', (event) => {
      // Fields and lists keep their own keys, and space on a focused button
      // already clicks it.
      const target = event.target instanceof HTMLElement ? event.target : null;
      if (target?.closest('input, select, textarea')) return;
      if (target?.closest('button') && event.code === 'Space') return;
      if (event.code === 'Space') {
        event.preventDefault();
        this.setPlaying(!this.playing);
      } else if (event.code === 'ArrowRight' || event.code === 'ArrowLeft') {
        const step = event.code === 'ArrowRight' ? 1 : -1;
        const f = Math.min(this.frames.count - 1, Math.max(0, this.cursor.frame + (this.cursor.alpha > 0 && step < 0 ? 0 : step)));
        this.seek(this.frames.times[f]);
      }
    });
  }

  controls() {
    const r = this.report;
    const bar = element('div', 'controls');
    this.playButton = element('button', 'play', 'Play');
    this.playButton.type = 'button';
    this.playButton.addEventListener('click', () => this.setPlaying(!this.playing));
    this.timeLabel = element('span', 'time-label');
    this.scrubber = document.createElement('input');
    this.scrubber.type = 'range';
    this.scrubber.className = 'scrubber';
    this.scrubber.min = String(r.start);
    this.scrubber.max = String(r.end);
    this.scrubber.step = 'any';
    this.scrubber.value = String(r.start);
    this.scrubber.setAttribute('aria-label', 'time');
    this.scrubber.addEventListener('input', () => this.seek(Number(this.scrubber.value)));

    const speed = document.createElement('select');
    speed.className = 'speed';
    speed.setAttribute('aria-label', 'playback speed');
    for (const s of SPEEDS) {
      const option = element('option', null, `${s}\u00d7`);
      option.value = String(s);
      if (s === this.speed) option.selected = true;
      speed.appendChild(option);
    }
    speed.addEventListener('change', () => {
      this.speed = Number(speed.value);
    });
    this.speedSelect = speed;

    const toggle = (label, checked, onChange, className, enabled = true) => {
      const box = element('label', `toggle ${className}`);
      const input = document.createElement('input');
      input.type = 'checkbox';
      input.checked = checked;
      input.disabled = !enabled;
      input.addEventListener('change', () => onChange(input.checked));
      box.append(input, document.createTextNode(` ${label}`));
      return box;
    };
    const home = element('button', 'home', 'Reset view');
    home.type = 'button';
    home.addEventListener('click', () => {
      this.view.homeCamera();
      this.shownFrame = -1;
    });
    // Stimulus marks under the scrubber's track.
    const scrub = element('div', 'scrub-box');
    const marks = element('div', 'scrub-marks');
    for (const s of r.stimuli) {
      const mark = element('div', 'scrub-mark');
      mark.style.left = `${(100 * (s.time - r.start)) / (r.duration || 1)}%`;
      mark.title = `${s.label} at ${formatNumber(s.time)} s`;
      marks.appendChild(mark);
    }
    scrub.append(this.scrubber, marks);
    bar.append(
      this.playButton,
      this.timeLabel,
      scrub,
      speed,
      toggle('follow', true, (on) => {
        this.view.follow = on;
        this.shownFrame = -1;
      }, 'follow'),
      toggle('loop', true, (on) => {
        this.loop = on;
      }, 'loop'),
      toggle('muscle colours', Boolean(r.muscles), (on) => {
        this.view.setMuscleColours(on);
        this.shownFrame = -1;
      }, 'colours', Boolean(r.muscles)),
      home,
    );
    return bar;
  }

  setPlaying(on) {
    if (on && !this.playing && this.time >= this.report.end) this.time = this.report.start;
    this.playing = on;
    this.playButton.textContent = on ? 'Pause' : 'Play';
    this.stats.last = 0;
  }

  seek(t) {
    this.time = Math.min(this.report.end, Math.max(this.report.start, t));
    this.showTime(this.time);
  }

  // Interpolates the frames around time t into the reused buffers and
  // updates every view; nothing is allocated here.
  showTime(t) {
    const c = locate(this.frames.times, t, this.cursor);
    const f = c.frame;
    const next = Math.min(this.frames.count - 1, f + 1);
    const a = c.alpha;
    const p = this.frames.positions;
    const n = this.nodesPerFrame;
    const from = f * n;
    const to = next * n;
    for (let i = 0; i < n; i += 1) this.nodes[i] = p[from + i] + (p[to + i] - p[from + i]) * a;
    let thetaScale = 0;
    if (this.theta) {
      const m = this.report.muscles;
      const k = m.count;
      for (let i = 0; i < k; i += 1) this.theta[i] = m.values[f * k + i] + (m.values[next * k + i] - m.values[f * k + i]) * a;
      thetaScale = m.max;
    }
    const centroid = 3 * (a < 0.5 ? f : next);
    this.view.update(this.nodes, this.theta, thetaScale, this.frames.centroid, centroid, t);
    this.view.render();
    this.track.update(a < 0.5 ? f : next);
    this.stack.setTime(t);
    if (f !== this.shownFrame) {
      this.shownFrame = f;
      this.timeLabel.textContent = `${t.toFixed(3)} s`;
      this.scrubber.value = String(t);
      this.scrubber.dataset.frame = String(f);
    }
  }

  tick(now) {
    requestAnimationFrame(this.tick);
    const s = this.stats;
    if (this.playing) {
      const start = performance.now();
      if (s.last > 0) {
        // A tab coming back from the background does not jump ahead.
        const dt = Math.min(0.25, (now - s.last) / 1000);
        this.time += dt * this.speed;
        if (this.time > this.report.end) {
          if (this.loop) this.time = this.report.start + ((this.time - this.report.start) % (this.report.duration || 1));
          else {
            this.time = this.report.end;
            this.setPlaying(false);
          }
        }
        s.interval[s.count % STATS] = now - s.last;
      }
      this.showTime(this.time);
      if (s.last > 0) {
        s.work[s.count % STATS] = performance.now() - start;
        s.count += 1;
      }
      s.last = now;
    } else if (this.view.needsRender || this.shownFrame < 0) {
      this.showTime(this.time);
    }
  }

  // Playback timing of the last frames: the interval between animation
  // frames and the time spent updating and drawing one (ms).
  playbackStats() {
    const s = this.stats;
    const count = Math.min(STATS, s.count);
    const intervals = Array.from(s.interval.subarray(0, count)).sort((x, y) => x - y);
    const work = Array.from(s.work.subarray(0, count)).sort((x, y) => x - y);
    const mean = (v) => v.reduce((x, y) => x + y, 0) / Math.max(1, v.length);
    const at = (v, q) => v[Math.min(v.length - 1, Math.floor(q * v.length))] ?? 0;
    return {
      frames: count,
      meanIntervalMs: mean(intervals),
      p95IntervalMs: at(intervals, 0.95),
      framesPerSecond: count > 0 ? 1000 / mean(intervals) : 0,
      meanWorkMs: mean(work),
      p95WorkMs: at(work, 0.95),
    };
  }
}

const style = document.createElement('style');
style.textContent = css;
document.head.appendChild(style);

try {
  const embedded = document.getElementById('lockworm-data');
  const report = new Report(loadReport(JSON.parse(embedded.textContent)));
  // For scripted use (the browser test, a person's console).
  window.lockwormReport = {
    state: () => ({
      time: report.time,
      frame: report.cursor.frame,
      playing: report.playing,
      speed: report.speed,
      follow: report.view.follow,
      frames: report.frames.count,
    }),
    seek: (t) => report.seek(t),
    play: () => report.setPlaying(true),
    pause: () => report.setPlaying(false),
    setSpeed: (s) => {
      report.speed = s;
    },
    setFollow: (on) => {
      report.view.follow = on;
    },
    setBodyVisible: (on) => {
      report.view.worm.visible = on;
      report.showTime(report.time);
    },
    setMuscleColours: (on) => {
      report.view.setMuscleColours(on);
      report.showTime(report.time);
    },
    render: () => report.showTime(report.time),
    canvas: report.view.canvas,
    view: report.view,  // the three.js scene, camera and renderer
    // The current frame's node positions on the canvas (CSS px).
    projectNodes: () => {
      const out = [];
      const point = [0, 0];
      for (let i = 0; i < report.nodes.length; i += 3) {
        report.view.project(report.nodes[i], report.nodes[i + 1], report.nodes[i + 2], point);
        out.push([point[0], point[1]]);
      }
      return out;
    },
    playbackStats: () => report.playbackStats(),
  };
} catch (error) {
  const message = element('pre', 'load-error', `The report could not be shown: ${error.message}`);
  document.body.appendChild(message);
  throw error;
}
