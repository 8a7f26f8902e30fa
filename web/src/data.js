// Decodes the data the report embeds (report/report.cpp writes it; the
// encoding is in docs/report.md) and derives what every view shares: node
// positions in mm, ring centres and the centroid track, and the curvature
// kymograph's colour scale. Everything here runs once at load; playback only reads it.

export function decodeBase64(text) {
  const binary = atob(text);
  const bytes = new Uint8Array(binary.length);
  for (let i = 0; i < binary.length; i += 1) bytes[i] = binary.charCodeAt(i);
  return bytes;
}

// uint16 little-endian values between lo and hi (report.hpp append_quantised).
export function decodeQuantised(base64, lo, hi, scale = 1, offset = 0) {
  const bytes = decodeBase64(base64);
  const count = bytes.length >> 1;
  const out = new Float32Array(count);
  const step = (hi - lo) / 65535;
  for (let i = 0; i < count; i += 1) {
    const q = bytes[2 * i] | (bytes[2 * i + 1] << 8);
    out[i] = (lo + q * step) * scale - offset;
  }
  return out;
}

function decodeFloat64(base64) {
  const bytes = decodeBase64(base64);
  const view = new DataView(bytes.buffer);
  const out = new Float64Array(bytes.length >> 3);
  for (let i = 0; i < out.length; i += 1) out[i] = view.getFloat64(8 * i, true);
  return out;
}

// Positions are decoded in mm relative to the middle of the run's floor-plane
// bounding box, which keeps float32 precise when the worm starts far from the
// origin.
function decodePositions(frames, nodes) {
  const p = frames.positions;
  const origin = [500 * (p.min[0] + p.max[0]), 500 * (p.min[1] + p.max[1]), 0];
  const bytes = decodeBase64(p.data);
  const values = new Float32Array(bytes.length >> 1);
  const step = [0, 1, 2].map((a) => (p.max[a] - p.min[a]) / 65535);
  for (let i = 0; i < values.length; i += 1) {
    const axis = i % 3;
    const q = bytes[2 * i] | (bytes[2 * i + 1] << 8);
    values[i] = (p.min[axis] + q * step[axis]) * 1000 - origin[axis];
  }
  if (values.length !== frames.count * nodes * 3) throw new Error('positions: wrong length');
  return { values, origin };
}

// Centre and cross-section axes of one ring from its surface nodes: node k
// sits at angle (k + 1/2) 2 pi / n from the dorsal axis towards the left
// (physics/body.cpp), so projecting the offsets on cos and sin of that angle
// recovers the dorsal and left axes scaled by the ring's radius.
export function ringFrame(positions, base, ids, surface, cosines, sines, out, o) {
  let cx = 0;
  let cy = 0;
  let cz = 0;
  for (let k = 0; k < surface; k += 1) {
    const i = base + 3 * ids[k];
    cx += positions[i];
    cy += positions[i + 1];
    cz += positions[i + 2];
  }
  cx /= surface;
  cy /= surface;
  cz /= surface;
  let dx = 0;
  let dy = 0;
  let dz = 0;
  let lx = 0;
  let ly = 0;
  let lz = 0;
  for (let k = 0; k < surface; k += 1) {
    const i = base + 3 * ids[k];
    const ox = positions[i] - cx;
    const oy = positions[i + 1] - cy;
    const oz = positions[i + 2] - cz;
    dx += ox * cosines[k];
    dy += oy * cosines[k];
    dz += oz * cosines[k];
    lx += ox * sines[k];
    ly += oy * sines[k];
    lz += oz * sines[k];
  }
  const f = 2 / surface;
  out[o] = cx;
  out[o + 1] = cy;
  out[o + 2] = cz;
  out[o + 3] = dx * f;
  out[o + 4] = dy * f;
  out[o + 5] = dz * f;
  out[o + 6] = lx * f;
  out[o + 7] = ly * f;
  out[o + 8] = lz * f;
}

export const RING_FRAME = 9;  // floats per ring: centre, dorsal axis, left axis

function percentile(values, fraction) {
  const sorted = Float32Array.from(values).sort();
  if (sorted.length === 0) return 0;
  return sorted[Math.min(sorted.length - 1, Math.floor(fraction * sorted.length))];
}

// The curvature kymograph, computed by the C++ side (analysis/gait.hpp
// side_curvature): curvature times body length per frame and ring, + towards
// the body side that faces along the floor. Here only its colour scale: the
// 99th percentile of |kappa L| away from the tips, where three points on the
// tapered ends give the noisiest curvature.
function kymograph(report, frameCount, ringCount) {
  const k = report.kymograph;
  const values = decodeQuantised(k.values.data, k.values.min, k.values.max);
  if (k.rings !== ringCount || values.length !== frameCount * ringCount) throw new Error('kymograph: wrong length');
  const inner = [];
  const margin = ringCount >= 7 ? 2 : 0;
  for (let f = 0; f < frameCount; f += 1)
    for (let r = margin; r < ringCount - margin; r += 1) inner.push(Math.abs(values[f * ringCount + r]));
  const scale = Math.max(1e-6, percentile(inner, 0.99));
  return { values, scale };
}

export function loadReport(report) {
  const body = report.body;
  const frameCount = report.frames.count;
  const nodes = body.nodes;
  const times = decodeFloat64(report.frames.time_s.data);
  const { values: positions, origin } = decodePositions(report.frames, nodes);
  const surface = body.surface_nodes_per_ring;
  const cosines = new Float32Array(surface);
  const sines = new Float32Array(surface);
  for (let k = 0; k < surface; k += 1) {
    const phi = ((k + 0.5) * 2 * Math.PI) / surface;
    cosines[k] = Math.cos(phi);
    sines[k] = Math.sin(phi);
  }
  const rings = body.rings.map((ids) => Int32Array.from(ids.slice(0, surface)));
  const ringCount = rings.length;
  const ringFrames = new Float32Array(frameCount * ringCount * RING_FRAME);
  const centroid = new Float32Array(frameCount * 3);
  for (let f = 0; f < frameCount; f += 1) {
    let sx = 0;
    let sy = 0;
    let sz = 0;
    for (let r = 0; r < ringCount; r += 1) {
      const o = (f * ringCount + r) * RING_FRAME;
      ringFrame(positions, f * nodes * 3, rings[r], surface, cosines, sines, ringFrames, o);
      sx += ringFrames[o];
      sy += ringFrames[o + 1];
      sz += ringFrames[o + 2];
    }
    centroid[3 * f] = sx / ringCount;
    centroid[3 * f + 1] = sy / ringCount;
    centroid[3 * f + 2] = sz / ringCount;
  }
  const lengthMm = body.length_m * 1000;
  const frames = { count: frameCount, times, positions, rings: ringFrames, centroid };
  const result = {
    raw: report,
    title: report.title,
    summary: report.summary,
    scene: report.scene,
    driver: report.driver,
    body: { ...body, lengthMm, radiusMm: body.radius_m * 1000, ringIds: rings, surface, cosines, sines, origin },
    frames,
    duration: times[frameCount - 1] - times[0],
    start: times[0],
    end: times[frameCount - 1],
    stimuli: (report.stimuli || []).map((s) => {
      const x = Number(s.fields?.x_mm);
      const y = Number(s.fields?.y_mm);
      const placed = s.fields && s.fields.x_mm !== undefined && s.fields.y_mm !== undefined && Number.isFinite(x) && Number.isFinite(y);
      // The touch log of lockworm run has on and off events.
      const label = s.fields?.event ? `${s.kind} ${s.fields.event}` : s.kind;
      return { time: s.time_s, kind: s.kind, label, fields: s.fields || {}, x: placed ? x - origin[0] : null, y: placed ? y - origin[1] : null };
    }),
    muscles: null,
    neurons: null,
  };
  result.kymograph = kymograph(report, frameCount, ringCount);
  if (report.muscles) {
    const m = report.muscles;
    result.muscles = {
      source: m.source,
      quantity: m.quantity,
      names: m.names,
      quadrants: m.quadrants,
      numbers: m.numbers,
      count: m.names.length,
      min: m.values.min,
      max: m.values.max,
      values: decodeQuantised(m.values.data, m.values.min, m.values.max),
    };
  }
  if (report.neurons) {
    const n = report.neurons;
    result.neurons = {
      names: n.names,
      classes: n.classes,
      count: n.names.length,
      unit: n.unit,
      min: n.values.min,
      max: n.values.max,
      values: decodeQuantised(n.values.data, n.values.min, n.values.max),
    };
  }
  return result;
}

// Grid lines on the plate: 0.1 body length, times ten until a span holds at most 400 steps.
export function gridStep(span, lengthMm) {
  let step = 0.1 * lengthMm;
  while (span / step > 400) step *= 10;
  return step;
}

// The frame at or before time t and how far t is towards the next one.
export function locate(times, t, out) {
  const last = times.length - 1;
  if (t <= times[0] || last === 0) {
    out.frame = 0;
    out.alpha = 0;
    return out;
  }
  if (t >= times[last]) {
    out.frame = last;
    out.alpha = 0;
    return out;
  }
  let lo = 0;
  let hi = last;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (times[mid] <= t) lo = mid;
    else hi = mid;
  }
  out.frame = lo;
  const span = times[lo + 1] - times[lo];
  out.alpha = span > 0 ? (t - times[lo]) / span : 0;
  return out;
}
