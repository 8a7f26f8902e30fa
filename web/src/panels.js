// The 2D panels. The time panels (kymograph, muscle and neuron heatmaps)
// share one time axis and one cursor line; each draws its image once (and
// again on resize or a new filter), so playback only moves the cursor.

import { gridStep } from './data.js';

const GUTTER = 120;  // CSS px left of every time panel's plot, for row labels
const RIGHT = 12;

// 256-entry RGB lookup tables from a few colour stops.
function colourTable(stops) {
  const table = new Uint8ClampedArray(256 * 3);
  for (let i = 0; i < 256; i += 1) {
    const x = i / 255;
    let k = 0;
    while (k + 1 < stops.length - 1 && stops[k + 1][0] < x) k += 1;
    const [x0, c0] = stops[k];
    const [x1, c1] = stops[k + 1];
    const t = x1 > x0 ? Math.min(1, Math.max(0, (x - x0) / (x1 - x0))) : 0;
    for (let a = 0; a < 3; a += 1) table[3 * i + a] = c0[a] + (c1[a] - c0[a]) * t;
  }
  return table;
}

export const COLOURS = {
  // Diverging for signed curvature: blue (ventral or right) to red.
  diverging: colourTable([
    [0, [33, 102, 172]],
    [0.25, [103, 169, 207]],
    [0.5, [247, 247, 247]],
    [0.75, [239, 138, 98]],
    [1, [178, 24, 43]],
  ]),
  // Sequential, dark to bright, for membrane potential.
  voltage: colourTable([
    [0, [13, 8, 135]],
    [0.25, [126, 3, 168]],
    [0.5, [204, 71, 120]],
    [0.75, [248, 149, 64]],
    [1, [240, 249, 33]],
  ]),
  // Sequential, white to deep red, for muscle activation.
  activation: colourTable([
    [0, [250, 248, 240]],
    [0.35, [252, 187, 161]],
    [0.7, [239, 59, 44]],
    [1, [103, 0, 13]],
  ]),
};

function cssColour(table, x) {
  const i = 3 * Math.round(255 * Math.min(1, Math.max(0, x)));
  return `rgb(${table[i]},${table[i + 1]},${table[i + 2]})`;
}

function element(tag, className, text) {
  const e = document.createElement(tag);
  if (className) e.className = className;
  if (text !== undefined) e.textContent = text;
  return e;
}

export function formatNumber(v) {
  if (v === null || v === undefined) return '\u2014';
  if (typeof v !== 'number') return String(v);
  if (Number.isInteger(v)) return String(v);
  const a = Math.abs(v);
  if (a !== 0 && (a < 1e-3 || a >= 1e6)) return v.toExponential(3);
  return String(Number(v.toPrecision(4)));
}

// A colour bar legend: low label, gradient, high label.
function legend(table, low, high, caption) {
  const box = element('span', 'legend');
  const bar = document.createElement('canvas');
  bar.width = 128;
  bar.height = 1;
  const g = bar.getContext('2d');
  const image = g.createImageData(128, 1);
  for (let i = 0; i < 128; i += 1) {
    const t = 3 * Math.round((255 * i) / 127);
    image.data.set([table[t], table[t + 1], table[t + 2], 255], 4 * i);
  }
  g.putImageData(image, 0, 0);
  bar.className = 'legend-bar';
  box.append(element('span', 'legend-label', low), bar, element('span', 'legend-label', high));
  if (caption) box.append(element('span', 'legend-caption', caption));
  return box;
}

// The stack of time panels with the shared axis, cursor and stimulus marks.
// The reversals and turns of a run's summary (absent in older runs), as
// timeline bands.
export function behaviourEvents(summary) {
  const b = summary?.behaviour;
  if (!b) return [];
  const events = [];
  for (const r of b.reversals || []) {
    events.push({ kind: 'reversal', start: r.start_s, end: r.end_s,
      label: `reversal ${formatNumber(r.start_s)}–${formatNumber(r.end_s)} s, ${formatNumber(r.distance_mm)} mm back` });
  }
  for (const t of b.turns || []) {
    events.push({ kind: 'turn', start: t.start_s, end: t.end_s,
      label: `${t.kind} turn ${formatNumber(t.start_s)}–${formatNumber(t.end_s)} s, ${formatNumber(t.angle_deg)}°` });
  }
  return events;
}

export class TimeStack {
  constructor(container, report, seek) {
    this.report = report;
    this.seek = seek;
    this.root = element('section', 'timeline');
    container.appendChild(this.root);
    this.panels = [];
    this.body = element('div', 'timeline-body');
    this.root.appendChild(this.body);
    this.axis = document.createElement('canvas');
    this.axis.className = 'time-axis';
    this.root.appendChild(this.axis);
    this.overlay = element('div', 'timeline-overlay');
    this.overlay.style.left = `${GUTTER}px`;
    this.overlay.style.right = `${RIGHT}px`;
    this.cursor = element('div', 'cursor');
    this.overlay.appendChild(this.cursor);
    for (const s of report.stimuli) {
      const mark = element('div', 'stimulus-mark');
      mark.dataset.time = String(s.time);
      mark.title = `${s.label} at ${formatNumber(s.time)} s`;
      this.overlay.appendChild(mark);
    }
    // Behaviour the run scored (summary.json behaviour): each reversal and
    // turn as a band over its time.
    for (const e of behaviourEvents(report.summary)) {
      const band = element('div', `behaviour-band behaviour-${e.kind}`);
      band.dataset.start = String(e.start);
      band.dataset.end = String(e.end);
      band.title = e.label;
      this.overlay.appendChild(band);
    }
    this.root.appendChild(this.overlay);
    this.cursorPixel = -1;
    this.width = 0;
    new ResizeObserver(() => this.layout()).observe(this.root);
  }

  add(panel) {
    this.panels.push(panel);
    this.body.appendChild(panel.root);
    panel.attach(this);
  }

  plotWidth() {
    return Math.max(10, this.root.clientWidth - GUTTER - RIGHT);
  }

  timeAt(x) {
    const t = this.report.start + (x / this.plotWidth()) * this.report.duration;
    return Math.min(this.report.end, Math.max(this.report.start, t));
  }

  xOf(t) {
    return this.report.duration > 0 ? ((t - this.report.start) / this.report.duration) * this.plotWidth() : 0;
  }

  layout() {
    const width = this.root.clientWidth;
    if (width === this.width) return;
    this.width = width;
    for (const p of this.panels) p.draw();
    this.drawAxis();
    for (const mark of this.overlay.querySelectorAll('.stimulus-mark')) mark.style.left = `${this.xOf(Number(mark.dataset.time))}px`;
    for (const band of this.overlay.querySelectorAll('.behaviour-band')) {
      const left = this.xOf(Number(band.dataset.start));
      band.style.left = `${left}px`;
      band.style.width = `${Math.max(2, this.xOf(Number(band.dataset.end)) - left)}px`;
    }
    this.cursorPixel = -1;
    this.setTime(this.time ?? this.report.start);
  }

  drawAxis() {
    const ratio = window.devicePixelRatio || 1;
    const width = this.root.clientWidth;
    const height = 22;
    this.axis.width = Math.round(width * ratio);
    this.axis.height = Math.round(height * ratio);
    this.axis.style.height = `${height}px`;
    const g = this.axis.getContext('2d');
    g.scale(ratio, ratio);
    g.fillStyle = '#c9d1dc';
    g.strokeStyle = '#6b7686';
    g.font = '11px system-ui, sans-serif';
    g.textAlign = 'center';
    g.fillText('time (s)', GUTTER / 2, 15);
    const duration = this.report.duration;
    const plot = this.plotWidth();
    const roughStep = duration / Math.max(1, plot / 90);
    const magnitude = 10 ** Math.floor(Math.log10(roughStep || 1));
    const step = [1, 2, 5, 10].map((m) => m * magnitude).find((s) => s >= roughStep) || magnitude;
    for (let t = Math.ceil(this.report.start / step) * step; t <= this.report.end + 1e-9; t += step) {
      const x = GUTTER + this.xOf(t);
      g.beginPath();
      g.moveTo(x, 0);
      g.lineTo(x, 5);
      g.stroke();
      g.fillText(formatNumber(Number(t.toPrecision(6))), x, 16);
    }
  }

  // Moves the cursor; touches the page only when it moves by a pixel.
  setTime(t) {
    this.time = t;
    const x = Math.round(this.xOf(t));
    if (x === this.cursorPixel) return;
    this.cursorPixel = x;
    this.cursor.style.transform = `translateX(${x}px)`;
  }
}

// One panel of the stack: title line with controls, then a canvas whose plot
// starts at GUTTER. Subclasses fill drawImage().
class TimePanel {
  constructor(name, title) {
    this.root = element('div', `panel time-panel panel-${name}`);
    this.header = element('div', 'panel-header');
    this.header.appendChild(element('h2', null, title));
    this.root.appendChild(this.header);
    this.canvas = document.createElement('canvas');
    this.canvas.className = `panel-canvas canvas-${name}`;
    this.root.appendChild(this.canvas);
    this.note = element('p', 'panel-note');
    this.root.appendChild(this.note);
    this.tooltip = element('div', 'tooltip');
    this.root.appendChild(this.tooltip);
  }

  attach(stack) {
    this.stack = stack;
    const seekAt = (event) => {
      const x = event.clientX - this.canvas.getBoundingClientRect().left - GUTTER;
      if (x >= 0) stack.seek(stack.timeAt(x));
    };
    this.canvas.addEventListener('pointerdown', (event) => {
      seekAt(event);
      this.canvas.setPointerCapture(event.pointerId);
    });
    this.canvas.addEventListener('pointermove', (event) => {
      if (event.buttons & 1) seekAt(event);
      this.hover(event);
    });
    this.canvas.addEventListener('pointerleave', () => {
      this.tooltip.style.display = 'none';
    });
  }

  // Sizes the canvas for the current width and height and returns its 2D
  // context in CSS pixels.
  context(height) {
    const ratio = window.devicePixelRatio || 1;
    const width = this.stack.root.clientWidth;
    this.canvas.width = Math.round(width * ratio);
    this.canvas.height = Math.round(height * ratio);
    this.canvas.style.height = `${height}px`;
    this.height = height;
    const g = this.canvas.getContext('2d');
    g.setTransform(ratio, 0, 0, ratio, 0, 0);
    g.clearRect(0, 0, width, height);
    return g;
  }

  // A channels x frames image (one pixel per value) scaled into the plot.
  blit(g, image, top, height) {
    const source = document.createElement('canvas');
    source.width = image.width;
    source.height = image.height;
    source.getContext('2d').putImageData(image, 0, 0);
    g.imageSmoothingEnabled = false;
    g.drawImage(source, GUTTER, top, this.stack.plotWidth(), height);
  }

  showTooltip(event, text) {
    const rect = this.root.getBoundingClientRect();
    this.tooltip.textContent = text;
    this.tooltip.style.display = 'block';
    this.tooltip.style.left = `${event.clientX - rect.left + 14}px`;
    this.tooltip.style.top = `${event.clientY - rect.top + 10}px`;
  }

  // The frame and plot row under the pointer, or null.
  locate(event, rows) {
    const rect = this.canvas.getBoundingClientRect();
    const x = event.clientX - rect.left - GUTTER;
    const y = event.clientY - rect.top;
    if (x < 0 || x > this.stack.plotWidth() || y < 0 || y >= this.height || rows === 0) return null;
    const frames = this.stack.report.frames.count;
    return {
      frame: Math.min(frames - 1, Math.floor((x / this.stack.plotWidth()) * frames)),
      row: Math.min(rows - 1, Math.floor((y / this.height) * rows)),
    };
  }

  hover() {}
}

// Curvature (body position x time): head at the top.
export class KymographPanel extends TimePanel {
  constructor(report) {
    super('kymograph', 'Curvature kymograph');
    this.report = report;
    const k = report.kymograph;
    this.header.appendChild(
      legend(COLOURS.diverging, formatNumber(-k.scale), formatNumber(k.scale),
        report.body.lying_on === 'ventral' ? 'curvature \u00d7 body length, + towards the left' : 'curvature \u00d7 body length, + towards dorsal'),
    );
    this.note.textContent = 'Rows: body position, head (top) to tail; columns: time. A forward wave runs down and to the right.';
  }

  draw() {
    const report = this.report;
    const rings = report.body.ringIds.length;
    const frames = report.frames.count;
    const height = 150;
    const g = this.context(height);
    const image = new ImageData(frames, rings);
    const { values, scale } = report.kymograph;
    const table = COLOURS.diverging;
    for (let r = 0; r < rings; r += 1) {
      for (let f = 0; f < frames; f += 1) {
        const x = 0.5 + (0.5 * values[f * rings + r]) / scale;
        const c = 3 * Math.round(255 * Math.min(1, Math.max(0, x)));
        const p = 4 * (r * frames + f);
        image.data[p] = table[c];
        image.data[p + 1] = table[c + 1];
        image.data[p + 2] = table[c + 2];
        image.data[p + 3] = 255;
      }
    }
    this.blit(g, image, 0, height);
    g.fillStyle = '#c9d1dc';
    g.font = '11px system-ui, sans-serif';
    g.textAlign = 'right';
    g.fillText('head', GUTTER - 8, 12);
    g.fillText('tail', GUTTER - 8, height - 4);
  }

  hover(event) {
    const rings = this.report.body.ringIds.length;
    const at = this.locate(event, rings);
    if (!at) return;
    const k = this.report.kymograph.values[at.frame * rings + at.row];
    const t = this.report.frames.times[at.frame];
    this.showTooltip(event, `ring ${at.row + 1} of ${rings}, t = ${formatNumber(t)} s: \u03ba\u00b7L = ${formatNumber(k)}`);
  }
}

// The body's heading over time (summary.json behaviour.heading), unwrapped
// degrees: a turn is a step, a loop a ramp of 360.
export class HeadingPanel extends TimePanel {
  constructor(report) {
    super('heading', 'Heading');
    const h = report.summary?.behaviour?.heading;
    this.times = h?.time_s || [];
    this.degrees = h?.heading_deg || [];
    this.note.textContent = this.times.length
      ? 'The body\u2019s direction (posterior half to anterior half), degrees counterclockwise from +x, unwrapped.'
      : 'No heading in this run\u2019s summary.json (written by lockworm before the behaviour scoring).';
  }

  draw() {
    const height = 80;
    const g = this.context(height);
    if (this.degrees.length < 2) return;
    let lo = Math.min(...this.degrees);
    let hi = Math.max(...this.degrees);
    if (hi - lo < 10) {
      lo -= 5;
      hi += 5;
    }
    const y = (d) => 6 + (1 - (d - lo) / (hi - lo)) * (height - 12);
    g.strokeStyle = '#8fb8ff';
    g.lineWidth = 1.5;
    g.beginPath();
    this.times.forEach((t, i) => {
      const x = GUTTER + this.stack.xOf(t);
      if (i === 0) g.moveTo(x, y(this.degrees[i]));
      else g.lineTo(x, y(this.degrees[i]));
    });
    g.stroke();
    g.fillStyle = '#c9d1dc';
    g.font = '11px system-ui, sans-serif';
    g.textAlign = 'right';
    g.fillText(`${formatNumber(hi)}\u00b0`, GUTTER - 8, 12);
    g.fillText(`${formatNumber(lo)}\u00b0`, GUTTER - 8, height - 4);
  }

  hover(event) {
    if (this.times.length === 0) return;
    const x = event.clientX - this.canvas.getBoundingClientRect().left - GUTTER;
    const t = this.stack.timeAt(x);
    let i = 0;
    while (i + 1 < this.times.length && this.times[i + 1] <= t) i += 1;
    this.showTooltip(event, `t = ${formatNumber(this.times[i])} s: heading ${formatNumber(this.degrees[i])}\u00b0`);
  }
}

// Channels x time, grouped (muscle quadrants, neuron classes), optionally
// filtered by a search box.
class HeatmapPanel extends TimePanel {
  constructor(name, title, report, channels, groups, table, valueLabel) {
    super(name, title);
    this.report = report;
    this.channels = channels;
    this.groups = groups;  // group name per channel
    this.table = table;
    this.valueLabel = valueLabel;
    this.visible = channels ? Array.from({ length: channels.count }, (_, i) => i) : [];
    this.header.appendChild(legend(table, formatNumber(channels.min), formatNumber(channels.max), valueLabel));
  }

  rowHeight(rows) {
    if (rows <= 40) return 12;
    return Math.max(1, Math.min(4, Math.floor(600 / rows)));
  }

  draw() {
    const rows = this.visible.length;
    const height = Math.max(24, rows * this.rowHeight(rows));
    const g = this.context(height);
    this.canvas.dataset.rows = String(rows);
    if (rows === 0) {
      g.fillStyle = '#8a94a3';
      g.font = '12px system-ui, sans-serif';
      g.fillText('no channel matches', GUTTER + 8, 16);
      return;
    }
    const frames = this.report.frames.count;
    const count = this.channels.count;
    const values = this.channels.values;
    const lo = this.channels.min;
    const span = this.channels.max - lo || 1;
    const image = new ImageData(frames, rows);
    const table = this.table;
    for (let r = 0; r < rows; r += 1) {
      const channel = this.visible[r];
      for (let f = 0; f < frames; f += 1) {
        const c = 3 * Math.round((255 * (values[f * count + channel] - lo)) / span);
        const p = 4 * (r * frames + f);
        image.data[p] = table[c];
        image.data[p + 1] = table[c + 1];
        image.data[p + 2] = table[c + 2];
        image.data[p + 3] = 255;
      }
    }
    this.blit(g, image, 0, height);
    // Labels: every row when they fit, else one per group, and a line
    // between groups.
    const rowPx = height / rows;
    g.font = '10px system-ui, sans-serif';
    g.textAlign = 'right';
    g.textBaseline = 'middle';
    g.fillStyle = '#c9d1dc';
    g.strokeStyle = 'rgba(20, 24, 32, 0.9)';
    let groupStart = 0;
    let lastLabel = -Infinity;  // y of the last group label, so none overlap
    for (let r = 0; r <= rows; r += 1) {
      const group = r < rows ? this.groups[this.visible[r]] : null;
      const previous = r > 0 ? this.groups[this.visible[r - 1]] : null;
      if (r > 0 && group !== previous) {
        const y = ((groupStart + r) / 2) * rowPx;
        if (rowPx < 9 && y - lastLabel >= 11) {
          g.fillText(previous, GUTTER - 8, Math.max(6, y));
          lastLabel = Math.max(6, y);
        }
        // Lines only around groups tall enough that they do not hide the data.
        if ((r - groupStart) * rowPx >= 6) {
          g.beginPath();
          g.moveTo(GUTTER, r * rowPx);
          g.lineTo(GUTTER + this.stack.plotWidth(), r * rowPx);
          g.stroke();
        }
        groupStart = r;
      }
      if (r < rows && rowPx >= 9) g.fillText(this.channels.names[this.visible[r]], GUTTER - 8, (r + 0.5) * rowPx);
    }
  }

  hover(event) {
    const at = this.locate(event, this.visible.length);
    if (!at) return;
    const channel = this.visible[at.row];
    const v = this.channels.values[at.frame * this.channels.count + channel];
    const t = this.report.frames.times[at.frame];
    this.showTooltip(event, `${this.channels.names[channel]} (${this.groups[channel]}), t = ${formatNumber(t)} s: ${formatNumber(v)} ${this.valueLabel}`);
  }
}

export class MusclePanel extends HeatmapPanel {
  constructor(report) {
    const m = report.muscles;
    super('muscles', 'Muscle activation', report, m, m.quadrants, COLOURS.activation, '\u03b8');
    this.note.textContent = `Rows: the 95 body-wall muscles by quadrant (dorsal-left, dorsal-right, ventral-left, ventral-right), head to tail within each; ${m.quantity}.`;
  }
}

export class NeuronPanel extends HeatmapPanel {
  constructor(report) {
    const n = report.neurons;
    super('neurons', 'Neuron activity', report, n, n.classes, COLOURS.voltage, n.unit);
    this.search = document.createElement('input');
    this.search.type = 'search';
    this.search.placeholder = 'name or class, e.g. AVB, DB';
    this.search.className = 'neuron-search';
    this.search.setAttribute('aria-label', 'search neurons by name or class');
    this.count = element('span', 'neuron-count');
    this.header.append(this.search, this.count);
    this.search.addEventListener('input', () => this.filter(this.search.value));
    this.note.textContent = 'Rows: membrane potential of every neuron, grouped by class; several terms may be separated by commas or spaces.';
    this.filter('');
  }

  filter(query) {
    const terms = query.toLowerCase().split(/[\s,]+/).filter((s) => s.length > 0);
    const n = this.channels;
    this.visible = [];
    for (let i = 0; i < n.count; i += 1) {
      const name = n.names[i].toLowerCase();
      const group = n.classes[i].toLowerCase();
      if (terms.length === 0 || terms.some((t) => name.includes(t) || group === t)) this.visible.push(i);
    }
    this.count.textContent = `${this.visible.length} of ${n.count} neurons`;
    if (this.stack) this.draw();
  }
}

// A panel in the stack that says what is missing and why.
export class AbsentPanel extends TimePanel {
  constructor(name, title, message) {
    super(name, title);
    this.root.classList.add('absent');
    this.canvas.remove();
    this.note.textContent = message;
  }

  attach(stack) {
    this.stack = stack;
  }

  draw() {}
}

// Top view of the plate: the centroid's path, the body now, stimulus sources.
export class TrackPanel {
  constructor(container, report) {
    this.report = report;
    this.root = element('div', 'panel track-panel');
    this.root.appendChild(element('h2', null, 'Centroid track'));
    this.stage = element('div', 'track-stage');
    this.base = document.createElement('canvas');
    this.top = document.createElement('canvas');
    this.base.className = 'track-canvas';
    this.top.className = 'track-canvas track-overlay';
    this.stage.append(this.base, this.top);
    this.root.appendChild(this.stage);
    this.caption = element('p', 'panel-note');
    this.root.appendChild(this.caption);
    container.appendChild(this.root);
    this.bounds();
    this.size = 0;
    new ResizeObserver(() => this.draw()).observe(this.stage);
  }

  bounds() {
    const p = this.report.frames.positions;
    let minX = Infinity;
    let minY = Infinity;
    let maxX = -Infinity;
    let maxY = -Infinity;
    for (let i = 0; i < p.length; i += 3) {
      minX = Math.min(minX, p[i]);
      maxX = Math.max(maxX, p[i]);
      minY = Math.min(minY, p[i + 1]);
      maxY = Math.max(maxY, p[i + 1]);
    }
    for (const s of this.report.stimuli) {
      if (s.x === null) continue;
      minX = Math.min(minX, s.x);
      maxX = Math.max(maxX, s.x);
      minY = Math.min(minY, s.y);
      maxY = Math.max(maxY, s.y);
    }
    const pad = 0.15 * this.report.body.lengthMm;
    this.box = { minX: minX - pad, maxX: maxX + pad, minY: minY - pad, maxY: maxY + pad };
  }

  // Equal scales on both axes, y up.
  mapping(size) {
    const b = this.box;
    const span = Math.max(b.maxX - b.minX, b.maxY - b.minY);
    const scale = size / span;
    const ox = 0.5 * (size - (b.maxX - b.minX) * scale);
    const oy = 0.5 * (size - (b.maxY - b.minY) * scale);
    return { scale, x: (x) => ox + (x - b.minX) * scale, y: (y) => size - (oy + (y - b.minY) * scale) };
  }

  draw() {
    const size = Math.max(50, Math.floor(this.stage.clientWidth));
    if (size === this.size) return;
    this.size = size;
    const ratio = window.devicePixelRatio || 1;
    for (const c of [this.base, this.top]) {
      c.width = Math.round(size * ratio);
      c.height = Math.round(size * ratio);
      c.style.width = `${size}px`;
      c.style.height = `${size}px`;
    }
    this.stage.style.height = `${size}px`;
    this.map = this.mapping(size);
    const g = this.base.getContext('2d');
    g.setTransform(ratio, 0, 0, ratio, 0, 0);
    g.fillStyle = '#cbbf9a';
    g.fillRect(0, 0, size, size);
    const m = this.map;
    // Grid every 0.1 body length (coarser on a wide track).
    const step = gridStep(Math.max(this.box.maxX - this.box.minX, this.box.maxY - this.box.minY), this.report.body.lengthMm);
    g.strokeStyle = 'rgba(90, 80, 55, 0.25)';
    g.lineWidth = 1;
    for (let x = Math.ceil(this.box.minX / step) * step; x <= this.box.maxX; x += step) {
      g.beginPath();
      g.moveTo(m.x(x), 0);
      g.lineTo(m.x(x), size);
      g.stroke();
    }
    for (let y = Math.ceil(this.box.minY / step) * step; y <= this.box.maxY; y += step) {
      g.beginPath();
      g.moveTo(0, m.y(y));
      g.lineTo(size, m.y(y));
      g.stroke();
    }
    const c = this.report.frames.centroid;
    g.strokeStyle = '#2f6fb5';
    g.lineWidth = 2;
    g.beginPath();
    for (let f = 0; f < this.report.frames.count; f += 1) {
      if (f === 0) g.moveTo(m.x(c[0]), m.y(c[1]));
      else g.lineTo(m.x(c[3 * f]), m.y(c[3 * f + 1]));
    }
    g.stroke();
    g.fillStyle = '#2f6fb5';
    g.beginPath();
    g.arc(m.x(c[0]), m.y(c[1]), 4, 0, 2 * Math.PI);
    g.fill();
    for (const s of this.report.stimuli) {
      if (s.x === null) continue;
      g.fillStyle = '#e08a1e';
      g.beginPath();
      g.arc(m.x(s.x), m.y(s.y), 5, 0, 2 * Math.PI);
      g.fill();
    }
    // Scale bar: one grid step.
    g.fillStyle = '#2b2b2b';
    g.fillRect(10, size - 14, step * m.scale, 3);
    g.font = '11px system-ui, sans-serif';
    g.fillText(`${formatNumber(step)} mm`, 10, size - 20);
    const first = this.report.frames.centroid;
    const last = 3 * (this.report.frames.count - 1);
    const distance = Math.hypot(first[last] - first[0], first[last + 1] - first[1]);
    this.caption.textContent = `Top view of the plate. Blue: the centroid's path (dot: start), ${formatNumber(distance)} mm from start to end; dark: the body now.`;
    this.drawnFrame = -1;
  }

  // The body's midline now, head marked; redrawn only when the frame changes.
  update(frame) {
    if (!this.map || frame === this.drawnFrame) return;
    this.drawnFrame = frame;
    const ratio = window.devicePixelRatio || 1;
    const g = this.top.getContext('2d');
    g.setTransform(ratio, 0, 0, ratio, 0, 0);
    g.clearRect(0, 0, this.size, this.size);
    const rings = this.report.body.ringIds.length;
    const r = this.report.frames.rings;
    const base = frame * rings * 9;
    const m = this.map;
    g.strokeStyle = '#3b2f2a';
    g.lineWidth = Math.max(2, 2 * this.report.body.radiusMm * m.scale);
    g.lineCap = 'round';
    g.beginPath();
    for (let i = 0; i < rings; i += 1) {
      const x = m.x(r[base + 9 * i]);
      const y = m.y(r[base + 9 * i + 1]);
      if (i === 0) g.moveTo(x, y);
      else g.lineTo(x, y);
    }
    g.stroke();
    g.fillStyle = '#d23c2a';
    g.beginPath();
    g.arc(m.x(r[base]), m.y(r[base + 1]), 3, 0, 2 * Math.PI);
    g.fill();
  }
}

// summary.json as a grid of key and value; the long column descriptions are
// left out.
export function summaryTable(container, report) {
  const root = element('div', 'panel summary-panel');
  root.appendChild(element('h2', null, 'Summary (summary.json)'));
  const grid = element('dl', 'summary-grid');
  const add = (key, value) => {
    const item = element('div', 'summary-item');
    item.append(element('dt', null, key), element('dd', null, formatNumber(value)));
    grid.appendChild(item);
  };
  const walk = (prefix, object) => {
    for (const key of Object.keys(object)) {
      const value = object[key];
      if (key === 'columns') continue;
      if (value !== null && typeof value === 'object' && !Array.isArray(value)) walk(`${prefix}${key}.`, value);
      else if (Array.isArray(value)) {
        const plain = value.every((v) => v === null || typeof v !== 'object');
        add(`${prefix}${key}`, plain ? value.map(formatNumber).join(', ') : JSON.stringify(value));
      } else add(`${prefix}${key}`, value);
    }
  };
  walk('', report.summary);
  root.appendChild(grid);
  container.appendChild(root);
  return root;
}

export function stimulusTable(container, report) {
  const root = element('div', 'panel stimulus-panel');
  root.appendChild(element('h2', null, 'Stimuli'));
  if (report.stimuli.length === 0) {
    root.appendChild(element('p', 'panel-note', 'No stimuli in this run (no stimuli.csv).'));
  } else {
    const table = element('table', 'summary');
    const fieldNames = [...new Set(report.stimuli.flatMap((s) => Object.keys(s.fields)))];
    const head = element('tr');
    for (const name of ['time_s', 'kind', ...fieldNames]) head.appendChild(element('th', null, name));
    table.appendChild(head);
    for (const s of report.stimuli) {
      const row = element('tr');
      row.append(element('td', null, formatNumber(s.time)), element('td', null, s.kind));
      for (const name of fieldNames) row.appendChild(element('td', null, s.fields[name] ?? ''));
      table.appendChild(row);
    }
    root.appendChild(table);
  }
  container.appendChild(root);
}

export { cssColour };
