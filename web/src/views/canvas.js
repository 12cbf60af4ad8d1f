// A 2-D canvas that keeps its backing store at the device pixel ratio and redraws on resize;
// shared drawing helpers for the per-system views (world coordinates: SI, y up).
import { strideIndices } from '../decimate.js';

// Canvases kept between pages (`keep`), by label. A new canvas's first draw allocates its backing
// store, and on a software rasterizer that, with its first hand-over to the compositor, is a large
// part of opening a run (BENCHMARKS.md, Viewer); the next run page of the same system takes the
// canvas its predecessor left. A kept canvas carries nothing but its size and pixels: what is
// added to it (listeners, data attributes) would outlive its page, so only views that add nothing
// keep theirs.
const KEPT_MAX = 4;
const keptCanvases = [];

function takeCanvas(label) {
  const i = keptCanvases.findIndex((c) => (c.getAttribute('aria-label') || '') === label);
  return i < 0 ? null : keptCanvases.splice(i, 1)[0];
}

export class WorldCanvas {
  constructor(container, { label, aspect = 1, keep = false } = {}) {
    this.keep = keep;
    const kept = keep ? takeCanvas(label || '') : null;
    this.canvas = kept || document.createElement('canvas');
    if (!kept) {
      this.canvas.className = 'world-canvas';
      this.canvas.setAttribute('role', 'img');
      if (label) this.canvas.setAttribute('aria-label', label);
    }
    this.aspect = aspect;
    container.append(this.canvas);
    this.ctx = this.canvas.getContext('2d');
    // the last page's picture is not shown while this one waits for its data
    if (kept) {
      this.ctx.setTransform(1, 0, 0, 1, 0, 0);
      this.ctx.clearRect(0, 0, this.canvas.width, this.canvas.height);
    }
    this.onResize = null;
    this.ro = new ResizeObserver(() => {
      this.fit();
      if (this.onResize) this.onResize();
    });
    this.ro.observe(this.canvas);
    this.fit();
  }

  fit() {
    const r = this.canvas.getBoundingClientRect();
    const dpr = globalThis.devicePixelRatio || 1;
    const w = Math.max(1, Math.round(r.width * dpr));
    const h = Math.max(1, Math.round((r.height || r.width / this.aspect) * dpr));
    if (this.canvas.width !== w || this.canvas.height !== h) {
      this.canvas.width = w;
      this.canvas.height = h;
    }
    this.dpr = dpr;
  }

  get width() { return this.canvas.width / this.dpr; }
  get height() { return this.canvas.height / this.dpr; }

  begin() {
    const { ctx } = this;
    ctx.setTransform(this.dpr, 0, 0, this.dpr, 0, 0);
    ctx.clearRect(0, 0, this.width, this.height);
    return ctx;
  }

  destroy() {
    this.ro.disconnect();
    this.canvas.remove();
    if (this.keep) {
      keptCanvases.push(this.canvas);
      if (keptCanvases.length > KEPT_MAX) keptCanvases.shift();
    }
  }
}

// A polyline of columns xs, ys from index 0 to `end` (inclusive), thinned to ~maxPts.
export function drawPath(ctx, T, xs, ys, end, style, maxPts = 2500) {
  if (!xs || !ys || end < 1) return;
  const idx = strideIndices(0, end + 1, maxPts);
  ctx.save();
  ctx.strokeStyle = style.color;
  ctx.lineWidth = style.width || 1.5;
  ctx.setLineDash(style.dash || []);
  ctx.globalAlpha = style.alpha ?? 1;
  ctx.beginPath();
  let pen = false;
  for (const i of idx) {
    const x = xs[i], y = ys[i];
    if (!Number.isFinite(x) || !Number.isFinite(y)) { pen = false; continue; }
    const [sx, sy] = T.toScreen(x, y);
    if (pen) ctx.lineTo(sx, sy);
    else ctx.moveTo(sx, sy);
    pen = true;
  }
  ctx.stroke();
  ctx.restore();
}

export function drawCross(ctx, sx, sy, r, color, width = 2) {
  ctx.save();
  ctx.strokeStyle = color;
  ctx.lineWidth = width;
  ctx.beginPath();
  ctx.moveTo(sx - r, sy - r); ctx.lineTo(sx + r, sy + r);
  ctx.moveTo(sx - r, sy + r); ctx.lineTo(sx + r, sy - r);
  ctx.stroke();
  ctx.restore();
}

export function drawArrow(ctx, sx, sy, angle, len, color, width = 2) {
  // angle in world terms (counter-clockwise, y up) -> screen (y down)
  const ex = sx + len * Math.cos(angle);
  const ey = sy - len * Math.sin(angle);
  const h = Math.min(10, len * 0.4);
  ctx.save();
  ctx.strokeStyle = color;
  ctx.fillStyle = color;
  ctx.lineWidth = width;
  ctx.beginPath();
  ctx.moveTo(sx, sy);
  ctx.lineTo(ex, ey);
  ctx.stroke();
  ctx.beginPath();
  ctx.moveTo(ex, ey);
  ctx.lineTo(ex - h * Math.cos(angle - 0.4), ey + h * Math.sin(angle - 0.4));
  ctx.lineTo(ex - h * Math.cos(angle + 0.4), ey + h * Math.sin(angle + 0.4));
  ctx.closePath();
  ctx.fill();
  ctx.restore();
}

// A light metric grid with a scale bar, so distances can be read off the view.
export function drawGrid(ctx, T, width, height) {
  const [x0, y1] = T.toWorld(0, 0);
  const [x1, y0] = T.toWorld(width, height);
  const span = Math.max(x1 - x0, y1 - y0);
  const step = Math.pow(10, Math.floor(Math.log10(span / 4)));
  const major = span / step > 20 ? step * 5 : step;
  ctx.save();
  ctx.strokeStyle = 'rgba(0,0,0,0.07)';
  ctx.lineWidth = 1;
  ctx.beginPath();
  for (let x = Math.ceil(x0 / major) * major; x <= x1; x += major) {
    const [sx] = T.toScreen(x, 0);
    ctx.moveTo(sx, 0); ctx.lineTo(sx, height);
  }
  for (let y = Math.ceil(y0 / major) * major; y <= y1; y += major) {
    const [, sy] = T.toScreen(0, y);
    ctx.moveTo(0, sy); ctx.lineTo(width, sy);
  }
  ctx.stroke();
  // axes through the origin
  ctx.strokeStyle = 'rgba(0,0,0,0.22)';
  ctx.beginPath();
  const [ox, oy] = T.toScreen(0, 0);
  ctx.moveTo(ox, 0); ctx.lineTo(ox, height);
  ctx.moveTo(0, oy); ctx.lineTo(width, oy);
  ctx.stroke();
  // scale bar
  const px = major * T.scale;
  ctx.fillStyle = '#333';
  ctx.fillRect(12, height - 14, px, 3);
  ctx.font = '11px system-ui, sans-serif';
  ctx.fillText(`${+major.toPrecision(3)} m`, 12, height - 18);
  ctx.restore();
}

// Sample index -> time label drawn in a corner.
export function drawTimeLabel(ctx, t, width) {
  ctx.save();
  ctx.font = '12px ui-monospace, monospace';
  ctx.fillStyle = '#222';
  ctx.textAlign = 'right';
  ctx.fillText(`t = ${Number.isFinite(t) ? t.toFixed(3) : '—'} s`, width - 10, 18);
  ctx.restore();
}

// Incrementally maintained bounds of a set of (x, y) column pairs up to a sample index.
export class GrowingBounds {
  constructor() { this.reset(); }
  reset() {
    this.b = { xmin: Infinity, xmax: -Infinity, ymin: Infinity, ymax: -Infinity };
    this.upto = -1;
    this.store = null;
  }
  update(store, pairs, end, extraPoints = []) {
    if (store !== this.store || end < this.upto) { this.reset(); this.store = store; }
    for (let i = this.upto + 1; i <= end; i++) {
      for (const [xs, ys] of pairs) {
        if (!xs || !ys) continue;
        this.addPoint(xs[i], ys[i]);
      }
    }
    this.upto = Math.max(this.upto, end);
    for (const [x, y] of extraPoints) this.addPoint(x, y);
    return this.b;
  }
  addPoint(x, y) {
    if (!Number.isFinite(x) || !Number.isFinite(y)) return;
    const b = this.b;
    if (x < b.xmin) b.xmin = x;
    if (x > b.xmax) b.xmax = x;
    if (y < b.ymin) b.ymin = y;
    if (y > b.ymax) b.ymax = y;
  }
}
