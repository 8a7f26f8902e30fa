// The 3D view: the plate, the centroid track drawn on it, stimulus sources,
// and the worm's tube; an orbiting camera that can follow the worm. Units
// are mm, z up, as in the physics (metres there).
import {
  BufferAttribute,
  BufferGeometry,
  CircleGeometry,
  Color,
  CylinderGeometry,
  DirectionalLight,
  DoubleSide,
  GridHelper,
  HemisphereLight,
  Line,
  LineBasicMaterial,
  Mesh,
  MeshBasicMaterial,
  MeshPhongMaterial,
  PerspectiveCamera,
  PlaneGeometry,
  Scene,
  Vector3,
  WebGLRenderer,
} from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { gridStep } from './data.js';
import { WormTube } from './tube.js';

export class WormView {
  constructor(container, report) {
    this.report = report;
    this.container = container;
    this.canvas = document.createElement('canvas');
    this.canvas.className = 'view3d-canvas';
    container.appendChild(this.canvas);
    this.renderer = new WebGLRenderer({ canvas: this.canvas, antialias: true });
    this.renderer.setPixelRatio(Math.min(2, window.devicePixelRatio || 1));
    this.scene = new Scene();
    this.scene.background = new Color(0x1d2430);

    this.scene.add(new HemisphereLight(0xf4f1ea, 0x3a3226, 1.6));
    const sun = new DirectionalLight(0xffffff, 2.2);
    sun.position.set(-2, -3, 6);
    this.scene.add(sun);

    const lengthMm = report.body.lengthMm;
    this.camera = new PerspectiveCamera(40, 1, lengthMm * 0.01, lengthMm * 400);
    this.camera.up.set(0, 0, 1);
    this.addPlate();
    this.addTrack();
    this.addStimulusSources();
    this.addObstacles();

    this.tube = new WormTube(report.body, report.muscles);
    this.wormMaterial = new MeshPhongMaterial({ vertexColors: true, shininess: 40, specular: 0x303030 });
    this.worm = new Mesh(this.tube.geometry, this.wormMaterial);
    this.worm.frustumCulled = false;  // its bounds change every frame
    this.scene.add(this.worm);

    this.controls = new OrbitControls(this.camera, this.canvas);
    this.controls.enableDamping = false;
    this.controls.screenSpacePanning = true;
    this.controls.addEventListener('change', () => {
      this.needsRender = true;
    });
    this.follow = true;
    this.followDelta = new Vector3();
    this.homeCamera();
    this.resizeObserver = new ResizeObserver(() => this.resize());
    this.resizeObserver.observe(container);
    this.resize();
  }

  addPlate() {
    const frames = this.report.frames;
    const body = this.report.body;
    let minX = Infinity;
    let minY = Infinity;
    let maxX = -Infinity;
    let maxY = -Infinity;
    for (let i = 0; i < frames.positions.length; i += 3) {
      minX = Math.min(minX, frames.positions[i]);
      maxX = Math.max(maxX, frames.positions[i]);
      minY = Math.min(minY, frames.positions[i + 1]);
      maxY = Math.max(maxY, frames.positions[i + 1]);
    }
    const margin = body.lengthMm;
    const size = Math.max(maxX - minX, maxY - minY) + 2 * margin;
    const centreX = 0.5 * (minX + maxX);
    const centreY = 0.5 * (minY + maxY);
    const floor = this.report.scene?.medium?.floor !== false;
    // Unlit: a flat plate shades evenly anyway, and per-pixel lighting of the
    // largest surface on screen is what software WebGL pays most for.
    const plate = new Mesh(
      new PlaneGeometry(size, size),
      new MeshBasicMaterial({ color: 0xb9ad88, transparent: !floor, opacity: floor ? 1 : 0.25 }),
    );
    plate.position.set(centreX, centreY, 0);
    this.scene.add(plate);
    this.plateSize = size;
    this.plateCentre = [centreX, centreY];
    // Grid lines every 0.1 body length and bold every body length (ten times
    // coarser on a plate more than 40 body lengths wide).
    const cell = gridStep(size, body.lengthMm);
    const cells = Math.ceil(size / cell);
    const fine = new GridHelper(cells * cell, cells, 0xa39670, 0xa39670);
    fine.rotation.x = Math.PI / 2;
    fine.position.set(centreX, centreY, 0.0005 * body.lengthMm);
    this.scene.add(fine);
    const coarseCells = Math.max(1, Math.ceil(cells / 10));
    const coarse = new GridHelper(coarseCells * 10 * cell, coarseCells, 0x7d7258, 0x7d7258);
    coarse.rotation.x = Math.PI / 2;
    coarse.position.set(centreX, centreY, 0.001 * body.lengthMm);
    this.scene.add(coarse);
  }

  addTrack() {
    const frames = this.report.frames;
    const points = new Float32Array(frames.count * 3);
    for (let f = 0; f < frames.count; f += 1) {
      points[3 * f] = frames.centroid[3 * f];
      points[3 * f + 1] = frames.centroid[3 * f + 1];
      points[3 * f + 2] = 0.002 * this.report.body.lengthMm;
    }
    const geometry = new BufferGeometry();
    geometry.setAttribute('position', new BufferAttribute(points, 3));
    this.track = new Line(geometry, new LineBasicMaterial({ color: 0x2f6fb5 }));
    this.scene.add(this.track);
  }

  addStimulusSources() {
    this.sources = [];
    for (const s of this.report.stimuli) {
      if (s.x === null) continue;
      const disc = new Mesh(
        new CircleGeometry(0.08 * this.report.body.lengthMm, 32),
        new MeshPhongMaterial({ color: 0xe08a1e, emissive: 0x000000 }),
      );
      disc.position.set(s.x, s.y, 0.003 * this.report.body.lengthMm);
      this.scene.add(disc);
      this.sources.push({ stimulus: s, disc });
    }
  }

  // The scene's pillars and walls (docs/scene.md) to scale, in the positions'
  // frame (relative to body.origin). They are infinitely tall in the physics;
  // drawn a tenth of a body length high (a microfluidic chamber's depth),
  // they stand just above the 0.08 mm thick worm without hiding it.
  addObstacles() {
    const obstacles = this.report.scene?.obstacles || [];
    const [ox, oy] = this.report.body.origin;
    const height = 0.1 * this.report.body.lengthMm;
    const pillarMaterial = new MeshPhongMaterial({ color: 0x8e9aa6 });
    const wallMaterial = new MeshPhongMaterial({ color: 0x8e9aa6, side: DoubleSide, transparent: true, opacity: 0.6 });
    for (const o of obstacles) {
      if (o.type === 'pillar') {
        const pillar = new Mesh(new CylinderGeometry(o.radius_mm, o.radius_mm, height, 32), pillarMaterial);
        pillar.rotation.x = Math.PI / 2;  // three's cylinders stand along y
        pillar.position.set(o.x_mm - ox, o.y_mm - oy, height / 2);
        this.scene.add(pillar);
      } else if (o.type === 'wall') {
        // A plate-wide panel through the wall's point: stood up (its normal
        // then -y), then turned about z so that the normal is (nx, ny).
        const wall = new Mesh(new PlaneGeometry(this.plateSize, height), wallMaterial);
        wall.rotation.order = 'ZYX';
        wall.rotation.x = Math.PI / 2;
        wall.rotation.z = Math.atan2(o.normal[0], -o.normal[1]);
        wall.position.set(o.x_mm - ox, o.y_mm - oy, height / 2);
        this.scene.add(wall);
      }
    }
  }

  // The camera looks at the worm's first frame from behind and above.
  homeCamera() {
    const c = this.report.frames.centroid;
    const length = this.report.body.lengthMm;
    const heading = this.report.body.heading_rad || 0;
    this.controls.target.set(c[0], c[1], c[2]);
    this.camera.position.set(
      c[0] - 0.25 * length * Math.cos(heading) + 0.75 * length * Math.sin(heading),
      c[1] - 0.25 * length * Math.sin(heading) - 0.75 * length * Math.cos(heading),
      c[2] + 0.75 * length,
    );
    this.controls.update();
  }

  resize() {
    const width = Math.max(1, this.container.clientWidth);
    const height = Math.max(1, this.container.clientHeight);
    this.renderer.setSize(width, height, false);
    this.camera.aspect = width / height;
    this.camera.updateProjectionMatrix();
    this.needsRender = true;
  }

  setMuscleColours(on) {
    this.tube.muscleColours = on && Boolean(this.report.muscles);
  }

  // nodes: the frame's node positions; centroid: x, y, z at index c of
  // centroids; time: for the stimulus sources' flash.
  update(nodes, theta, thetaScale, centroids, c, time) {
    this.tube.update(nodes, theta, thetaScale);
    if (this.follow) {
      this.followDelta.set(centroids[c] - this.controls.target.x, centroids[c + 1] - this.controls.target.y, 0);
      this.controls.target.add(this.followDelta);
      this.camera.position.add(this.followDelta);
      this.controls.update();
    }
    for (let i = 0; i < this.sources.length; i += 1) {
      const since = time - this.sources[i].stimulus.time;
      this.sources[i].disc.material.emissive.setRGB(since >= 0 && since < 0.5 ? 0.6 : 0, since >= 0 && since < 0.5 ? 0.3 : 0, 0);
    }
  }

  render() {
    this.renderer.render(this.scene, this.camera);
    this.needsRender = false;
  }

  // Where a point (mm) lands on the canvas, in CSS pixels from its top left.
  project(x, y, z, out) {
    this.followDelta.set(x, y, z).project(this.camera);
    out[0] = (0.5 + 0.5 * this.followDelta.x) * this.container.clientWidth;
    out[1] = (0.5 - 0.5 * this.followDelta.y) * this.container.clientHeight;
    return out;
  }
}
