// The worm's body as a smooth closed tube over its rings of nodes: the ring
// centres joined by a Catmull-Rom spline, the cross-section a circle spanned
// by each ring's own dorsal and left axes (so the tube rolls and twists with
// the body), rounded at both tips. Vertex colours show the muscles' theta.
// All buffers are allocated once; update() only writes into them.
import { BufferAttribute, BufferGeometry, DynamicDrawUsage } from 'three';
import { RING_FRAME, ringFrame } from './data.js';

const AROUND = 24;  // vertices around the tube

// Quadrant of a direction at angle a from the dorsal axis towards the left,
// and the angle of each quadrant's middle: DL 45, VL 135, VR 225, DR 315 deg.
const QUADRANT_ANGLES = [
  { quadrant: 'DL', angle: 0.25 * Math.PI },
  { quadrant: 'VL', angle: 0.75 * Math.PI },
  { quadrant: 'VR', angle: 1.25 * Math.PI },
  { quadrant: 'DR', angle: 1.75 * Math.PI },
];

function catmullRom(p0, p1, p2, p3, t) {
  const t2 = t * t;
  const t3 = t2 * t;
  return 0.5 * (2 * p1 + (-p0 + p2) * t + (2 * p0 - 5 * p1 + 4 * p2 - p3) * t2 + (-p0 + 3 * p1 - 3 * p2 + p3) * t3);
}

function catmullRomSlope(p0, p1, p2, p3, t) {
  const t2 = t * t;
  return 0.5 * ((-p0 + p2) + 2 * (2 * p0 - 5 * p1 + 4 * p2 - p3) * t + 3 * (-p0 + 3 * p1 - 3 * p2 + p3) * t2);
}

export class WormTube {
  constructor(body, muscles) {
    this.body = body;
    this.ringCount = body.ringIds.length;
    // More samples between rings on coarse bodies, fewer on fine ones.
    this.subdivisions = Math.max(1, Math.min(6, Math.round(96 / Math.max(1, this.ringCount - 1))));
    this.samples = (this.ringCount - 1) * this.subdivisions + 1;
    const tubeVertices = this.samples * AROUND;
    this.vertexCount = tubeVertices + 2;  // and one tip vertex at each end
    this.positions = new Float32Array(3 * this.vertexCount);
    this.normals = new Float32Array(3 * this.vertexCount);
    this.colors = new Float32Array(3 * this.vertexCount);
    this.ringScratch = new Float32Array(this.ringCount * RING_FRAME);
    this.radiusScratch = new Float32Array(this.ringCount);
    this.sample = new Float32Array(10);  // centre, tangent, dorsal axis, radius
    this.cosA = new Float32Array(AROUND);
    this.sinA = new Float32Array(AROUND);
    for (let j = 0; j < AROUND; j += 1) {
      this.cosA[j] = Math.cos((2 * Math.PI * j) / AROUND);
      this.sinA[j] = Math.sin((2 * Math.PI * j) / AROUND);
    }
    this.buildMuscleWeights(muscles);
    this.muscleColours = Boolean(muscles);

    const index = [];
    for (let s = 0; s + 1 < this.samples; s += 1) {
      for (let j = 0; j < AROUND; j += 1) {
        const a = s * AROUND + j;
        const b = s * AROUND + ((j + 1) % AROUND);
        const c = a + AROUND;
        const d = b + AROUND;
        index.push(a, b, c, b, d, c);  // counter-clockwise seen from outside
      }
    }
    const headTip = tubeVertices;
    const tailTip = tubeVertices + 1;
    const lastRing = (this.samples - 1) * AROUND;
    for (let j = 0; j < AROUND; j += 1) {
      const next = (j + 1) % AROUND;
      index.push(headTip, next, j);
      index.push(tailTip, lastRing + j, lastRing + next);
    }
    this.geometry = new BufferGeometry();
    this.positionAttribute = new BufferAttribute(this.positions, 3).setUsage(DynamicDrawUsage);
    this.normalAttribute = new BufferAttribute(this.normals, 3).setUsage(DynamicDrawUsage);
    this.colorAttribute = new BufferAttribute(this.colors, 3).setUsage(DynamicDrawUsage);
    this.geometry.setAttribute('position', this.positionAttribute);
    this.geometry.setAttribute('normal', this.normalAttribute);
    this.geometry.setAttribute('color', this.colorAttribute);
    this.geometry.setIndex(index);
  }

  // Each tube vertex takes theta from the four muscles around it: the two
  // nearest quadrant middles around the body, and the two nearest muscle
  // centres along it (muscle k of 24 spans body fraction (k-1)/24..k/24;
  // MVL23 also covers the place of the missing MVL24, as in physics/body.hpp).
  buildMuscleWeights(muscles) {
    this.weightIndex = new Int16Array(4 * this.samples * AROUND);
    this.weightValue = new Float32Array(4 * this.samples * AROUND);
    if (!muscles) return;
    const lookup = new Map();
    for (let m = 0; m < muscles.count; m += 1) lookup.set(`${muscles.quadrants[m]}${muscles.numbers[m]}`, m);
    const muscleAt = (quadrant, number) => {
      let n = Math.min(24, Math.max(1, number));
      if (quadrant === 'VL') n = Math.min(23, n);
      return lookup.get(`${quadrant}${n}`) ?? 0;
    };
    for (let s = 0; s < this.samples; s += 1) {
      const u = s / (this.samples - 1);
      const along = u * 24 - 0.5;  // in muscle centres, 0 = centre of muscle 1
      const k0 = Math.floor(along);
      const wAlong = along - k0;
      for (let j = 0; j < AROUND; j += 1) {
        const angle = (2 * Math.PI * j) / AROUND;
        // Quadrant middles are 90 degrees apart; find the pair around angle.
        const position = (angle - 0.25 * Math.PI + 2 * Math.PI) % (2 * Math.PI) / (0.5 * Math.PI);
        const q0 = Math.floor(position) % 4;
        const q1 = (q0 + 1) % 4;
        const wAround = position - Math.floor(position);
        const v = 4 * (s * AROUND + j);
        const pairs = [
          [QUADRANT_ANGLES[q0].quadrant, k0 + 1, (1 - wAround) * (1 - wAlong)],
          [QUADRANT_ANGLES[q0].quadrant, k0 + 2, (1 - wAround) * wAlong],
          [QUADRANT_ANGLES[q1].quadrant, k0 + 1, wAround * (1 - wAlong)],
          [QUADRANT_ANGLES[q1].quadrant, k0 + 2, wAround * wAlong],
        ];
        for (let p = 0; p < 4; p += 1) {
          this.weightIndex[v + p] = muscleAt(pairs[p][0], pairs[p][1]);
          this.weightValue[v + p] = pairs[p][2];
        }
      }
    }
  }

  // Writes centre (0..2), unit tangent head to tail (3..5), unit dorsal axis
  // (6..8) and radius (9) of the tube at spline parameter x in ring units.
  evaluate(x, out) {
    const rings = this.ringScratch;
    const last = this.ringCount - 1;
    const i = Math.min(last - 1, Math.max(0, Math.floor(x)));
    const t = x - i;
    const i0 = Math.max(0, i - 1) * RING_FRAME;
    const i1 = i * RING_FRAME;
    const i2 = (i + 1) * RING_FRAME;
    const i3 = Math.min(last, i + 2) * RING_FRAME;
    for (let a = 0; a < 3; a += 1) {
      out[a] = catmullRom(rings[i0 + a], rings[i1 + a], rings[i2 + a], rings[i3 + a], t);
    }
    let tx = catmullRomSlope(rings[i0], rings[i1], rings[i2], rings[i3], t);
    let ty = catmullRomSlope(rings[i0 + 1], rings[i1 + 1], rings[i2 + 1], rings[i3 + 1], t);
    let tz = catmullRomSlope(rings[i0 + 2], rings[i1 + 2], rings[i2 + 2], rings[i3 + 2], t);
    const tl = Math.hypot(tx, ty, tz) || 1;
    tx /= tl;
    ty /= tl;
    tz /= tl;
    // Dorsal axis: interpolated, then made normal to the tangent.
    let dx = rings[i1 + 3] * (1 - t) + rings[i2 + 3] * t;
    let dy = rings[i1 + 4] * (1 - t) + rings[i2 + 4] * t;
    let dz = rings[i1 + 5] * (1 - t) + rings[i2 + 5] * t;
    const along = dx * tx + dy * ty + dz * tz;
    dx -= along * tx;
    dy -= along * ty;
    dz -= along * tz;
    const dl = Math.hypot(dx, dy, dz) || 1;
    out[3] = tx;
    out[4] = ty;
    out[5] = tz;
    out[6] = dx / dl;
    out[7] = dy / dl;
    out[8] = dz / dl;
    out[9] = this.radiusScratch[i] * (1 - t) + this.radiusScratch[i + 1] * t;
  }

  // nodes: one frame's node positions (mm); theta: the muscles' theta of that
  // frame (or null), scaled to 0..1 by thetaScale.
  update(nodes, theta, thetaScale) {
    const body = this.body;
    const rings = this.ringScratch;
    for (let r = 0; r < this.ringCount; r += 1) {
      const o = r * RING_FRAME;
      ringFrame(nodes, 0, body.ringIds[r], body.surface, body.cosines, body.sines, rings, o);
      this.radiusScratch[r] =
        0.5 * (Math.hypot(rings[o + 3], rings[o + 4], rings[o + 5]) + Math.hypot(rings[o + 6], rings[o + 7], rings[o + 8]));
    }
    const P = this.positions;
    const N = this.normals;
    const C = this.colors;
    const sample = this.sample;
    const colour = this.muscleColours && theta !== null;
    const inverseScale = thetaScale > 0 ? 1 / thetaScale : 0;
    for (let s = 0; s < this.samples; s += 1) {
      this.evaluate(s / this.subdivisions, sample);
      const cx = sample[0];
      const cy = sample[1];
      const cz = sample[2];
      const tx = sample[3];
      const ty = sample[4];
      const tz = sample[5];
      const dx = sample[6];
      const dy = sample[7];
      const dz = sample[8];
      const radius = sample[9];
      // Left axis = tangent (head to tail) x dorsal: the body frame is
      // (towards the head, left, dorsal), right-handed.
      const lx = ty * dz - tz * dy;
      const ly = tz * dx - tx * dz;
      const lz = tx * dy - ty * dx;
      for (let j = 0; j < AROUND; j += 1) {
        const v = s * AROUND + j;
        const nx = this.cosA[j] * dx + this.sinA[j] * lx;
        const ny = this.cosA[j] * dy + this.sinA[j] * ly;
        const nz = this.cosA[j] * dz + this.sinA[j] * lz;
        P[3 * v] = cx + radius * nx;
        P[3 * v + 1] = cy + radius * ny;
        P[3 * v + 2] = cz + radius * nz;
        N[3 * v] = nx;
        N[3 * v + 1] = ny;
        N[3 * v + 2] = nz;
        let level = 0;
        if (colour) {
          const w = 4 * v;
          level =
            theta[this.weightIndex[w]] * this.weightValue[w] +
            theta[this.weightIndex[w + 1]] * this.weightValue[w + 1] +
            theta[this.weightIndex[w + 2]] * this.weightValue[w + 2] +
            theta[this.weightIndex[w + 3]] * this.weightValue[w + 3];
          level = Math.min(1, Math.max(0, level * inverseScale));
        }
        // Pale body, red where the muscles pull.
        C[3 * v] = 0.9 - 0.05 * level;
        C[3 * v + 1] = 0.84 - 0.72 * level;
        C[3 * v + 2] = 0.74 - 0.64 * level;
      }
      if (s === 0 || s === this.samples - 1) {
        const tip = s === 0 ? this.vertexCount - 2 : this.vertexCount - 1;
        const outward = s === 0 ? -1 : 1;  // the tangent points to the tail
        P[3 * tip] = cx + outward * 0.9 * radius * tx;
        P[3 * tip + 1] = cy + outward * 0.9 * radius * ty;
        P[3 * tip + 2] = cz + outward * 0.9 * radius * tz;
        N[3 * tip] = outward * tx;
        N[3 * tip + 1] = outward * ty;
        N[3 * tip + 2] = outward * tz;
        // The head tip is darker, so the direction of travel reads at a glance.
        const shade = s === 0 ? 0.45 : 0.85;
        C[3 * tip] = shade;
        C[3 * tip + 1] = shade * 0.9;
        C[3 * tip + 2] = shade * 0.8;
      }
    }
    this.positionAttribute.needsUpdate = true;
    this.normalAttribute.needsUpdate = true;
    this.colorAttribute.needsUpdate = true;
  }
}
