// What the planar views share: a world canvas showing a path (the arm's end effector, the
// unicycle, the ball) with the paths of compared runs overlaid. Overlay bounds are computed once
// when the overlays are set, so a replay frame costs only the drawing.
import { WorldCanvas, drawPath, drawGrid, GrowingBounds } from './canvas.js';
import { fitTransform, padBounds } from '../transforms.js';

const OVERLAY_STYLE = { width: 1.5, dash: [5, 3], alpha: 0.9 };

// Bounds of every sample of the overlays' (xName, yName) paths; overlays: [{store, color}].
export function overlayBounds(overlays, xName, yName) {
  const b = new GrowingBounds();
  for (const o of overlays) {
    const xs = o.store.column(xName), ys = o.store.column(yName);
    if (!xs || !ys) continue;
    for (let k = 0; k < o.store.length; k++) b.addPoint(xs[k], ys[k]);
  }
  return b.b;
}

export function mergeBounds(a, b) {
  return { xmin: Math.min(a.xmin, b.xmin), xmax: Math.max(a.xmax, b.xmax), ymin: Math.min(a.ymin, b.ymin), ymax: Math.max(a.ymax, b.ymax) };
}

// Each compared run's whole path, dashed in its colour, and where that run is at time t: two
// laws may trace the same curve (the TBG and Canudas de Wit arcs do), and then only the moving
// dots tell them apart.
export function drawOverlayPaths(ctx, T, overlays, xName, yName, t = null) {
  for (const o of overlays) {
    const xs = o.store.column(xName), ys = o.store.column(yName);
    if (!xs || !ys || !o.store.length) continue;
    drawPath(ctx, T, xs, ys, o.store.length - 1, { ...OVERLAY_STYLE, color: o.color });
    if (t === null || !Number.isFinite(t)) continue;
    const k = o.store.indexAtTime(t);
    if (!Number.isFinite(xs[k]) || !Number.isFinite(ys[k])) continue;
    const [sx, sy] = T.toScreen(xs[k], ys[k]);
    ctx.save();
    ctx.fillStyle = o.color;
    ctx.strokeStyle = '#fff';
    ctx.lineWidth = 2;
    ctx.beginPath();
    ctx.arc(sx, sy, 6, 0, 2 * Math.PI);
    ctx.fill();
    ctx.stroke();
    ctx.restore();
  }
}

// Base of a one-canvas view. Subclasses set `pathChannels` ([x, y] names), may extend setData,
// and implement draw(i) using frame() for the background.
export class PathView {
  constructor(container, { label, pathChannels, aspect = 1.4 }) {
    this.root = document.createElement('div');
    this.root.className = 'view-single';
    container.append(this.root);
    this.cv = new WorldCanvas(this.root, { label, aspect, keep: true });
    // The observer's first call comes with the size the canvas already had when the page drew
    // it: a redraw then would paint the same frame again on the page's first frame. Only a size
    // that differs from the last frame's (the canvas was cleared by the resize) is drawn again.
    this.drawnSize = null;
    this.cv.onResize = () => {
      const { width, height } = this.cv.canvas;
      if (!this.drawnSize || this.drawnSize[0] !== width || this.drawnSize[1] !== height) this.render(this.index);
    };
    this.pathChannels = pathChannels;
    this.bounds = new GrowingBounds();
    this.overlays = [];
    this.overlayBox = overlayBounds([], ...pathChannels);
    this.index = -1;
  }

  setData(run, store) {
    this.run = run;
    this.store = store;
    this.bounds.reset();
  }

  setOverlays(overlays) {
    this.overlays = overlays || [];
    this.overlayBox = overlayBounds(this.overlays, ...this.pathChannels);
  }

  render(index) {
    const s = this.store;
    if (!s || s.length === 0) return;
    const i = Math.max(0, Math.min(index, s.length - 1));
    this.index = i;
    this.draw(i);
  }

  // Clears the canvas to a fitted, gridded world that holds `bounds` and the overlays, draws the
  // overlays as they are at sample i's time, and returns {ctx, T, width, height}. pad(b) pads
  // the merged bounds.
  frame(i, bounds, pad = (b) => padBounds(b, 0.1), background = '#f8f9fa') {
    const { width, height } = this.cv;
    const T = fitTransform(pad(mergeBounds(bounds, this.overlayBox)), width, height, 10);
    const ctx = this.cv.begin();
    this.drawnSize = [this.cv.canvas.width, this.cv.canvas.height];
    ctx.fillStyle = background;
    ctx.fillRect(0, 0, width, height);
    drawGrid(ctx, T, width, height);
    drawOverlayPaths(ctx, T, this.overlays, ...this.pathChannels, this.store.t[i]);
    return { ctx, T, width, height };
  }

  destroy() {
    this.cv.destroy();
    this.root.remove();
  }
}
