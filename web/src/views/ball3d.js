// The ball in 3-D (three.js) with a marked surface: a lat/long grid painted in the chart
// coordinates of ball-plate.md section 2 (north pole N = chart +z, equator and prime meridian
// drawn bold, the desired contact point Q = (u, v) = (0, 0) = chart +x as a green dot), oriented
// by R = G(psi) E(u,v)^T. At the target R = R0 puts Q at the bottom, on the red ring that marks
// the contact with the lower plate. Without WebGL the same picture is drawn on a 2-D canvas.
import * as THREE from 'three';
import { chartToRotation, matVec } from '../transforms.js';

const DEG = Math.PI / 180;
// Mesh -> chart: three's SphereGeometry has its poles on mesh y; chart = P m turns mesh y to
// chart z (a cyclic permutation, det +1).
const P = [[0, 0, 1], [1, 0, 0], [0, 1, 0]];

// Colour of the ball's surface at chart latitude u and west longitude v (radians).
function surfaceColor(u, v) {
  const lat = u / DEG, lon = v / DEG;
  const dQ = Math.acos(Math.max(-1, Math.min(1, Math.cos(u) * Math.cos(v))));  // angle from Q
  if (dQ < 7 * DEG) return [47, 158, 68];          // Q, the desired contact point
  if (dQ < 8.5 * DEG) return [255, 255, 255];
  if (lat > 82) return [33, 37, 41];                // N, the chart's north pole
  if (Math.abs(lat) < 1.2) return [224, 49, 49];    // equator
  if (Math.abs(lon) < 1.2 / Math.max(0.2, Math.cos(u))) return [25, 113, 194];  // prime meridian v = 0
  const onGrid = Math.abs(lat - 15 * Math.round(lat / 15)) < 0.6 || Math.abs(lon - 15 * Math.round(lon / 15)) < 0.6 / Math.max(0.2, Math.cos(u));
  if (onGrid) return [90, 90, 90];
  const checker = (Math.floor((lat + 90) / 30) + Math.floor((lon + 180) / 30)) % 2;
  if (u < 0) return checker ? [252, 236, 200] : [240, 214, 160];   // southern hemisphere warm
  return checker ? [214, 232, 250] : [176, 206, 240];              // northern hemisphere cool
}

function paintTexture(width = 1024, height = 512) {
  const canvas = document.createElement('canvas');
  canvas.width = width;
  canvas.height = height;
  const ctx = canvas.getContext('2d');
  const img = ctx.createImageData(width, height);
  for (let j = 0; j < height; j++) {
    const theta = (Math.PI * (j + 0.5)) / height;  // canvas top row = uv.y 1 = mesh +y
    for (let i = 0; i < width; i++) {
      const ph = (2 * Math.PI * (i + 0.5)) / width;
      const m = [-Math.cos(ph) * Math.sin(theta), Math.cos(theta), Math.sin(ph) * Math.sin(theta)];
      const c = matVec(P, m);
      const u = Math.asin(Math.max(-1, Math.min(1, c[2])));
      const v = Math.atan2(-c[1], c[0]);
      const [r, g, b] = surfaceColor(u, v);
      const k = 4 * (j * width + i);
      img.data[k] = r; img.data[k + 1] = g; img.data[k + 2] = b; img.data[k + 3] = 255;
    }
  }
  ctx.putImageData(img, 0, 0);
  return canvas;
}

// The texture costs ~half a million trigonometric pixel evaluations: paint it once per page
// load, not once per run opened.
let textureCanvas = null;
function surfaceTexture() {
  if (!textureCanvas) textureCanvas = paintTexture();
  return textureCanvas;
}

// On a CPU rasterizer one frame of the ball costs tens of ms of raster, which held the whole
// page (plots, top view, slider) to 10-20 frames a second (BENCHMARKS.md, Viewer). There the
// ball is redrawn at most this often; the rest of the page keeps its frame rate.
const SOFTWARE_FRAME_MS = 100;

// Probed once: every probe creates a WebGL context, and browsers cap the live ones (~16).
// `software`: the renderer is a CPU rasterizer (SwiftShader, llvmpipe: headless Chromium, no
// GPU), where multisampling costs about a quarter of each replay frame (BENCHMARKS.md, Viewer).
let webgl = null;
function webglProbe() {
  if (webgl === null) {
    webgl = { ok: false, software: false };
    try {
      const c = document.createElement('canvas');
      const gl = c.getContext('webgl2') || c.getContext('webgl');
      if (gl) {
        const info = gl.getExtension('WEBGL_debug_renderer_info');
        const name = info ? String(gl.getParameter(info.UNMASKED_RENDERER_WEBGL)) : '';
        webgl = { ok: true, software: /swiftshader|llvmpipe|software/i.test(name) };
        const lose = gl.getExtension('WEBGL_lose_context');
        if (lose) lose.loseContext();
      }
    } catch {
      webgl = { ok: false, software: false };
    }
  }
  return webgl;
}

export function createBallView(container) {
  const gl = webglProbe();
  if (gl.ok) {
    try {
      return new Ball3D(container, { antialias: !gl.software, minFrameMs: gl.software ? SOFTWARE_FRAME_MS : 0 });
    } catch {
      /* fall through to 2-D */
    }
  }
  return new Ball2D(container);
}

function caption(container, text) {
  const c = document.createElement('div');
  c.className = 'view-caption';
  c.textContent = text;
  container.append(c);
  return c;
}

// The canvas, WebGL renderer and scene of the 3-D ball. Building one compiles the shaders and
// uploads the texture; on a CPU rasterizer that and the first frame cost ~300 ms of the GPU
// process, which the page's next frame waits for (BENCHMARKS.md, Viewer). So one is built per
// page load and handed from run page to run page; a second ball on screen at once builds its own.
class BallScene {
  constructor(antialias) {
    this.canvas = document.createElement('canvas');
    this.canvas.className = 'world-canvas ball-canvas';
    this.canvas.setAttribute('role', 'img');
    this.canvas.setAttribute('aria-label', 'Ball attitude in 3-D');
    this.canvas.dataset.renderer = 'webgl';
    this.canvas.dataset.antialias = String(antialias);
    this.renderer = new THREE.WebGLRenderer({ canvas: this.canvas, antialias, alpha: true });
    this.scene = new THREE.Scene();
    this.camera = new THREE.PerspectiveCamera(32, 1, 0.1, 50);
    this.camera.up.set(0, 0, 1);  // ground frame: z up
    this.camera.position.set(2.6, -3.0, -3.0);
    this.camera.lookAt(0, 0, -0.4);
    this.scene.add(new THREE.AmbientLight(0xffffff, 1.6));
    const sun = new THREE.DirectionalLight(0xffffff, 1.6);
    sun.position.set(2, -3, 1);
    this.scene.add(sun);
    const texture = new THREE.CanvasTexture(surfaceTexture());
    texture.colorSpace = THREE.SRGBColorSpace;
    texture.anisotropy = 4;
    const mesh = new THREE.Mesh(new THREE.SphereGeometry(1, 64, 48), new THREE.MeshLambertMaterial({ map: texture }));
    mesh.matrixAutoUpdate = false;
    mesh.matrix.set(P[0][0], P[0][1], P[0][2], 0, P[1][0], P[1][1], P[1][2], 0, P[2][0], P[2][1], P[2][2], 0, 0, 0, 0, 1);
    this.ball = new THREE.Group();
    this.ball.matrixAutoUpdate = false;
    this.ball.add(mesh);
    this.scene.add(this.ball);
    // the lower plate at z = -rho (rho = 1 here), see-through so the contact point shows
    const plate = new THREE.Mesh(new THREE.PlaneGeometry(3.2, 3.2), new THREE.MeshBasicMaterial({ color: 0x8d99ae, transparent: true, opacity: 0.18, side: THREE.DoubleSide, depthWrite: false }));
    plate.position.z = -1.001;
    this.scene.add(plate);
    const grid = new THREE.GridHelper(3.2, 8, 0x6c757d, 0xadb5bd);
    grid.rotation.x = Math.PI / 2;
    grid.position.z = -1.002;
    this.scene.add(grid);
    const ring = new THREE.Mesh(new THREE.RingGeometry(0.1, 0.15, 32), new THREE.MeshBasicMaterial({ color: 0xe03131, side: THREE.DoubleSide }));
    ring.position.z = -1.004;
    this.scene.add(ring);
    const axes = new THREE.Group();
    const addAxis = (dir, color) => axes.add(new THREE.ArrowHelper(new THREE.Vector3(...dir), new THREE.Vector3(-1.5, -1.5, -1.0), 0.6, color, 0.15, 0.08));
    addAxis([1, 0, 0], 0xd9480f);
    addAxis([0, 1, 0], 0x2f9e44);
    this.scene.add(axes);
    this.w = 0;
    this.h = 0;
    this.inUse = false;
  }

  setRotation(R) {
    this.ball.matrix.set(R[0][0], R[0][1], R[0][2], 0, R[1][0], R[1][1], R[1][2], 0, R[2][0], R[2][1], R[2][2], 0, 0, 0, 0, 1);
    this.ball.matrixWorldNeedsUpdate = true;
  }

  draw(w, h) {
    const dpr = globalThis.devicePixelRatio || 1;
    if (this.w !== w || this.h !== h || this.dpr !== dpr) {
      this.renderer.setPixelRatio(dpr);
      this.renderer.setSize(w, h, false);
      this.camera.aspect = w / h;
      this.camera.updateProjectionMatrix();
      this.w = w; this.h = h; this.dpr = dpr;
    }
    this.renderer.render(this.scene, this.camera);
  }

  dispose() {
    this.scene.traverse((o) => {
      if (o.geometry) o.geometry.dispose();
      if (o.material) {
        if (o.material.map) o.material.map.dispose();
        o.material.dispose();
      }
    });
    this.renderer.dispose();
    // release the WebGL context now: browsers keep only ~16 and warn when the oldest is lost
    this.renderer.forceContextLoss();
    this.canvas.remove();
  }
}

// The scene kept between pages (null until the first ball is shown).
let keptScene = null;

function acquireScene(antialias) {
  if (keptScene && !keptScene.inUse) {
    keptScene.inUse = true;
    return { scene: keptScene, kept: true };
  }
  const scene = new BallScene(antialias);
  scene.inUse = true;
  if (keptScene) return { scene, kept: false };
  keptScene = scene;
  return { scene, kept: true };
}

class Ball3D {
  constructor(container, { antialias = true, minFrameMs = 0 } = {}) {
    this.minFrameMs = minFrameMs;
    this.lastDraw = -Infinity;
    this.kind = 'webgl';
    this.container = container;
    ({ scene: this.three, kept: this.kept } = acquireScene(antialias));
    this.canvas = this.three.canvas;
    container.append(this.canvas);
    this.caption = caption(container, 'Ball from below the plate · green: desired contact point Q · red ring: contact');
    // The size comes from the observer, never from getBoundingClientRect() in draw(): a replay
    // frame changes the values table first, and reading layout then would force a reflow. Nothing
    // is drawn before it is known, so a kept scene shown at its last size keeps its buffers.
    this.size = null;
    this.ro = new ResizeObserver((entries) => {
      const r = entries[entries.length - 1].contentRect;
      this.size = [Math.max(1, Math.round(r.width)), Math.max(1, Math.round(r.height))];
      this.draw();
    });
    this.ro.observe(this.canvas);
    this.setAttitude(0, 0, 0, 0);
  }

  setAttitude(u, v, psi) {
    if (![u, v, psi].every(Number.isFinite)) return;
    this.three.setRotation(chartToRotation(u, v, psi));
    this.requestDraw();
  }

  // Draws now, or once the minimum frame interval has passed (the latest attitude wins).
  requestDraw() {
    const wait = this.lastDraw + this.minFrameMs - performance.now();
    if (wait <= 0) {
      this.draw();
    } else if (!this.timer) {
      this.timer = setTimeout(() => { this.timer = null; this.draw(); }, wait);
    }
  }

  draw() {
    if (this.destroyed || !this.size) return;
    this.lastDraw = performance.now();
    this.three.draw(...this.size);
  }

  destroy() {
    this.destroyed = true;
    clearTimeout(this.timer);
    this.ro.disconnect();
    this.caption.remove();
    if (this.kept) {
      this.canvas.remove();
      this.three.inUse = false;
    } else {
      this.three.dispose();
    }
  }
}

// The same ball, orthographic, from the same side and below, on a 2-D canvas.
class Ball2D {
  constructor(container) {
    this.kind = '2d';
    this.canvas = document.createElement('canvas');
    this.canvas.className = 'world-canvas ball-canvas';
    this.canvas.setAttribute('role', 'img');
    this.canvas.setAttribute('aria-label', 'Ball attitude (2-D drawing)');
    this.canvas.dataset.renderer = '2d';
    container.append(this.canvas);
    this.caption = caption(container, 'Ball from below the plate · green: desired contact point Q · red: contact (2-D fallback)');
    // view direction (towards the camera) and screen axes, in the ground frame
    const d = normalize([2.6, -3.0, -3.0]);
    const right = normalize(cross([0, 0, 1], d));
    const up = cross(d, right);
    this.basis = { d, right, up };
    this.att = [0, 0, 0];
    this.ro = new ResizeObserver(() => this.draw());
    this.ro.observe(this.canvas);
  }

  setAttitude(u, v, psi) {
    if (![u, v, psi].every(Number.isFinite)) return;
    this.att = [u, v, psi];
    this.draw();
  }

  draw() {
    const r = this.canvas.getBoundingClientRect();
    const dpr = globalThis.devicePixelRatio || 1;
    const W = Math.max(1, Math.round(r.width * dpr)), H = Math.max(1, Math.round(r.height * dpr));
    if (this.canvas.width !== W || this.canvas.height !== H) { this.canvas.width = W; this.canvas.height = H; }
    const ctx = this.canvas.getContext('2d');
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    const w = W / dpr, h = H / dpr;
    ctx.clearRect(0, 0, w, h);
    const rad = Math.min(w, h) * 0.36;
    const ox = w / 2, oy = h / 2;
    const R = chartToRotation(...this.att);
    const { d, right, up } = this.basis;
    const project = (g) => [ox + rad * dot(g, right), oy - rad * dot(g, up), dot(g, d)];
    ctx.fillStyle = '#dbe7f5';
    ctx.strokeStyle = '#495057';
    ctx.beginPath(); ctx.arc(ox, oy, rad, 0, 2 * Math.PI); ctx.fill(); ctx.stroke();
    const curve = (f, n, color, width) => {
      ctx.strokeStyle = color; ctx.lineWidth = width;
      ctx.beginPath();
      let pen = false;
      for (let k = 0; k <= n; k++) {
        const [sx, sy, z] = project(matVec(R, f(k / n)));
        if (z < 0) { pen = false; continue; }
        if (pen) ctx.lineTo(sx, sy); else ctx.moveTo(sx, sy);
        pen = true;
      }
      ctx.stroke();
    };
    const nOf = (u, v) => [Math.cos(u) * Math.cos(v), -Math.cos(u) * Math.sin(v), Math.sin(u)];
    for (let lat = -75; lat <= 75; lat += 15) if (lat !== 0) curve((s) => nOf(lat * DEG, 2 * Math.PI * s), 90, '#868e96', 0.7);
    for (let lon = 0; lon < 360; lon += 15) if (lon !== 0) curve((s) => nOf(Math.PI * (s - 0.5), lon * DEG), 60, '#868e96', 0.7);
    curve((s) => nOf(0, 2 * Math.PI * s), 120, '#e03131', 2);
    curve((s) => nOf(Math.PI * (s - 0.5), 0), 60, '#1971c2', 2);
    const dotAt = (g, color, size) => {
      const [sx, sy, z] = project(g);
      ctx.globalAlpha = z < 0 ? 0.25 : 1;
      ctx.fillStyle = color;
      ctx.beginPath(); ctx.arc(sx, sy, size, 0, 2 * Math.PI); ctx.fill();
      ctx.globalAlpha = 1;
    };
    dotAt([0, 0, -1], '#e03131', 7);             // contact with the lower plate
    dotAt(matVec(R, [1, 0, 0]), '#2f9e44', 5);   // Q
    dotAt(matVec(R, [0, 0, 1]), '#212529', 4);   // N
  }

  destroy() {
    this.ro.disconnect();
    this.canvas.remove();
    this.caption.remove();
  }
}

function dot(a, b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
function cross(a, b) { return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]; }
function normalize(a) { const n = Math.hypot(...a); return a.map((x) => x / n); }
