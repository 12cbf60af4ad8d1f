// Unicycle animation (tbg-arm-unicycle.md section 5): the path in the plane, the vehicle with its
// heading arrow (theta), the target pose (the origin, heading 0), and comparison paths: other
// runs in the compare view, or x/y channels of a reference law when the run carries them.
import { drawPath, drawArrow, drawTimeLabel } from './canvas.js';
import { PathView } from './path_view.js';
import { padBounds } from '../transforms.js';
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

export class UnicycleView extends PathView {
  constructor(container) {
    super(container, { label: 'Unicycle path, heading and target pose', pathChannels: ['x', 'y'] });
  }

  setData(run, store) {
    super.setData(run, store);
    this.pairs = comparisonPairs(store.channels.map((c) => c.name));
  }

  draw(i) {
    const s = this.store;
    const x = s.column('x'), y = s.column('y'), th = s.column('theta');
    const pairCols = this.pairs.map(([a, b]) => [s.column(a), s.column(b)]);
    const b = this.bounds.update(s, [[x, y], ...pairCols], s.length - 1, [[0, 0]]);
    const { ctx, T, width } = this.frame(i, b, (bb) => padBounds(bb, 0.1, Math.max(1, Math.max(bb.xmax - bb.xmin, bb.ymax - bb.ymin) * 0.2)));
    const arrowLen = 28;
    const [tx, ty] = T.toScreen(0, 0);
    drawArrow(ctx, tx, ty, 0, arrowLen, '#2b8a3e', 3);  // target pose: origin, heading 0
    ctx.fillStyle = '#2b8a3e';
    ctx.beginPath(); ctx.arc(tx, ty, 4, 0, 2 * Math.PI); ctx.fill();
    for (const [k, [cx, cy]] of pairCols.entries()) drawPath(ctx, T, cx, cy, i, { color: ['#ae3ec9', '#f59f00'][k % 2], width: 1.5, dash: [6, 3] });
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
}
