// Unicycle animation (tbg-arm-unicycle.md section 5): the path in the plane, the vehicle with its
// heading arrow (theta), the target pose (the origin, heading 0), and comparison paths: other
// runs in the compare view, or x/y channels of a reference law when the run carries them.
import { WorldCanvas, drawPath, drawArrow, drawGrid, drawTimeLabel, GrowingBounds } from './canvas.js';
import { fitTransform, padBounds } from '../transforms.js';
import { legend } from './ball_plate.js';

// Channel pairs of a comparison path carried by the run itself (e.g. x_cmp, y_cmp).
export function comparisonPairs(names) {
  const out = [];
  for (const n of names) {
    const m = /^x_(\w+)$/.exec(n) || /^(\w+)_x$/.exec(n);
    if (!m || n === 'ee_x') continue;
    const partner = n.startsWith('x_') ? `y_${m[1]}` : `${m[1]}_y`;
    if (names.includes(partner)) out.push([n, partner, m[1]]);
  }
  return out;
}

export class UnicycleView {
  constructor(container) {
    this.root = document.createElement('div');
    this.root.className = 'view-single';
    container.append(this.root);
    this.cv = new WorldCanvas(this.root, { label: 'Unicycle path, heading and target pose', aspect: 1.4 });
    this.cv.onResize = () => this.render(this.index);
    this.bounds = new GrowingBounds();
    this.overlays = [];
    this.index = -1;
  }

  setData(run, store) {
    this.run = run;
    this.store = store;
    this.pairs = comparisonPairs(store.channels.map((c) => c.name));
    this.bounds.reset();
  }

  setOverlays(overlays) {
    this.overlays = overlays || [];
    this.bounds.reset();
  }

  render(index) {
    const s = this.store;
    if (!s || s.length === 0) return;
    const i = Math.max(0, Math.min(index, s.length - 1));
    this.index = i;
    const x = s.column('x'), y = s.column('y'), th = s.column('theta');
    const pairCols = this.pairs.map(([a, b]) => [s.column(a), s.column(b)]);
    const b = this.bounds.update(s, [[x, y], ...pairCols], s.length - 1, [[0, 0]]);
    for (const o of this.overlays) {
      const ox = o.store.column('x'), oy = o.store.column('y');
      if (ox) for (let k = 0; k < o.store.length; k += 10) this.bounds.addPoint(ox[k], oy[k]);
    }
    const { width, height } = this.cv;
    const span = Math.max(b.xmax - b.xmin, b.ymax - b.ymin);
    const T = fitTransform(padBounds(b, 0.1, Math.max(1, span * 0.2)), width, height, 10);
    const ctx = this.cv.begin();
    ctx.fillStyle = '#f8f9fa';
    ctx.fillRect(0, 0, width, height);
    drawGrid(ctx, T, width, height);
    const arrowLen = 28;
    const [tx, ty] = T.toScreen(0, 0);
    drawArrow(ctx, tx, ty, 0, arrowLen, '#2b8a3e', 3);  // target pose: origin, heading 0
    ctx.fillStyle = '#2b8a3e';
    ctx.beginPath(); ctx.arc(tx, ty, 4, 0, 2 * Math.PI); ctx.fill();
    for (const [k, [cx, cy]] of pairCols.entries()) drawPath(ctx, T, cx, cy, i, { color: ['#ae3ec9', '#f59f00'][k % 2], width: 1.5, dash: [6, 3] });
    for (const o of this.overlays) drawPath(ctx, T, o.store.column('x'), o.store.column('y'), o.store.length - 1, { color: o.color, width: 1.5, dash: [5, 3] });
    drawPath(ctx, T, x, y, i, { color: '#1c7ed6', width: 2 });
    if (x && y && Number.isFinite(x[i])) {
      const [sx, sy] = T.toScreen(x[i], y[i]);
      const a = th ? th[i] : 0;
      // the vehicle: a triangle pointing along theta
      ctx.save();
      ctx.translate(sx, sy);
      ctx.rotate(-a);
      ctx.fillStyle = '#343a40';
      ctx.beginPath();
      ctx.moveTo(12, 0); ctx.lineTo(-8, 7); ctx.lineTo(-5, 0); ctx.lineTo(-8, -7);
      ctx.closePath();
      ctx.fill();
      ctx.restore();
      drawArrow(ctx, sx, sy, a, arrowLen + 10, '#e8590c', 2);
    }
    drawTimeLabel(ctx, s.t[i], width);
    legend(ctx, [['#1c7ed6', 'path'], ['#e8590c', 'heading'], ['#2b8a3e', 'target pose'], ...this.pairs.map(([, , name], k) => [['#ae3ec9', '#f59f00'][k % 2], `comparison (${name})`])]);
  }

  destroy() {
    this.cv.destroy();
    this.root.remove();
  }
}
